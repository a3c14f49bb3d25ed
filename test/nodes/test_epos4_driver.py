"""epos4_driver node against two VirtualEpos4 on a virtual channel, over real DDS."""

import itertools
import math
import time

from can_joint import VirtualCanJoint
from diagnostic_msgs.msg import DiagnosticArray
import pytest
import rclpy
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from spin_thread import SpinThread
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from vsa_ros.epos4.cia402 import State
from vsa_ros.model import AntagonisticJoint, BUILT_LEVER, MechanismCurve
from vsa_ros.nodes._ros import events_executor
from vsa_ros.nodes.epos4_driver import Epos4DriverNode
from vsa_ros.sim.plant import PlantParams

_n = itertools.count()


@pytest.fixture
def driver():
    channel = f'driver_test_{next(_n)}_{time.monotonic_ns()}'
    joint = VirtualCanJoint(channel, PlantParams(AntagonisticJoint(
        MechanismCurve.from_geometry(BUILT_LEVER))))
    joint.start()
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = Epos4DriverNode(context=ctx, namespace='/drv', parameter_overrides=[
        Parameter('bus.can0.interface', value='virtual'),
        Parameter('bus.can0.channel', value=channel),
        Parameter('command_timeout_s', value=0.3)])
    probe = rclpy.create_node('probe', namespace='/drv', context=ctx)
    got = {'states': [], 'diag': [], 'pots': {}}
    probe.create_subscription(JointState, 'motor_states', got['states'].append, 50)
    probe.create_subscription(DiagnosticArray, '/diagnostics',
                              lambda m: got['diag'].extend(m.status), 50)
    for ch in ('lever_upper', 'lever_lower', 'finger_joint'):
        probe.create_subscription(Float64, f'pot_raw/{ch}',
                                  lambda m, ch=ch: got['pots'].__setitem__(ch, m.data), 10)
    commands = probe.create_publisher(JointState, 'motor_commands', 10)
    executor = events_executor(ctx)
    executor.add_node(node)
    executor.add_node(probe)
    spinner = SpinThread(executor)
    yield node, probe, commands, got, joint
    spinner.stop()
    node.shutdown()
    node.destroy_node()
    probe.destroy_node()
    rclpy.shutdown(context=ctx)
    joint.stop()


def _wait(predicate, timeout=5.0, each=None):
    """Until `predicate`; `each` called every 20 ms meanwhile (a command streamed as the
    commander streams it: the driver holds a motor whose commands stop for
    command_timeout_s, and a starved cycle moves slower than the commands ask)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        if each is not None:
            each()
        time.sleep(0.02)
    return predicate()


def _command(pub, upper, lower):
    pub.publish(JointState(name=['motor_upper', 'motor_lower'], position=[upper, lower]))


def test_commands_move_the_motors_and_states_and_pots_are_published(driver):
    node, probe, commands, got, joint = driver
    assert _wait(lambda: commands.get_subscription_count() > 0)
    for i in range(1, 41):
        _command(commands, 0.03 * i, 0.02 * i)
        time.sleep(0.01)
    assert _wait(lambda: got['states'] and abs(got['states'][-1].position[0] - 1.2) < 1e-3,
                 each=lambda: _command(commands, 1.2, 0.8))
    assert got['states'][-1].position[1] == pytest.approx(0.8, abs=1e-3)
    assert joint.upper.position_rad(150.0) == pytest.approx(1.2, abs=1e-3)
    assert _wait(lambda: len(got['pots']) == 3)
    # The joint is still settling when the motors arrive: wait for the pot to follow it.
    assert _wait(lambda: abs(got['pots']['finger_joint']
                             - (2.5 + 0.955 * joint.state.position_rad)) < 0.02), \
        (got['pots'], joint.state.position_rad)


def test_a_silent_drives_pots_are_not_republished(driver):
    """A drive that stops sending (its TPDO2 with the analog inputs) has its pots' last
    readings withheld within three TPDO2 periods, not repeated as if new; the other
    drive's pot goes on."""
    node, probe, commands, got, joint = driver
    counts = {'lever_upper': 0, 'lever_lower': 0, 'finger_joint': 0}
    for ch in counts:
        probe.create_subscription(Float64, f'pot_raw/{ch}',
                                  lambda m, ch=ch: counts.__setitem__(ch, counts[ch] + 1), 10)
    assert _wait(lambda: all(counts.values()))
    joint.upper.stop()                       # silent: no TPDOs, no heartbeat
    time.sleep(0.3)
    before = dict(counts)
    time.sleep(0.5)
    assert counts['lever_upper'] == before['lever_upper']
    assert counts['finger_joint'] == before['finger_joint']
    assert counts['lever_lower'] > before['lever_lower'] + 20     # 100 Hz: about 50


def test_stale_commands_hold_and_report(driver):
    node, probe, commands, got, joint = driver
    assert _wait(lambda: any('motor_commands older' in s.message for s in got['diag']), 5.0)
    status = next(s for s in got['diag'] if 'motor_commands older' in s.message)
    assert status.level == b'\x02'


def test_bad_targets_are_rejected_and_the_previous_kept(driver, capfd):
    node, probe, commands, got, joint = driver
    assert _wait(lambda: commands.get_subscription_count() > 0)
    assert _wait(lambda: got['states'] and abs(got['states'][-1].position[0] - 0.5) < 1e-3,
                 each=lambda: _command(commands, 0.5, 0.5))
    _command(commands, math.nan, 0.5)
    _command(commands, 20.0, 0.5)
    time.sleep(0.3)
    err = capfd.readouterr().err
    assert 'motor_upper target nan' in err and 'motor_upper target 20.0000 rad outside' in err
    assert got['states'][-1].position[0] == pytest.approx(0.5, abs=1e-3)


def test_drive_fault_is_reported_and_cleared_by_service(driver):
    node, probe, commands, got, joint = driver
    joint.upper.inject_fault(0x3210, 0x04)
    ok = _wait(lambda: any('overvoltage' in s.message for s in got['diag']))
    assert ok, [(s.name, s.message) for s in got['diag']][-6:]
    client = probe.create_client(Trigger, 'drives/clear_faults')
    assert client.wait_for_service(timeout_sec=5.0)
    future = client.call_async(Trigger.Request())
    assert _wait(future.done)
    assert future.result().success, future.result().message
    assert node.drives['motor_upper'].state is State.OPERATION_ENABLED
    quick = probe.create_client(Trigger, 'drives/quick_stop')
    assert quick.wait_for_service(timeout_sec=5.0)
    future = quick.call_async(Trigger.Request())
    assert _wait(future.done) and future.result().success
    assert _wait(lambda: joint.upper.state is State.QUICK_STOP_ACTIVE)


def _stream(pub, upper, lower, until, timeout=5.0):
    """Command (upper, lower) at 50 Hz (commands older than 0.3 s are stale) until `until`."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not until():
        _command(pub, upper, lower)
        time.sleep(0.02)
    return until()


def test_effort_is_the_cable_tension_and_a_stall_holds_the_motor_until_cleared(driver):
    node, probe, commands, got, joint = driver
    assert _wait(lambda: commands.get_subscription_count() > 0)
    assert _stream(commands, 2.0, 2.0, lambda: got['states'] and      # both taut (24 mm)
                   abs(got['states'][-1].position[0] - 2.0) < 1e-3)
    # effort: the torque the cable puts on the pulley [N·m], as sim_plant's, from the
    # tension the current says (N). The published message is a little older than the
    # drive's status: compared once both have settled (a starved CI run: 6 % apart while
    # the cable still stretched).
    def effort_is_the_tension():
        tension = node.drives['motor_upper'].status().tension_n
        effort = got['states'][-1].effort[0]
        return tension > 1.0 and abs(effort - tension * 0.011972) <= 0.05 * tension * 0.011972
    assert _wait(effort_is_the_tension, timeout=20.0), \
        (got['states'][-1].effort[0], node.drives['motor_upper'].status().tension_n)
    joint.upper.stalled = True
    deadline = time.monotonic() + 5.0
    while time.monotonic() < deadline and \
            not any('motor_upper stalled' in s.message for s in got['diag']):
        _command(commands, 2.03, 2.0)                # inside the following-error window
        time.sleep(0.02)
    named = [s for s in got['diag'] if 'motor_upper stalled' in s.message]
    assert named and named[-1].level == b'\x02', [s.message for s in got['diag']][-4:]
    assert 'A limit' in named[-1].message and 'drives/clear_faults' in named[-1].message
    assert node.drives['motor_upper'].state is State.OPERATION_ENABLED   # held, no fault
    joint.upper.stalled = False
    for _ in range(10):                              # ignored while latched
        _command(commands, 2.03, 2.0)
        time.sleep(0.02)
    assert joint.upper.position_rad(150.0) == pytest.approx(2.0, abs=2e-3)
    client = probe.create_client(Trigger, 'drives/clear_faults')
    assert client.wait_for_service(timeout_sec=5.0)
    future = client.call_async(Trigger.Request())
    assert _wait(future.done) and future.result().success
    assert _stream(commands, 2.03, 2.0, lambda: abs(joint.upper.position_rad(150.0) - 2.03) < 1e-3)


def test_a_jammed_cable_is_named_from_its_tension_and_held(driver):
    node, probe, commands, got, joint = driver
    assert _wait(lambda: commands.get_subscription_count() > 0)
    assert _stream(commands, 2.0, 2.0, lambda: got['states'] and
                   abs(got['states'][-1].position[1] - 2.0) < 1e-3)
    load = node.drives['motor_lower'].load
    joint.lower.jam_torque_nm = load.current_a(100.0) * load.torque_constant_nm_per_a
    deadline = time.monotonic() + 5.0
    while time.monotonic() < deadline and \
            not any('motor_lower: cable tension' in s.message for s in got['diag']):
        _command(commands, 2.0, 2.0)
        time.sleep(0.02)
    named = [s for s in got['diag'] if 'motor_lower: cable tension' in s.message]
    assert named and 'jammed' in named[-1].message and '65 N' in named[-1].message, \
        [s.message for s in got['diag']][-4:]
    assert named[-1].level == b'\x02'
