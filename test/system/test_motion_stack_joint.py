"""The simulated joint (`vsa-bringup sim`, its own process) through the motion stack, from
this process as MoveIt or rqt_joint_trajectory_controller would: FollowJointTrajectory goals
valid, partial, invalid, out of tolerance, cancelled and preempted, with JTC's results and
motion to match; robot_description, /tf_static and /tf checked against the description's
forward kinematics."""

from __future__ import annotations

from builtin_interfaces.msg import Time
from motion_client import goal, MotionClient
import numpy as np
import pytest
from rcl_interfaces.srv import GetParameters
from rclpy.parameter import parameter_value_to_python
from stack_cli import _start, _stop
from trajectory_msgs.msg import JointTrajectoryPoint

from vsa_ros.description.description import description_path, load_description
from vsa_ros.description.urdf import description_urdf

NS = 'motion_joint'
Q, K = 'finger_joint', 'finger_joint_stiffness'
SUCCEEDED, CANCELED, ABORTED = 4, 5, 6
TF_HASH = 'RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087'


@pytest.fixture(scope='module')
def joint():
    proc = _start('sim', '--namespace', NS)
    client = MotionClient(NS)
    try:
        client.wait_running(K, 0.3)
        yield client
    finally:
        client.close()
        _stop(proc)


def _columns(outcome, name, part='desired'):
    """One column of the goal's feedback (desired, actual or error) and the stamps."""
    fb = outcome.feedback
    i = fb[0].feedback.joint_names.index(name)
    stamps = np.array([m.feedback.header.stamp.sec + m.feedback.header.stamp.nanosec * 1e-9
                       for m in fb])
    return stamps, np.array([getattr(m.feedback, part).positions[i] for m in fb])


def test_a_goal_moves_the_joint_and_succeeds_with_feedback_at_the_control_rate(joint):
    outcome = joint.run(goal([(1.5, {Q: 0.1, K: 0.6}), (3.0, {Q: 0.2, K: 0.6})],
                             tolerance={Q: 0.02, K: 0.1}, goal_time_s=2.0))
    assert (outcome.status, outcome.code) == (SUCCEEDED, 0), outcome.message
    stamps, desired = _columns(outcome, Q)
    _, actual = _columns(outcome, Q, 'actual')
    # The last feedback is that of the step that ended the goal, past the trajectory's end:
    # its last point itself (a step before the end is 1e-7 rad short of it).
    assert desired[-1] == pytest.approx(0.2, abs=1e-9)
    assert abs(actual[-1] - 0.2) < 0.02
    # Feedback at control steps (10 ms apart on the joint's clock; a starved machine may
    # run fewer of them, never between them), all along the 3 s.
    steps = np.diff(stamps) / 0.01
    assert steps.min() > 0.9 and np.abs(steps - np.round(steps)).max() < 0.1, steps
    assert stamps[-1] - stamps[0] >= 2.9
    _, stiffness = _columns(outcome, K, 'actual')
    assert stiffness[-1] == pytest.approx(0.6, rel=0.1)


def test_a_partial_goal_holds_the_joints_it_does_not_name(joint):
    assert joint.run(goal([(1.5, {Q: 0.05, K: 0.5})])).code == 0
    outcome = joint.run(goal([(1.5, {K: 0.7})]))
    assert outcome.code == 0, outcome.message
    _, position = _columns(outcome, Q)
    assert np.ptp(position) < 1e-9 and position[0] == pytest.approx(0.05, abs=1e-6)
    _, stiffness = _columns(outcome, K)
    assert stiffness[-1] == pytest.approx(0.7, abs=2e-3)           # (a step before the end)


@pytest.mark.parametrize('points, code, words', [
    ([(1.0, {'elbow': 0.1})], -2, "joint_names=['elbow']"),
    ([(1.0, {Q: float('nan')})], -1, 'point 0 positions[finger_joint]=nan'),
    ([(1.0, {Q: 0.1}), (0.5, {Q: 0.2})], -1, 'point 1 time_from_start=0.5'),
    ([(1.0, {K: -0.3})], -1, 'point 0 positions[finger_joint_stiffness]=-0.3'),
])
def test_an_invalid_goal_is_aborted_with_its_code_naming_the_point_and_leaves_the_joint(
        joint, points, code, words):
    before = joint.run(goal([(1.5, {Q: 0.0, K: 0.5})]))
    assert before.code == 0
    outcome = joint.run(goal(points))
    assert (outcome.status, outcome.code) == (ABORTED, code)
    assert words in outcome.message, outcome.message


def test_an_old_header_stamp_is_refused(joint):
    # 1 ns after the joint's clock began (0 would mean "now"): a 0.2 s trajectory from
    # then is long over (the fixture's first goal alone took 0.5 s of that clock).
    outcome = joint.run(goal([(0.2, {Q: 0.1})], stamp=Time(sec=0, nanosec=1)))
    assert (outcome.status, outcome.code) == (ABORTED, -3), outcome.message
    assert 'header.stamp' in outcome.message


def test_out_of_the_path_tolerance_it_aborts_and_holds(joint):
    assert joint.run(goal([(1.5, {Q: 0.0, K: 0.5})])).code == 0
    outcome = joint.run(goal([(1.5, {Q: 0.4})], path={Q: 1e-4}))
    assert (outcome.status, outcome.code) == (ABORTED, -4), outcome.message
    assert outcome.message.startswith('finger_joint: desired')
    assert 'path tolerance 0.0001' in outcome.message
    # It held where the trajectory had the joint: the joint stops short of the goal.
    state = joint.run(goal([(0.3, {K: 0.5})]))
    _, held = _columns(state, Q)
    assert held[-1] < 0.3


def test_the_goal_tolerance_not_met_in_time_is_a_violation(joint):
    outcome = joint.run(goal([(1.5, {Q: 0.1, K: 0.5})], tolerance={Q: 1e-7},
                             goal_time_s=0.3))
    assert (outcome.status, outcome.code) == (ABORTED, -5), outcome.message
    assert 'goal_time_tolerance 0.3 s' in outcome.message


def test_a_cancelled_goal_holds_where_it_was(joint):
    assert joint.run(goal([(1.5, {Q: 0.0, K: 0.5})])).code == 0
    outcome = joint.send(goal([(4.0, {Q: 0.4})]))
    assert joint.wait_until(lambda: len(outcome.feedback) > 80, 60)
    joint.cancel(outcome)
    assert outcome.done.wait(60)
    assert outcome.status == CANCELED and outcome.code == 0
    _, desired = _columns(outcome, Q)
    after = joint.run(goal([(0.3, {K: 0.5})]))
    _, held = _columns(after, Q)
    assert 0.0 < held[-1] < 0.3 and held[-1] == pytest.approx(desired[-1], abs=0.01)


def _preempted(joint, preempt, words):
    assert joint.run(goal([(1.5, {Q: 0.0, K: 0.5})])).code == 0
    first = joint.send(goal([(4.0, {Q: 0.4})]))
    assert joint.wait_until(lambda: len(first.feedback) > 20, 60)
    second = preempt()
    assert first.done.wait(60)
    assert (first.status, first.code) == (ABORTED, -1)
    assert words in first.message, first.message
    return second


def test_a_new_goal_preempts_the_running_one(joint):
    second = _preempted(joint, lambda: joint.send(goal([(1.0, {Q: -0.1})])),
                        'preempted by a follow_joint_trajectory goal')
    assert second.done.wait(60) and second.code == 0


def test_a_setpoint_preempts_the_goal(joint):
    _preempted(joint, lambda: joint.publish_setpoint('position_setpoint', 0.05),
               'preempted by position_setpoint')


def test_a_topic_trajectory_preempts_the_goal(joint):
    def topic():
        from trajectory_msgs.msg import JointTrajectory
        msg = JointTrajectory(joint_names=[Q])
        msg.points.append(JointTrajectoryPoint(positions=[0.0]))
        msg.points[0].time_from_start.nanosec = 500_000_000
        joint.trajectories.publish(msg)
    _preempted(joint, topic, 'preempted by joint_trajectory')


def test_robot_description_and_tf_follow_the_description(joint):
    description = load_description(description_path('joint'))
    urdf = description_urdf(description)
    assert joint.wait_until(lambda: joint.description is not None, 30)
    assert joint.description == urdf
    client = joint.node.create_client(GetParameters, 'robot_state_publisher/get_parameters')
    assert client.wait_for_service(30)
    future = client.call_async(GetParameters.Request(names=['robot_description']))
    assert joint.wait_until(future.done, 30)
    assert parameter_value_to_python(future.result().values[0]) == urdf
    assert joint.wait_until(lambda: {'finger_base', 'finger_tip'} <= set(joint.static), 30)
    (info,) = joint.node.get_publishers_info_by_topic('/tf')
    assert str(info.topic_type_hash) == TF_HASH
    # Move, then match a /tf message with the joint_states message of the same stamp.
    assert joint.run(goal([(1.5, {Q: 0.25, K: 0.5})])).code == 0
    angles = joint.check_tf(description, {'finger_tip'})
    assert abs(angles[Q] - 0.25) < 0.03            # and it is where the goal put it
