"""A FollowJointTrajectory goal's tolerances, result codes and end, without ROS."""

import math

import numpy as np
import pytest

from vsa_ros.control.follow import (
    action_columns,
    error_code_for,
    ErrorCode,
    goal_tolerances,
    GoalTracker,
    ToleranceEntry,
    Tolerances,
)
from vsa_ros.control.trajectory import TrajectoryRejected

COLUMNS = action_columns(['a', 'b'])              # a, b, a_stiffness, b_stiffness
DEFAULTS = Tolerances.uniform(2, 0.1, 0.05, 0.01, 0.02, 0.5)


def test_the_columns_are_the_joints_then_their_stiffness():
    assert COLUMNS == ['a', 'b', 'a_stiffness', 'b_stiffness']
    assert DEFAULTS.path.tolist() == [0.1, 0.1, 0.05, 0.05]
    assert DEFAULTS.goal.tolist() == [0.01, 0.01, 0.02, 0.02]


def test_zero_keeps_the_default_minus_one_removes_it_positive_replaces_it():
    tolerances, notes = goal_tolerances(
        COLUMNS, DEFAULTS, [ToleranceEntry('a', 0.0), ToleranceEntry('b', -1.0),
                            ToleranceEntry('a_stiffness', 0.3)],
        [ToleranceEntry('b_stiffness', 0.2, velocity=0.1)], 0.0)
    assert tolerances.path.tolist() == [0.1, 0.0, 0.3, 0.05]
    assert tolerances.goal.tolist() == [0.01, 0.01, 0.02, 0.2]
    assert tolerances.goal_time_s == 0.5                       # 0: the default
    assert len(notes) == 1 and 'goal_tolerance[0] (b_stiffness)' in notes[0]
    assert goal_tolerances(COLUMNS, DEFAULTS, [], [], 2.0)[0].goal_time_s == 2.0


@pytest.mark.parametrize('path, goal_time, field, value', [
    ([ToleranceEntry('elbow', 0.1)], 0.0, 'path_tolerance[0].name', 'elbow'),
    ([ToleranceEntry('a', 0.1), ToleranceEntry('b', -0.5)], 0.0,
     'path_tolerance[1].position', -0.5),
    ([ToleranceEntry('a', math.nan)], 0.0, 'path_tolerance[0].position', math.nan),
    ([], -1.0, 'goal_time_tolerance', -1.0),
])
def test_a_bad_tolerance_is_named(path, goal_time, field, value):
    with pytest.raises(TrajectoryRejected) as caught:
        goal_tolerances(COLUMNS, DEFAULTS, path, [], goal_time)
    assert caught.value.field == field
    assert caught.value.value == value or (math.isnan(value) and math.isnan(caught.value.value))
    assert error_code_for(caught.value.field) is ErrorCode.INVALID_GOAL


@pytest.mark.parametrize('field, code', [
    ('joint_names', ErrorCode.INVALID_JOINTS), ('header.stamp', ErrorCode.OLD_HEADER_TIMESTAMP),
    ('positions[a]', ErrorCode.INVALID_GOAL), ('time_from_start', ErrorCode.INVALID_GOAL)])
def test_rejections_map_onto_the_action_codes(field, code):
    assert error_code_for(field) is code


def _tracker(tolerances=DEFAULTS):
    tracker = GoalTracker(7, COLUMNS, tolerances, request_serial=3)
    tracker.on_status(7, 'accepted', '', '', end_s=10.0)
    return tracker


DESIRED = np.array([0.2, -0.1, 0.5, 0.4])


def test_within_the_path_tolerance_it_runs_then_succeeds_within_the_goal_tolerance():
    tracker = _tracker()
    assert tracker.step(5.0, DESIRED, DESIRED + [0.09, -0.09, 0.04, 0.0], 3, '') is None
    tracker.on_status(7, 'succeeded', '', '')
    assert tracker.step(10.1, DESIRED, DESIRED + [0.02, 0, 0, 0], 3, '') is None   # waiting
    outcome = tracker.step(10.2, DESIRED, DESIRED + [0.005, 0, 0, -0.01], 3, '')
    assert outcome.code is ErrorCode.SUCCESSFUL and outcome.succeeded


def test_out_of_the_path_tolerance_names_the_worst_column():
    outcome = _tracker().step(5.0, DESIRED, DESIRED + [0.11, 0.0, 0.0, -0.2], 3, '')
    assert outcome.code is ErrorCode.PATH_TOLERANCE_VIOLATED
    assert outcome.message.startswith('b_stiffness: desired 0.4, actual 0.2')
    assert 'path tolerance 0.05' in outcome.message


def test_an_unknown_actual_value_or_a_zero_tolerance_is_not_checked():
    tracker = _tracker(Tolerances.uniform(2, 0.1, 0.0, 0.0, 0.0, 0.5))
    assert tracker.step(5.0, DESIRED, DESIRED + [math.nan, 0.0, 9.0, 9.0], 3, '') is None
    tracker.on_status(7, 'succeeded', '', '')
    assert tracker.step(10.0, DESIRED, DESIRED + [1.0, 1.0, 1.0, 1.0], 3, '').succeeded


def test_the_goal_tolerance_not_met_in_the_goal_time_is_a_violation():
    tracker = _tracker()
    tracker.on_status(7, 'succeeded', '', '')
    off = DESIRED + [0.0, 0.03, 0.0, 0.0]
    assert tracker.step(10.5, DESIRED, off, 3, '') is None
    outcome = tracker.step(10.51, DESIRED, off, 3, '')
    assert outcome.code is ErrorCode.GOAL_TOLERANCE_VIOLATED
    assert outcome.message.startswith('b: ') and 'goal_time_tolerance 0.5 s' in outcome.message


def test_anything_asked_after_it_preempts_it():
    outcome = _tracker().step(5.0, DESIRED, DESIRED, 4, 'index_pip/stiffness_setpoint')
    assert outcome.code is ErrorCode.INVALID_GOAL
    assert outcome.message == 'preempted by index_pip/stiffness_setpoint'


def test_its_trajectory_rejected_aborted_or_preempted_ends_it_and_others_do_not():
    tracker = GoalTracker(7, COLUMNS, DEFAULTS, 3)
    tracker.on_status(6, 'rejected', 'not mine', 'joint_names')
    assert tracker.step(0.0, DESIRED, DESIRED, 3, '') is None
    tracker.on_status(7, 'rejected', 'point 0 header.stamp=1.0: over', 'header.stamp')
    outcome = tracker.step(0.0, DESIRED, DESIRED, 3, '')
    assert outcome.code is ErrorCode.OLD_HEADER_TIMESTAMP and 'point 0' in outcome.message
    aborted = _tracker()
    aborted.on_status(7, 'aborted', 'joint_states stale', '')
    assert aborted.step(5.0, DESIRED, DESIRED, 3, '').message == 'aborted: joint_states stale'
