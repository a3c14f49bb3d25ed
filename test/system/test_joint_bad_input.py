"""Bad input over DDS: each gets a log line and a diagnostic naming it, and its reaction."""

import math

from harness import JointHarness
from joint_solve import joint_band
import pytest
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState


@pytest.fixture(scope='module')
def joint():
    harness = JointHarness()
    harness.command_setpoint(0.4, 0.1)
    yield harness
    harness.close()


def _commander_status(joint, text, timeout=3.0):
    found = []

    def seen():
        # The status that reported it names it in its message; the periodic ones after it
        # (level back to OK) still carry it as last_event: prefer the former.
        statuses = joint.statuses('commander')
        found[:] = [s for s in statuses if text in s.message] or \
            [s for s in statuses if text in joint.diag_value(s, 'last_event')]
        return bool(found)
    assert joint.wait_until(seen, timeout), f'no commander diagnostic mentioning {text!r}'
    return found[-1]


@pytest.mark.parametrize('value, shown', [(math.nan, 'nan'), (math.inf, 'inf'),
                                          (-math.inf, '-inf'), (-0.3, '-0.3'), (0.0, '0.0')])
def test_bad_stiffness_is_rejected_and_the_last_held(joint, capfd, value, shown):
    joint.publish('stiffness_setpoint', value)
    status = _commander_status(joint, f'stiffness_setpoint={shown}')
    assert status.level == b'\x01'                              # WARN
    assert float(joint.diag_value(status, 'stiffness_applied_nm_per_rad')) == \
        pytest.approx(0.4)
    joint.sleep(0.2)
    err = capfd.readouterr().err
    assert f'stiffness_setpoint={shown} rejected' in err


def test_unreachable_stiffness_is_clamped(joint):
    k_max = joint_band(joint.nodes['commander'].core.hand.joints[0], 0.1).maximum_nm_per_rad
    joint.publish('stiffness_setpoint', 40.0)
    status = _commander_status(joint, 'stiffness_setpoint=40')
    assert 'clamped' in joint.diag_value(status, 'last_event')
    assert float(joint.diag_value(status, 'stiffness_applied_nm_per_rad')) == \
        pytest.approx(k_max, rel=1e-3)
    joint.settle()
    assert joint.probe.get('sim/stiffness') == pytest.approx(k_max, rel=0.03)
    joint.command_setpoint(0.4, 0.1)


@pytest.mark.parametrize('value', [math.nan, math.inf])
def test_bad_position_is_rejected(joint, value):
    joint.publish('position_setpoint', value)
    status = _commander_status(joint, f'position_setpoint={value!r}')
    assert float(joint.diag_value(status, 'position_applied_rad')) == pytest.approx(0.1)


def test_position_beyond_the_joint_range_is_clamped(joint):
    joint.publish('position_setpoint', 2.0)
    status = _commander_status(joint, 'position_setpoint=2')
    assert float(joint.diag_value(status, 'position_applied_rad')) == pytest.approx(1.309)
    assert joint.settle() == pytest.approx(1.309, abs=0.01)
    joint.command_setpoint(0.4, 0.1)


@pytest.mark.parametrize('names, positions, text', [
    (['lever_upper', 'lever_lower', 'finger_joint'], [0.1, 0.2], 'position'),
    (['lever_upper', 'finger_joint'], [0.1, 0.2], 'missing'),
    (['lever_upper', 'lever_upper', 'finger_joint'], [0.1, 0.1, 0.0], 'duplicated'),
])
def test_malformed_joint_state_is_rejected(joint, names, positions, text):
    msg = JointState(name=names, position=positions)
    joint.probe.joint_states_pub.publish(msg)
    _commander_status(joint, 'joint_states rejected')
    status = _commander_status(joint, text)
    assert 'joint_states' in joint.diag_value(status, 'last_event')


def test_bad_sim_inputs_are_rejected_and_the_sim_keeps_running(joint, capfd):
    joint.publish('sim/external_torque', math.nan)
    joint.sleep(0.3)
    assert 'sim/external_torque=nan rejected' in capfd.readouterr().err
    result = joint.nodes['sim_plant'].set_parameters(
        [Parameter('fault.stall_motor', value='motor_sideways')])[0]
    assert not result.successful and 'fault.stall_motor' in result.reason


def test_nodes_still_work_after_all_that(joint):
    assert joint.command_setpoint(0.8, -0.2) == pytest.approx(-0.2, abs=0.01)
