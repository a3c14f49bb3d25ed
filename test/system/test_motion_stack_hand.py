"""The simulated hand (`vsa-bringup hand sim`, MuJoCo, its own process) through the motion
stack from this process: a nine-joint FollowJointTrajectory goal with stiffness columns, a
partial goal (the others held), an invalid one, a setpoint that preempts; /tf's fingertips
against the description's forward kinematics."""

from __future__ import annotations

from motion_client import goal, MotionClient
import pytest
from stack_cli import _start, _stop

from vsa_ros.description.description import description_path, load_description
from vsa_ros.description.urdf import tip_frame

NS = 'motion_hand'
SUCCEEDED, ABORTED = 4, 6
HAND = load_description(description_path('hand'))
JOINTS = [n for f in HAND.fingers for n in f.joint_names]


@pytest.fixture(scope='module')
def hand():
    proc = _start('hand', 'sim', '--no-object', '--namespace', NS)
    client = MotionClient(NS)
    try:
        client.wait_running('index_pip_stiffness', 0.3)
        yield client
    finally:
        client.close()
        _stop(proc)


def _last(outcome, part: str) -> dict[str, float]:
    fb = outcome.feedback[-1].feedback
    return dict(zip(fb.joint_names, getattr(fb, part).positions, strict=True))


def test_a_nine_joint_goal_moves_every_joint_and_succeeds(hand):
    target = {n: 0.15 + 0.05 * (i % 3) for i, n in enumerate(JOINTS)}
    columns = {**target, 'index_pip_stiffness': 0.25}
    outcome = hand.run(goal([(3.0, columns)], tolerance={n: 0.05 for n in JOINTS},
                            goal_time_s=3.0))
    assert (outcome.status, outcome.code) == (SUCCEEDED, 0), outcome.message
    actual = _last(outcome, 'actual')
    assert all(abs(actual[n] - target[n]) < 0.05 for n in JOINTS), actual
    assert _last(outcome, 'desired')['index_pip_stiffness'] == pytest.approx(0.25, rel=1e-3)


def test_a_partial_goal_holds_the_other_joints_and_a_bad_one_names_the_joint(hand):
    before = _last(hand.run(goal([(0.5, {'thumb_dip_stiffness': 0.3})])), 'desired')
    outcome = hand.run(goal([(1.5, {'middle_mcp': 0.3})]))
    assert outcome.code == 0, outcome.message
    after = _last(outcome, 'desired')
    assert after['middle_mcp'] == pytest.approx(0.3, abs=2e-3)     # (a step before the end)
    others = [n for n in JOINTS if n != 'middle_mcp']
    assert all(after[n] == pytest.approx(before[n], abs=1e-9) for n in others)
    bad = hand.run(goal([(1.0, {'index_pip': 0.1, 'ring_pip': 0.1})]))
    assert (bad.status, bad.code) == (ABORTED, -2)
    assert "['ring_pip'] unknown" in bad.message


def test_a_setpoint_preempts_a_hand_goal(hand):
    first = hand.send(goal([(4.0, {'index_mcp': 0.4})]))
    assert hand.wait_until(lambda: len(first.feedback) > 20, 60)
    hand.publish_setpoint('thumb_pip/stiffness_setpoint', 0.3)
    assert first.done.wait(60)
    assert (first.status, first.code) == (ABORTED, -1)
    assert 'preempted by thumb_pip/stiffness_setpoint' in first.message


def test_the_fingertips_on_tf_are_the_forward_kinematics(hand):
    tips = {tip_frame(f.name) for f in HAND.fingers}
    assert hand.wait_until(lambda: tips <= set(hand.static), 30)
    hand.check_tf(HAND, tips)
