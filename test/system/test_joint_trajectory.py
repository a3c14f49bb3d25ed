"""joint_trajectory over DDS against the simulated joint: tracking, a stiffness ramp that
leaves the position alone, every rejection class, preemption, cancel, a fault."""

import math

from harness import JointHarness
import numpy as np
import pytest
from rclpy.parameter import Parameter

from vsa_ros.nodes._convert import make_trajectory

Q, K = 'finger_joint', 'finger_joint_stiffness'


@pytest.fixture
def joint():
    harness = JointHarness()
    harness.command_setpoint(1.0, 0.0)
    yield harness
    harness.close()


def _send(joint, times, columns, velocities=None):
    """Publish a trajectory; returns the id the commander gives it (ids count up)."""
    core = joint.nodes['commander'].core
    before = core.last_trajectory_id
    joint.probe.trajectories.publish(make_trajectory(times, columns, velocities))
    assert joint.wait_until(lambda: core.last_trajectory_id > before, 2.0)
    return core.last_trajectory_id


def _states(joint, tid, final, timeout=10.0):
    assert joint.wait_until(lambda: final in joint.probe.trajectory_states(tid), timeout), \
        (joint.probe.trajectory_states(tid), joint.probe.trajectory_message(tid))
    return joint.probe.trajectory_states(tid)


def _tracking_rms(series, t_from, t_to):
    truth = np.array(series['truth'])
    desired = np.array(series['desired'])
    mask = (desired[:, 0] >= t_from) & (desired[:, 0] <= t_to)
    q_truth = np.interp(desired[mask, 0], truth[:, 0], truth[:, 1])
    return float(np.sqrt(np.mean((q_truth - desired[mask, 1]) ** 2)))


def test_a_sine_is_tracked(joint):
    t = np.arange(1, 61) * 0.05                        # 3 s: 1.5 periods at 0.5 Hz
    q = 0.2 * np.sin(2 * np.pi * 0.5 * t)
    qd = 0.2 * np.pi * np.cos(2 * np.pi * 0.5 * t)
    joint.probe.start_recording()
    start = joint.probe.now_s()
    tid = _send(joint, t, {Q: q, K: np.full_like(t, 1.0)}, {Q: qd, K: np.zeros_like(t)})
    assert _states(joint, tid, 'succeeded') == ['accepted', 'executing', 'succeeded']
    series = joint.probe.stop_recording()
    assert joint.probe.now_s() - start >= 2.9        # it ran its 3 s (of the joint's clock)
    t0 = series['desired'][0][0]
    rms = _tracking_rms(series, t0 + 1.0, t0 + 3.0)
    assert rms < 0.01, rms
    assert abs(joint.settle() - q[-1]) < 0.003


def test_a_stiffness_ramp_leaves_the_position_alone(joint):
    joint.command_setpoint(0.3, 0.2)
    joint.probe.start_recording()
    tid = _send(joint, [3.0], {K: [1.0]})
    _states(joint, tid, 'succeeded')
    joint.sleep(0.5)
    series = joint.probe.stop_recording()
    q = np.array(series['truth'])[:, 1]
    assert np.max(np.abs(q - 0.2)) < 0.01, np.max(np.abs(q - 0.2))
    assert joint.probe.get('sim/stiffness') == pytest.approx(1.0, rel=0.03)


@pytest.mark.parametrize('columns, times, field', [
    ({'elbow': [0.1]}, [1.0], 'joint_names'),
    ({Q: [math.nan]}, [1.0], 'positions[finger_joint]'),
    ({K: [math.inf]}, [1.0], 'positions[finger_joint_stiffness]'),
    ({Q: [0.1, 0.2]}, [1.0, 0.5], 'time_from_start'),
    ({Q: [3.0]}, [1.0], 'positions[finger_joint]'),
    ({K: [40.0]}, [1.0], 'positions[finger_joint_stiffness]'),
    ({Q: [0.9]}, [0.05], 'time_from_start'),
])
def test_each_rejection_is_reported_and_nothing_moves(joint, columns, times, field):
    before = joint.probe.get('command')
    tid = _send(joint, times, columns)
    assert _states(joint, tid, 'rejected') == ['rejected']
    message = joint.probe.trajectory_message(tid)
    assert field in message, message
    joint.sleep(0.3)
    assert joint.probe.get('command') == pytest.approx(before, abs=1e-9)


def test_a_new_trajectory_preempts_without_a_jump(joint):
    joint.probe.start_recording()
    first = _send(joint, [3.0], {Q: [0.4]})
    joint.sleep(1.2)
    second = _send(joint, [2.0], {Q: [-0.2], K: [0.6]})
    assert _states(joint, first, 'preempted')[-1] == 'preempted'
    _states(joint, second, 'succeeded')
    series = joint.probe.stop_recording()
    desired = np.array(series['desired'])
    steps = np.abs(np.diff(desired[:, 1]))
    assert steps.max() < 0.02, steps.max()                  # 100 Hz samples, no jump
    assert np.abs(np.diff(desired[:, 2])).max() < 0.02
    assert abs(joint.settle() + 0.2) < 0.003


def test_a_setpoint_cancels_a_trajectory_and_keeps_the_other_quantity(joint):
    tid = _send(joint, [3.0], {Q: [0.3], K: [0.5]})
    joint.sleep(1.5)
    joint.publish('position_setpoint', -0.1)
    states = _states(joint, tid, 'preempted')
    assert 'cancelled by position_setpoint' in joint.probe.trajectory_message(tid), states
    core = joint.nodes['commander'].core
    k_then = core.setpoint.stiffness_nm_per_rad
    assert 0.5 < k_then < 1.0                         # where the ramp was, not its end
    assert abs(joint.settle() + 0.1) < 0.003


def test_a_fault_during_a_trajectory_aborts_it_and_holds(joint):
    tid = _send(joint, [4.0], {Q: [0.5]})
    joint.sleep(1.0)
    joint.nodes['sim_plant'].set_parameters([Parameter('fault.stall_motor', value='motor_upper')])
    _states(joint, tid, 'aborted', timeout=8.0)
    assert 'not following' in joint.probe.trajectory_message(tid)
    assert joint.nodes['commander'].core.plan is None
