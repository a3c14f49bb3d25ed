"""The hand commander's logic: coupled targets, per-joint reactions, per-finger holds and
faults, hand trajectories."""

import math

import numpy as np
import pytest

from vsa_ros.control.commander import Commander as HandCommander
from vsa_ros.control.commander import CommanderConfig, Level, Mode
from vsa_ros.control.trajectory import MotionLimits, TrajectoryRequest

CONFIG = CommanderConfig(initial_stiffness_nm_per_rad=0.6)


def running(hand, now=0.0):
    c = HandCommander(hand, CONFIG, MotionLimits())
    feed(c, c.setpoint.motor_rad, now)
    c.step(now, 0.01)
    assert all(f.mode is Mode.RUNNING for f in c.fingers)
    return c


def feed(c, motors, now, fingers=None):
    names = c.motor_names
    keep = [i for i, n in enumerate(names) if fingers is None or n.split('_')[0] in fingers]
    c.on_motor_states({names[i]: motors[i] for i in keep}, now)
    c.on_joint_states({n: v for n, v in pots(c).items()
                       if fingers is None or n.split('_')[0] in fingers}, now)


def pots(c, position=None):
    """What the pots read at the setpoint (every lever, then every joint)."""
    sp = c.setpoint
    levers = c.hand.lever_angles(sp.deflection_m)
    q = sp.position_rad if position is None else position
    return {**dict(zip(c.lever_names, levers, strict=True)),
            **dict(zip(c.hand.joint_names, q, strict=True))}


def settle(c, t0, seconds, dt=0.01, fingers=None):
    t = t0
    out = None
    while t < t0 + seconds:
        t += dt
        out, _ = c.step(t, dt)
        feed(c, out, t, fingers)
    return out, t


def test_the_output_goes_to_the_coupled_solve_of_the_requests(serial_hand):
    c = running(serial_hand)
    c.set_position('index_pip', 0.5)
    c.set_stiffness('index_dip', 0.25)
    out, _ = settle(c, 0.0, 5.0)
    q = np.zeros(9)
    q[1] = 0.5
    k = c.requested_stiffness.copy()
    assert k[2] == 0.25
    want = serial_hand.solve(q, c.setpoint.stiffness_nm_per_rad).motor_rad
    assert np.allclose(out, want, atol=1e-12)
    assert c.setpoint.position_rad[1] == 0.5


@pytest.mark.parametrize('value, reason', [(math.nan, 'stiffness_setpoint=nan rejected'),
                                           (-1.0, '=-1.0 rejected'), (math.inf, '=inf rejected')])
def test_a_bad_stiffness_of_one_joint_is_rejected_naming_it(serial_hand, value, reason):
    c = running(serial_hand)
    before = c.setpoint.motor_rad.copy()
    events = c.set_stiffness('thumb_pip', value)
    assert events[0].level is Level.WARN and events[0].field == 'thumb_pip/stiffness_setpoint'
    assert reason in events[0].message and 'thumb_pip' in events[0].message
    assert np.array_equal(c.setpoint.motor_rad, before)


def test_an_unreachable_stiffness_is_clamped_into_the_coupled_band(serial_hand):
    c = running(serial_hand)
    events = c.set_stiffness('middle_mcp', 0.05)
    assert any(e.field == 'middle_mcp/stiffness_setpoint' and 'clamped' in e.message
               and 'distal cables' in e.message for e in events)
    assert c.setpoint.stiffness_nm_per_rad[3] > 0.05


def test_a_position_beyond_the_range_is_clamped(serial_hand):
    c = running(serial_hand)
    events = c.set_position('index_dip', 2.0)
    assert events[0].field == 'index_dip/position_setpoint' and 'clamped' in events[0].message
    assert c.setpoint.position_rad[2] == pytest.approx(serial_hand.limit_rad[2])


def test_a_finger_with_stale_states_holds_and_the_others_go_on(serial_hand):
    c = running(serial_hand)
    _, t = settle(c, 0.0, 0.2)
    c.set_position('thumb_mcp', 0.4)
    events, frozen = [], None
    for _ in range(150):                     # the thumb's states stop coming
        t += 0.01
        out, ev = c.step(t, 0.01)
        events += ev
        if frozen is None and c.fingers[2].mode is Mode.HOLDING:
            frozen, index_then = out[c.fingers[2].motors], out[c.fingers[0].motors]
            c.set_position('index_mcp', 0.4)     # the index still moves
        feed(c, out, t, fingers=['index', 'middle'])
    assert c.fingers[2].mode is Mode.HOLDING and c.fingers[0].mode is Mode.RUNNING
    assert any(e.field == 'thumb/motor_states' and e.level is Level.ERROR for e in events)
    assert np.array_equal(c.output[c.fingers[2].motors], frozen)
    assert not np.allclose(c.output[c.fingers[0].motors], index_then)


def test_a_stalled_motor_faults_its_finger_only(serial_hand):
    c = running(serial_hand)
    t = 0.0
    c.set_position('middle_pip', 0.6)
    c.set_position('index_pip', 0.6)
    stalled = c.motor_names.index('middle_pip_upper')
    stuck = c.output[stalled]
    events = []
    for _ in range(400):
        t += 0.01
        out, ev = c.step(t, 0.01)
        events += ev
        measured = out.copy()
        measured[stalled] = stuck
        feed(c, measured, t)
    assert c.fingers[1].mode is Mode.FAULT
    assert c.fingers[0].mode is Mode.RUNNING and c.fingers[2].mode is Mode.RUNNING
    fault = [e for e in events if e.field == 'middle/motor_states']
    assert fault and 'middle_pip_upper' in fault[0].message
    assert c.clear_faults()[0].field == 'middle/fault'


def _request(names, times, rows):
    return TrajectoryRequest(tuple(names), tuple(times), tuple(tuple(r) for r in rows),
                             tuple(() for _ in rows), tuple(() for _ in rows))


def test_a_hand_trajectory_runs_and_ends_on_its_last_point(serial_hand):
    c = running(serial_hand)
    names = ['index_mcp', 'index_pip', 'index_dip_stiffness', 'thumb_mcp']
    events = c.set_trajectory(_request(names, [2.0, 4.0], [[0.2, 0.3, 0.25, 0.1],
                                                           [0.4, 0.5, 0.3, 0.2]]), 0.0)
    assert 'accepted' in events[0].message
    t, seen = 0.0, []
    while t < 4.5:
        t += 0.01
        out, ev = c.step(t, 0.01)
        seen += ev
        feed(c, out, t)
    assert any('succeeded' in e.message for e in seen)
    assert c.setpoint.position_rad[[0, 1, 6]] == pytest.approx([0.4, 0.5, 0.2])
    assert c.setpoint.stiffness_nm_per_rad[2] == pytest.approx(0.3)
    assert np.allclose(c.output, c.setpoint.motor_rad, atol=1e-6)


@pytest.mark.parametrize('names, rows, field', [
    (['index_knuckle'], [[0.1]], 'joint_names'),
    (['index_pip'], [[math.nan]], 'positions[index_pip]'),
    (['index_pip_stiffness'], [[-0.2]], 'positions[index_pip_stiffness]'),
    (['middle_mcp_stiffness'], [[0.05]], 'positions[middle_mcp_stiffness]'),
    (['thumb_dip'], [[1.4]], 'positions[thumb_dip]'),
])
def test_a_bad_hand_trajectory_is_rejected_naming_the_field(serial_hand, names, rows, field):
    c = running(serial_hand)
    before = c.setpoint.motor_rad.copy()
    events = c.set_trajectory(_request(names, [1.0], rows), 0.0)
    assert events[0].level is Level.WARN and 'rejected' in events[0].message
    assert events[0].field == f'joint_trajectory.{field}'
    assert c.plan is None and np.array_equal(c.setpoint.motor_rad, before)


def test_a_too_fast_trajectory_is_rejected(serial_hand):
    c = running(serial_hand)
    events = c.set_trajectory(_request(['index_mcp'], [0.05], [[1.0]]), 0.0)
    assert events[0].field == 'joint_trajectory.time_from_start' and 'too fast' in \
        events[0].message


def test_trajectory_status_follows_the_single_joints_states(serial_hand):
    from vsa_ros.control.commander import TrajectoryState as S
    c = running(serial_hand)
    c.set_trajectory(_request(['index_pip'], [1.0], [[math.nan]]), 0.0)
    c.set_trajectory(_request(['index_pip'], [0.5], [[0.3]]), 0.0)
    t = 0.0
    while t < 0.7:
        t += 0.01
        out, _ = c.step(t, 0.01)
        feed(c, out, t)
    c.set_trajectory(_request(['index_pip'], [2.0], [[0.1]]), t)
    c.step(t + 0.01, 0.01)
    c.set_position('index_pip', 0.2, t + 0.02)
    updates = [(u.trajectory_id, u.state) for u in c.status_updates]
    assert updates == [(1, S.REJECTED), (2, S.ACCEPTED), (2, S.EXECUTING), (2, S.SUCCEEDED),
                       (3, S.ACCEPTED), (3, S.EXECUTING), (3, S.PREEMPTED)]
    rejected = c.status_updates[0]
    assert (rejected.index, rejected.field) == (0, 'positions[index_pip]')
    assert math.isnan(rejected.value)
    assert c.status_updates[-1].reason == 'cancelled by position_setpoint'


def test_joint_states_may_come_per_joint_and_the_oldest_joint_counts(serial_hand):
    c = HandCommander(serial_hand, CONFIG, MotionLimits())
    c.on_motor_states(dict(zip(c.motor_names, c.setpoint.motor_rad, strict=True)), 0.0)
    for j, (name, value) in enumerate(pots(c).items()):      # one message per channel
        c.on_joint_states({name: value}, 0.01 * j)
    c.step(0.1, 0.01)
    assert all(f.mode is Mode.RUNNING for f in c.fingers)
    t = 0.1
    for _ in range(80):             # index_dip alone stops coming: the index finger holds
        t += 0.01
        c.on_motor_states(dict(zip(c.motor_names, c.output, strict=True)), t)
        c.on_joint_states({n: v for n, v in pots(c).items() if n != 'index_dip'}, t)
        c.step(t, 0.01)
    assert [f.mode for f in c.fingers] == [Mode.HOLDING, Mode.RUNNING, Mode.RUNNING]


def test_a_trajectory_is_planned_off_the_loop_and_its_clock_starts_when_accepted(serial_hand):
    from vsa_ros.control.commander import TrajectoryState as S
    c = running(serial_hand)
    events, job = c.request_trajectory(_request(['index_pip'], [1.0], [[0.4]]), 0.0)
    assert job is not None and c.planning and c.plan is None
    t = 0.0
    for _ in range(300):            # planning takes 3 s: the loop goes on, the hand holds
        t += 0.01
        out, ev = c.step(t, 0.01)
        feed(c, out, t)
        assert not any(e.level > Level.OK for e in ev), ev
    c.finish_trajectory(job.trajectory_id, job.run(), t)
    assert c.plan.start_s == pytest.approx(t)        # nothing of it is cut
    assert [u.state for u in c.status_updates] == [S.ACCEPTED]
    assert c.desired(t + 0.5).position_rad[1] < 0.4
    assert c.desired(t + 1.0).position_rad[1] == pytest.approx(0.4)


def test_a_setpoint_while_a_trajectory_is_planned_preempts_it_before_it_starts(serial_hand):
    from vsa_ros.control.commander import TrajectoryState as S
    c = running(serial_hand)
    _, job = c.request_trajectory(_request(['index_pip'], [1.0], [[0.4]]), 0.0)
    c.set_position('index_pip', 0.2, 0.1)
    assert c.finish_trajectory(job.trajectory_id, job.run(), 0.2) == []
    assert c.plan is None and c.requested_position[1] == 0.2
    assert [(u.state, u.reason) for u in c.status_updates] == [
        (S.PREEMPTED, 'cancelled by position_setpoint before it started')]


def test_sensors_that_arrive_after_a_late_step_do_not_send_the_fingers_holding(serial_hand):
    c = running(serial_hand)
    out, t = settle(c, 0.0, 0.5)
    # The executor was busy for 2 s: the next step comes before the queued messages.
    t += 2.0
    out, events = c.step(t, 0.01)
    assert all(f.mode is Mode.RUNNING for f in c.fingers), events
    feed(c, out, t)
    out, events = c.step(t + 0.01, 0.01)
    assert all(f.mode is Mode.RUNNING for f in c.fingers), events
    # A sensor that has really stopped is still found one step later.
    t += 0.01
    for _ in range(60):
        t += 0.01
        out, events = c.step(t, 0.01)
    assert all(f.mode is Mode.HOLDING for f in c.fingers)


def test_a_stiffness_held_at_the_edge_of_its_band_does_not_make_a_motion_infeasible(
        serial_hand):
    c = running(serial_hand)
    c.set_stiffness('index_mcp', 1e-3)          # clamped to the bottom of its band
    settle(c, 0.0, 3.0)
    events = c.set_trajectory(_request(['index_pip', 'index_dip'], [8.0], [[0.4, 0.3]]), 3.0)
    assert any('accepted' in e.message for e in events), events


def test_a_hand_trajectory_stamped_in_the_past_runs_its_rest_or_is_refused_when_over(
        serial_hand):
    import dataclasses
    c = running(serial_hand)
    request = _request(['index_pip'], [2.0], [[0.4]])
    events = c.set_trajectory(dataclasses.replace(request, start_s=-1.5), 0.0)
    assert 'accepted' in events[-1].message and c.plan.start_s == -1.5
    assert c.desired(0.0).position_rad[1] > 0.2     # 1.5 s of 2 already due: sampled from there
    events = c.set_trajectory(dataclasses.replace(request, start_s=-5.0), 0.1)
    assert events[-1].field == 'joint_trajectory.header.stamp' and 'over' in \
        events[-1].message



def test_statuses_name_the_trajectory_they_belong_to(serial_hand):
    from vsa_ros.control.commander import TrajectoryState as S
    c = running(serial_hand)
    c.set_trajectory(_request(['index_pip'], [1.0], [[0.3]]), 0.0)          # 1 runs
    c.set_trajectory(_request(['index_pip'], [1.0], [[math.nan]]), 0.1)     # 2 rejected
    t = 0.1
    while t < 1.3:
        t += 0.01
        out, _ = c.step(t, 0.01)
        feed(c, out, t)
    c.set_trajectory(_request(['index_pip'], [2.0], [[0.1]]), t)            # 3 runs
    c.set_trajectory(_request(['index_pip'], [2.0], [[0.2]]), t + 0.5)      # 4 preempts 3
    updates = [(u.trajectory_id, u.state) for u in c.status_updates]
    assert updates == [(1, S.ACCEPTED), (2, S.REJECTED), (1, S.EXECUTING), (1, S.SUCCEEDED),
                       (3, S.ACCEPTED), (3, S.PREEMPTED), (4, S.ACCEPTED)]


def test_a_trajectory_accepted_while_the_motors_are_on_their_way_does_not_jump_them(
        serial_hand):
    """Just after start-up the motors are still slewing to the setpoint (rate-limited): a
    trajectory planned from the setpoint then starts far from where they are. The targets
    go there at the motion's speed (with headroom), not in one step (seen: every finger's
    distal motor 2 rad behind at once, a tracking fault a second later)."""
    c = HandCommander(serial_hand, CONFIG, MotionLimits())
    start = np.zeros(len(c.motor_names))             # the motors at 0, not at the setpoint
    c.on_motor_states(dict(zip(c.motor_names, start, strict=True)), 0.0)
    c.on_joint_states(pots(c), 0.0)
    c.step(0.0, 0.01)
    assert all(f.mode is Mode.RUNNING for f in c.fingers)
    assert np.abs(c.setpoint.motor_rad - start).max() > 1.0
    names = tuple(serial_hand.joint_names)
    c.set_trajectory(TrajectoryRequest(names, (2.0,), ((0.1,) * len(names),)), 0.01)
    assert c.plan is not None
    before = c.output.copy()
    out, _ = c.step(0.02, 0.01)
    limit = 1.2 * max(CONFIG.max_motor_speed_rad_s, MotionLimits().max_motor_speed_rad_s) * 0.01
    assert np.abs(out - before).max() <= limit + 1e-12
    assert c.output_velocity is not None              # still along the trajectory
