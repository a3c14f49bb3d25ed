"""Commander logic: every bad input and its defined reaction, with a fake clock."""

import math

from joint_solve import joint_band
import numpy as np
import pytest

from vsa_ros.control import Commander, CommanderConfig, Level, Mode
from vsa_ros.model import AntagonisticJoint, BUILT_LEVER, MechanismCurve
from vsa_ros.model.build import joint_model

J = 'finger_joint'


@pytest.fixture(scope='module')
def joint():
    return AntagonisticJoint(MechanismCurve.from_geometry(BUILT_LEVER))


def _commander(joint, config=CommanderConfig()):
    """The one commander over the single joint: a description of one joint."""
    return Commander(joint_model(joint), config)


def _motors(core, upper, lower, t):
    return core.on_motor_states({'motor_upper': upper, 'motor_lower': lower}, t)


def _joints(core, upper, lower, q, t):
    return core.on_joint_states({'lever_upper': upper, 'lever_lower': lower, J: q}, t)


def _targets(core):
    return tuple(core.setpoint.motor_rad)


@pytest.fixture
def core(joint):
    c = _commander(joint)
    _motors(c, 0.0, 0.0, 0.0)
    _joints(c, 0.0, 0.0, 0.0, 0.0)
    return c


def _run(core, t0, seconds, dt=0.01, joints=True):
    t = t0
    out = None
    for _ in range(int(seconds / dt)):
        t += dt
        _motors(core, *(np.nan_to_num(core.output)), t)
        if joints:
            _joints(core, 0.3, 0.3, 0.0, t)
        out, _ = core.step(t, dt)
    return out, t


def test_starts_from_the_measured_motors_and_ramps(joint):
    c = _commander(joint, CommanderConfig(max_motor_speed_rad_s=2.0))
    assert c.step(0.0, 0.01) == (None, [])          # nothing before motor_states
    _motors(c, 0.1, -0.1, 0.0)
    _joints(c, 0.0, 0.0, 0.0, 0.0)
    out, _ = c.step(0.0, 0.01)
    assert out[0] == pytest.approx(0.1 + 0.02) and out[1] == pytest.approx(-0.1 + 0.02)


def test_reaches_the_solved_targets(core):
    core.set_stiffness(J, 0.5)
    core.set_position(J, 0.1)
    out, _ = _run(core, 0.0, 3.0)
    assert out == pytest.approx(_targets(core))
    assert core.mode is Mode.RUNNING


@pytest.mark.parametrize('value', [math.nan, math.inf, -math.inf, -0.3, 0.0])
def test_bad_stiffness_is_rejected_and_the_last_held(core, value):
    before = core.setpoint
    events = core.set_stiffness(J, value)
    assert core.setpoint is before
    assert events[0].level == Level.WARN and events[0].field == 'stiffness_setpoint'
    assert repr(value) in events[0].message or str(value) in events[0].message


@pytest.mark.parametrize('value', [math.nan, math.inf])
def test_bad_position_is_rejected(core, value):
    before = core.setpoint
    events = core.set_position(J, value)
    assert core.setpoint is before and 'position_setpoint' in events[0].message


def test_unreachable_stiffness_is_clamped_to_the_limit(core, joint):
    events = core.set_stiffness(J, 50.0)
    span = joint_band(joint, 0.0)
    assert core.setpoint.stiffness_nm_per_rad == pytest.approx(span.maximum_nm_per_rad)
    assert 'clamped' in events[0].message and '50' in events[0].message
    core.set_stiffness(J, 1e-5)
    assert core.setpoint.stiffness_nm_per_rad == pytest.approx(span.minimum_nm_per_rad)


def test_position_beyond_range_is_clamped(core, joint):
    events = core.set_position(J, 2.0)
    assert core.setpoint.position_rad == pytest.approx(joint.joint_limit_rad)
    assert events[0].field == 'position_setpoint' and 'clamped' in events[0].message


def test_stale_joint_states_hold_the_motors(core):
    core.set_stiffness(J, 1.0)
    out, t = _run(core, 0.0, 0.3)
    held, t = _run(core, t, 1.0, joints=False)
    assert core.mode is Mode.HOLDING
    out2, events = core.step(t + 0.01, 0.01)
    assert np.array_equal(out2, held)
    _joints(core, 0.3, 0.3, 0.0, t + 0.02)
    _, events = core.step(t + 0.03, 0.01)
    assert core.mode is Mode.RUNNING and 'resuming' in events[0].message


def test_stale_motor_states_hold(core):
    core.step(0.1, 0.01)
    _joints(core, 0.3, 0.3, 0.0, 1.0)
    # A step 0.9 s late judges the sensors at the step before it (what arrived meanwhile
    # may still be queued behind it); the next one finds motor_states really missing.
    _, events = core.step(1.0, 0.01)
    assert core.mode is Mode.RUNNING and not events
    _, events = core.step(1.01, 0.01)
    assert core.mode is Mode.HOLDING and events[0].field == 'motor_states'


def test_still_holding_for_another_topic_says_which(core):
    """joint_states stale first, then motor_states stop too and the pots come back: still
    holding, now named for motor_states (once)."""
    core.set_stiffness(J, 1.0)
    _, t = _run(core, 0.0, 0.3)
    _, t = _run(core, t, 1.0, joints=False)
    assert core.mode is Mode.HOLDING
    events = []
    for i in range(150):                      # motors silent; the pots back after 0.5 s
        t += 0.01
        if i >= 50:
            _joints(core, 0.3, 0.3, 0.0, t)
        events += core.step(t, 0.01)[1]
    stale = [e for e in events if 'stale' in e.message]
    assert core.mode is Mode.HOLDING and [e.field for e in stale] == ['motor_states']
    assert not any('resuming' in e.message for e in events)


def test_nan_or_out_of_travel_joint_state_is_ignored(core):
    est, events = _joints(core, math.nan, 0.2, 0.0, 0.0)
    assert est is None and events[0].field == 'joint_states.lever_upper'
    est, events = _joints(core, 3.0, 0.2, 0.0, 0.0)
    assert est is None and 'lever_angle' in events[0].field


def test_motor_not_following_latches_a_fault_until_cleared(core):
    core.set_stiffness(J, 1.0)
    t, dt = 0.0, 0.01
    for _ in range(300):                             # motors never move: stuck at 0
        t += dt
        _motors(core, 0.0, 0.0, t)
        _joints(core, 0.0, 0.0, 0.0, t)
        out, events = core.step(t, dt)
        if core.mode is Mode.FAULT:
            break
    assert core.mode is Mode.FAULT and tuple(out) == (0.0, 0.0)
    assert 'not following' in events[0].message
    assert core.clear_faults()[0].message.startswith('tracking fault cleared')
    assert core.mode is Mode.RUNNING


def test_a_trajectory_planned_off_the_loop_starts_when_accepted_and_runs_whole(core):
    from vsa_ros.control.commander import TrajectoryState
    from vsa_ros.control.trajectory import TrajectoryRequest
    _run(core, 0.0, 0.3)
    request = TrajectoryRequest(('finger_joint',), (2.0,), ((0.3,),))
    events, job = core.request_trajectory(request, 0.3)
    assert job is not None and core.planning and not events
    out, t = _run(core, 0.3, 1.5)           # the plan takes 1.5 s: the joint holds
    assert core.mode is Mode.RUNNING and core.plan is None
    core.finish_trajectory(job.trajectory_id, job.result(), t)
    assert core.plan.start_s == pytest.approx(t)
    _, t_end = _run(core, t, 1.9)
    assert core.plan is not None                    # 2 s of it, not 2 - 1.5
    _run(core, t_end, 0.2)
    assert [u.state for u in core.status_updates][-1] is TrajectoryState.SUCCEEDED


def test_a_quick_check_failure_leaves_a_running_trajectory_alone(core):
    from vsa_ros.control.trajectory import TrajectoryRequest
    _run(core, 0.0, 0.3)
    core.set_trajectory(TrajectoryRequest(('finger_joint',), (2.0,), ((0.3,),)), 0.3)
    running_plan = core.plan
    events, job = core.request_trajectory(
        TrajectoryRequest(('finger_joint',), (1.0,), ((math.nan,),)), 0.4)
    assert job is None and core.plan is running_plan
    assert 'keeps doing what it did' in events[0].message
