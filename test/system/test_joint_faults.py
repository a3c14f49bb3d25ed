"""Stale sensors and the sim's fault switches produce the documented reactions."""


from harness import JointHarness
import pytest
from rclpy.parameter import Parameter
from std_srvs.srv import Trigger

from vsa_ros.control.commander import Mode
from vsa_ros.nodes.pot_sensor import PotSensorNode


@pytest.fixture
def joint():
    harness = JointHarness()
    harness.command_setpoint(0.5, 0.0)
    yield harness
    harness.close()


def _wait_mode(joint, mode, timeout=4.0):
    core = joint.nodes['commander'].core
    assert joint.wait_until(lambda: core.mode is mode, timeout), core.mode
    return core


def _error_status(joint, name_part, text, timeout=3.0):
    def found():
        return [s for s in joint.statuses(name_part) if s.level == b'\x02' and text in s.message]
    assert joint.wait_until(lambda: bool(found()), timeout), f'no ERROR {text!r} on {name_part}'
    return found()[-1]


def _commands_hold(joint, seconds=1.0):
    before = joint.probe.get('command')
    joint.sleep(seconds)
    return joint.probe.get('command') == before


def test_stale_joint_states_hold_the_motors_and_recover(joint):
    joint.remove('pot_sensor')                   # the sensor node dies
    _wait_mode(joint, Mode.HOLDING)
    _error_status(joint, 'commander', 'holding')
    joint.publish('stiffness_setpoint', 2.0)     # ignored while holding
    assert _commands_hold(joint)
    joint.add('pot_sensor', PotSensorNode(namespace=joint.namespace, context=joint.context))
    _wait_mode(joint, Mode.RUNNING)
    joint.settle()
    assert joint.probe.get('sim/stiffness') == pytest.approx(2.0, rel=0.03)


def test_frozen_pot_is_reported_and_the_commander_holds(joint, capfd):
    joint.nodes['sim_plant'].set_parameters([Parameter('fault.freeze_pot', value='lever_upper')])
    status = _error_status(joint, 'pot_sensor/lever_upper', 'frozen')
    assert 'lever_upper' in status.message
    _wait_mode(joint, Mode.HOLDING)
    assert _commands_hold(joint, 0.5)
    # Logged once, though the frozen time in the reason grows at every sample.
    assert capfd.readouterr().err.count('channel invalid: lever_upper: reading frozen') == 1


def test_dropped_motor_feedback_holds(joint):
    joint.nodes['sim_plant'].set_parameters(
        [Parameter('fault.drop_motor_feedback', value=True)])
    _wait_mode(joint, Mode.HOLDING)
    # (On a loaded machine joint_states may lapse for a moment first: the commander then
    # names motor_states once they are what keeps it holding.)
    commander = joint.nodes['commander']
    assert joint.wait_until(lambda: commander._last_event.field == 'motor_states', 4.0), \
        commander._last_event
    assert 'stale' in commander._last_event.message and commander.core.mode is Mode.HOLDING


def test_stalled_motor_latches_a_fault_until_cleared(joint):
    joint.nodes['sim_plant'].set_parameters([Parameter('fault.stall_motor', value='motor_upper')])
    joint.publish('stiffness_setpoint', 2.5)     # the upper motor cannot follow
    core = _wait_mode(joint, Mode.FAULT, timeout=5.0)
    _error_status(joint, 'commander', 'fault')
    assert core.output == pytest.approx(core.measured_motors, abs=1e-3)
    client = joint.probe.create_client(Trigger, 'clear_faults')
    assert client.wait_for_service(timeout_sec=5.0)
    future = client.call_async(Trigger.Request())
    assert joint.wait_until(future.done, 5.0)
    assert future.result().success and 'cleared' in future.result().message
