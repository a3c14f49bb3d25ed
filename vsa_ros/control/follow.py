"""A FollowJointTrajectory goal's life with JointTrajectoryController's semantics, without ROS.

The goal's trajectory goes to the commander like a `joint_trajectory` message (its
`<joint>` and `<joint>_stiffness` columns, the others held); this module keeps what the
action adds: tolerances, the result codes and when the goal ends.

- **Tolerances** (`goal_tolerances`), per column of the description (every joint's
  position [rad], then every `<joint>_stiffness` [N·m/rad]): a goal's value of 0 keeps the
  server's default, -1 removes the limit, a positive one replaces it. Positions only: the
  joint_states carry no velocity (a velocity or acceleration tolerance is ignored, said so).
- **While the trajectory runs**, an actual value further than its path tolerance from the
  desired one ends the goal with PATH_TOLERANCE_VIOLATED (the joints hold where the
  trajectory had them).
- **After its last point**, the goal succeeds once every column is within its goal
  tolerance; if that has not happened `goal_time_tolerance` after the end (0: the server's
  default), it ends with GOAL_TOLERANCE_VIOLATED.
- **Preempted** by anything asked of the commander after it (another goal, a
  `joint_trajectory` message, a setpoint): ended, naming what. **Rejected** trajectories
  map onto INVALID_JOINTS (the names), OLD_HEADER_TIMESTAMP (a stamp too old) or
  INVALID_GOAL (anything else), the error string naming point, field and value.
"""

from __future__ import annotations

from collections.abc import Sequence
import dataclasses
import enum
import math

import numpy as np

from vsa_ros.control.trajectory import STIFFNESS_SUFFIX, TrajectoryRejected

__all__ = ['ErrorCode', 'ToleranceEntry', 'Tolerances', 'Outcome', 'GoalTracker',
           'action_columns', 'goal_tolerances', 'error_code_for']


class ErrorCode(enum.IntEnum):
    """control_msgs/action/FollowJointTrajectory's result codes."""

    SUCCESSFUL = 0
    INVALID_GOAL = -1
    INVALID_JOINTS = -2
    OLD_HEADER_TIMESTAMP = -3
    PATH_TOLERANCE_VIOLATED = -4
    GOAL_TOLERANCE_VIOLATED = -5


#: A tolerance that removes the limit (control_msgs/JointTolerance).
ERASED = -1.0


@dataclasses.dataclass(frozen=True)
class ToleranceEntry:
    """One control_msgs/JointTolerance as plain values."""

    name: str
    position: float
    velocity: float = 0.0
    acceleration: float = 0.0


@dataclasses.dataclass(frozen=True)
class Tolerances:
    """Per column (`action_columns`): path and goal tolerance (0 or less: unchecked) and
    the time after the trajectory's end within which the goal tolerance must be met [s]."""

    path: np.ndarray
    goal: np.ndarray
    goal_time_s: float

    @classmethod
    def uniform(cls, joints: int, path_rad: float, path_stiffness: float, goal_rad: float,
                goal_stiffness: float, goal_time_s: float) -> 'Tolerances':
        """The server's defaults: one position and one stiffness tolerance for every joint."""
        def column(position: float, stiffness: float) -> np.ndarray:
            return np.concatenate([np.full(joints, position), np.full(joints, stiffness)])
        return cls(column(path_rad, path_stiffness), column(goal_rad, goal_stiffness),
                   goal_time_s)


@dataclasses.dataclass(frozen=True)
class Outcome:
    """How a goal ended: its result code and string, and whether it succeeded."""

    code: ErrorCode
    message: str

    @property
    def succeeded(self) -> bool:
        return self.code is ErrorCode.SUCCESSFUL


def action_columns(joint_names: Sequence[str]) -> list[str]:
    """The action's joint names: every joint, then every joint's `<joint>_stiffness`."""
    return [*joint_names, *(f'{n}{STIFFNESS_SUFFIX}' for n in joint_names)]


def goal_tolerances(columns: Sequence[str], defaults: Tolerances,
                    path: Sequence[ToleranceEntry], goal: Sequence[ToleranceEntry],
                    goal_time_s: float) -> tuple[Tolerances, list[str]]:
    """The goal's tolerances over the defaults, and notes on what was ignored.

    Raises:
        TrajectoryRejected: a tolerance naming a column the description does not have,
            or a value that is neither -1, 0 nor positive (field and value named).
    """
    index = {n: i for i, n in enumerate(columns)}
    notes: list[str] = []

    def merged(entries: Sequence[ToleranceEntry], base: np.ndarray, field: str) -> np.ndarray:
        out = base.copy()
        for k, entry in enumerate(entries):
            where = f'{field}[{k}]'
            if entry.name not in index:
                raise TrajectoryRejected(-1, f'{where}.name', entry.name,
                                         f'not a joint of this description: {list(columns)}')
            value = entry.position
            if not math.isfinite(value) or (value < 0.0 and value != ERASED):
                raise TrajectoryRejected(-1, f'{where}.position', value,
                                         'a tolerance is -1 (none), 0 (default) or > 0')
            if value == ERASED:
                out[index[entry.name]] = 0.0
            elif value > 0.0:
                out[index[entry.name]] = value
            if entry.velocity or entry.acceleration:
                notes.append(f'{where} ({entry.name}): velocity and acceleration '
                             'tolerances ignored (joint_states carry positions only)')
        return out

    if not math.isfinite(goal_time_s) or goal_time_s < 0.0:
        raise TrajectoryRejected(-1, 'goal_time_tolerance', goal_time_s, 'must be >= 0 s')
    tolerances = Tolerances(merged(path, defaults.path, 'path_tolerance'),
                            merged(goal, defaults.goal, 'goal_tolerance'),
                            goal_time_s if goal_time_s > 0.0 else defaults.goal_time_s)
    return tolerances, notes


def error_code_for(field: str) -> ErrorCode:
    """The result code of a rejected trajectory, by the field its rejection names."""
    if field.startswith('joint_names'):
        return ErrorCode.INVALID_JOINTS
    if field.startswith('header.stamp'):
        return ErrorCode.OLD_HEADER_TIMESTAMP
    return ErrorCode.INVALID_GOAL


def _violation(columns: Sequence[str], tolerance: np.ndarray, desired: np.ndarray,
               actual: np.ndarray, which: str) -> str:
    """'' or the worst column outside its tolerance (an unknown actual value: unchecked)."""
    error = np.abs(desired - actual)
    outside = (tolerance > 0.0) & (error > tolerance)      # NaN compares False: unchecked
    if not outside.any():
        return ''
    i = int(np.flatnonzero(outside)[np.argmax((error / np.where(tolerance > 0, tolerance, 1)
                                               )[outside])])
    return f'{columns[i]}: desired {desired[i]:.4g}, actual {actual[i]:.4g}, error ' \
        f'{desired[i] - actual[i]:.4g} beyond the {which} tolerance {tolerance[i]:.4g}'


class Phase(enum.Enum):
    PLANNING = 'planning'          # sent to the commander, not yet accepted
    RUNNING = 'running'            # its trajectory is being followed
    SETTLING = 'settling'          # past its end: waiting for the goal tolerance


class GoalTracker:
    """One goal from the moment its trajectory went to the commander until it ends.

    Feed it the commander's trajectory status changes (`on_status`) and, every control
    step, the desired and actual values of every column (`step`); the first non-None
    `Outcome` ends the goal.
    """

    def __init__(self, trajectory_id: int, columns: Sequence[str], tolerances: Tolerances,
                 request_serial: int) -> None:
        self.trajectory_id = trajectory_id
        self.columns = list(columns)
        self.tolerances = tolerances
        self.request_serial = request_serial
        self.phase = Phase.PLANNING
        self.end_s = math.nan
        self._ended: Outcome | None = None

    def on_status(self, trajectory_id: int, state: str, reason: str, field: str,
                  end_s: float = math.nan) -> None:
        """A status change of a commander trajectory (TrajectoryState values); `end_s` is
        the accepted plan's end on the commander's clock."""
        if trajectory_id != self.trajectory_id or self._ended is not None:
            return
        if state == 'accepted':
            self.phase, self.end_s = Phase.RUNNING, end_s
        elif state == 'succeeded':
            self.phase = Phase.SETTLING
        elif state == 'rejected':
            self._ended = Outcome(error_code_for(field), reason)
        elif state == 'preempted':         # 'preempted by ...', a setpoint's 'cancelled by'
            self._ended = Outcome(ErrorCode.INVALID_GOAL, reason)
        elif state == 'aborted':
            self._ended = Outcome(ErrorCode.INVALID_GOAL, f'aborted: {reason}')

    def step(self, now_s: float, desired: np.ndarray, actual: np.ndarray, request_serial: int,
             last_request: str) -> Outcome | None:
        """The goal's outcome now, or None while it goes on."""
        if self._ended is not None:
            return self._ended
        if request_serial != self.request_serial:
            return Outcome(ErrorCode.INVALID_GOAL, f'preempted by {last_request}')
        if self.phase is Phase.RUNNING:
            problem = _violation(self.columns, self.tolerances.path, desired, actual, 'path')
            if problem:
                return Outcome(ErrorCode.PATH_TOLERANCE_VIOLATED, problem)
        elif self.phase is Phase.SETTLING:
            problem = _violation(self.columns, self.tolerances.goal, desired, actual, 'goal')
            if not problem:
                return Outcome(ErrorCode.SUCCESSFUL, '')
            late = now_s - self.end_s
            if late > self.tolerances.goal_time_s:
                return Outcome(ErrorCode.GOAL_TOLERANCE_VIOLATED,
                               f'{problem}, {late:.3g} s after the trajectory ended '
                               f'(goal_time_tolerance {self.tolerances.goal_time_s:g} s)')
        return None
