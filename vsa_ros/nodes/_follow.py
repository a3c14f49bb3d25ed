"""The commander's `follow_joint_trajectory` action server and `controller_state` topic.

Thin over `vsa_ros.control.follow` (tolerances, result codes, when a goal ends). Every goal is
accepted, so that what is wrong with one reaches its client as a result (ROS 2's goal
response carries no reason): an invalid goal ends at once, aborted with INVALID_GOAL,
INVALID_JOINTS or OLD_HEADER_TIMESTAMP and an error string naming point, field and value,
and leaves the running goal alone. A valid one goes to the commander like a
`joint_trajectory` message, planned off the executor thread; the goal's coroutine waits on
a future the control step completes, so no callback blocks the executor.
"""

from __future__ import annotations

import math

from control_msgs.action import FollowJointTrajectory
from control_msgs.msg import JointTrajectoryControllerState
import numpy as np
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.task import Future
from trajectory_msgs.msg import JointTrajectoryPoint

from vsa_ros.control.commander import TrajectoryState
from vsa_ros.control.follow import (
    action_columns,
    error_code_for,
    ErrorCode,
    goal_tolerances,
    GoalTracker,
    Outcome,
    ToleranceEntry,
    Tolerances,
)
from vsa_ros.control.trajectory import TrajectoryRejected
from vsa_ros.nodes._trajectory_msgs import trajectory_request

__all__ = ['TrajectoryActionServer']

def _entries(tolerances) -> list[ToleranceEntry]:
    return [ToleranceEntry(t.name, t.position, t.velocity, t.acceleration) for t in tolerances]


def _duration_s(d) -> float:
    return d.sec + d.nanosec * 1e-9


def _point(positions: np.ndarray, velocities: np.ndarray | None = None) -> JointTrajectoryPoint:
    point = JointTrajectoryPoint()
    point.positions = positions.tolist()
    if velocities is not None:
        point.velocities = velocities.tolist()
    return point


class _Goal:
    """An executing goal: its handle, the future its coroutine awaits, its tracker."""

    def __init__(self, handle, tracker: GoalTracker) -> None:
        self.handle, self.tracker, self.done = handle, tracker, Future()


class TrajectoryActionServer:
    """Serves `follow_joint_trajectory` for a commander node and publishes its
    `controller_state`. The node calls `on_status` with the commander's trajectory status
    changes and `step(now_s)` every control step."""

    def __init__(self, node, defaults: Tolerances) -> None:
        self._node, self._defaults = node, defaults
        core = node.core
        self.columns = action_columns(core.hand.joint_names)
        self._goal: _Goal | None = None
        self._published_s = -math.inf       # the clock time of the last state published
        self._state = node.create_publisher(JointTrajectoryControllerState,
                                            'controller_state', 10)
        self._refused: dict[bytes, Outcome] = {}     # goal id -> why it did not start
        self._running: dict[bytes, Future] = {}      # goal id -> its result, once ended
        self._server = ActionServer(
            node, FollowJointTrajectory, 'follow_joint_trajectory',
            execute_callback=self._execute,
            goal_callback=lambda goal: GoalResponse.ACCEPT,
            handle_accepted_callback=self._accepted,
            cancel_callback=lambda handle: CancelResponse.ACCEPT)

    # -- goals ----------------------------------------------------------------------------
    def _accepted(self, handle) -> None:
        # Started here, in the callback that took the goal: the execute task rclpy
        # schedules would run an executor turn later (a goal's motion starts sooner).
        outcome = self._start(handle)
        if outcome is not None:
            self._refused[bytes(handle.goal_id.uuid)] = outcome
        handle.execute()

    async def _execute(self, handle) -> FollowJointTrajectory.Result:
        outcome = self._refused.pop(bytes(handle.goal_id.uuid), None)
        if outcome is not None:
            handle.abort()
            return self._result(outcome)
        return await self._running.pop(bytes(handle.goal_id.uuid))

    def _start(self, handle) -> Outcome | None:
        """Check the goal and send its trajectory to the commander: None when it runs,
        else why not (it changed nothing)."""
        node, core, goal = self._node, self._node.core, handle.request
        try:
            if goal.multi_dof_trajectory.joint_names or goal.multi_dof_trajectory.points:
                raise TrajectoryRejected(-1, 'multi_dof_trajectory.joint_names',
                                         list(goal.multi_dof_trajectory.joint_names),
                                         'this description has no multi-DOF joints')
            tolerances, notes = goal_tolerances(
                self.columns, self._defaults, _entries(goal.path_tolerance),
                _entries(goal.goal_tolerance), _duration_s(goal.goal_time_tolerance))
        except TrajectoryRejected as exc:
            return self._rejected(exc.field, str(exc))
        for note in notes:
            node.get_logger().warning(f'follow_joint_trajectory: {note}')
        events, job = core.request_trajectory(trajectory_request(goal.trajectory),
                                              node._now_s(), 'a follow_joint_trajectory goal')
        tid = core.last_trajectory_id
        rejection = next((u for u in core.status_updates if u.trajectory_id == tid and
                          u.state is TrajectoryState.REJECTED), None)
        node._report(events)           # (a running goal's trajectory: preempted, or not)
        if job is None:
            return self._rejected(rejection.field, rejection.reason)
        if self._goal is not None:
            self._end(Outcome(ErrorCode.INVALID_GOAL, f'preempted by a '
                              f'follow_joint_trajectory goal (trajectory {tid})'))
        self._goal = _Goal(handle, GoalTracker(tid, self.columns, tolerances, core.requests))
        self._running[bytes(handle.goal_id.uuid)] = self._goal.done
        node._planner.submit(job)
        return None

    def _rejected(self, field: str, message: str) -> Outcome:
        self._node.get_logger().warning(f'follow_joint_trajectory goal rejected: {message}')
        return Outcome(error_code_for(field), message)

    def on_status(self, update) -> None:
        """A commander trajectory status change (`TrajectoryStatus`)."""
        if self._goal is None:
            return
        core, end_s = self._node.core, math.nan
        plan = core.plan
        if update.state is TrajectoryState.ACCEPTED and plan is not None and \
                core.trajectory_id == update.trajectory_id:
            end_s = plan.start_s + plan.duration_s
        tracker, reason = self._goal.tracker, update.reason
        if update.state is TrajectoryState.PREEMPTED and core.requests != tracker.request_serial:
            reason = f'preempted by {core.last_request}'     # the joint's own topic name
        tracker.on_status(update.trajectory_id, update.state.value, reason, update.field, end_s)

    # -- every control step -------------------------------------------------------------
    def _actual(self) -> np.ndarray:
        """Every column's measured value: joint angles from the pots, stiffness from the
        estimate (NaN until known)."""
        node, core = self._node, self._node.core
        angles = np.array([core.angles.get(n, math.nan) for n in core.hand.joint_names])
        estimate = node._estimate
        stiffness = np.full(len(angles), math.nan) if estimate is None else \
            np.diag(estimate.stiffness_matrix_nm_per_rad)
        return np.concatenate([angles, stiffness])

    def step(self, now_s: float, stamp) -> None:
        """controller_state (while anyone listens) and the running goal's progress."""
        if self._goal is None and self._state.get_subscription_count() == 0:
            return
        if now_s <= self._published_s:     # a second step at the same time (a plan that
            return                         # arrived, a setpoint): said once
        self._published_s = now_s
        core = self._node.core
        d = core.desired(now_s)
        desired = np.concatenate([d.position_rad, d.stiffness_nm_per_rad])
        rates = np.concatenate([d.velocity_rad_s, d.stiffness_rate_nm_per_rad_s])
        actual = self._actual()
        state = JointTrajectoryControllerState()
        state.header.stamp = stamp
        state.joint_names = self.columns
        state.reference = _point(desired, rates)
        state.feedback = _point(actual)
        state.error = _point(desired - actual)
        state.speed_scaling_factor = 1.0
        self._state.publish(state)
        if self._goal is not None:
            self._follow(now_s, state, desired, actual)

    def _follow(self, now_s: float, state, desired: np.ndarray, actual: np.ndarray) -> None:
        node, core, goal = self._node, self._node.core, self._goal
        handle = goal.handle
        if handle.is_cancel_requested:
            node._report(core.stop_trajectory(
                TrajectoryState.PREEMPTED, 'cancelled by its action client', now_s))
            self._end(Outcome(ErrorCode.SUCCESSFUL, 'cancelled: holding where the trajectory '
                              'had the joints'), cancelled=True)
            return
        outcome = goal.tracker.step(now_s, desired, actual, core.requests, core.last_request)
        # Feedback at every step of the goal, the one that ends it included (as JTC): its
        # client sees the state the outcome was judged on.
        feedback = FollowJointTrajectory.Feedback()
        feedback.header, feedback.joint_names = state.header, state.joint_names
        feedback.desired, feedback.actual, feedback.error = \
            state.reference, state.feedback, state.error
        handle.publish_feedback(feedback)
        if outcome is None:
            return
        if outcome.code is ErrorCode.PATH_TOLERANCE_VIOLATED:
            node._report(core.stop_trajectory(TrajectoryState.ABORTED,
                                              f'path tolerance: {outcome.message}', now_s))
        self._end(outcome)

    def _end(self, outcome: Outcome, *, cancelled: bool = False) -> None:
        goal, self._goal = self._goal, None
        if goal.handle.is_active and cancelled:
            goal.handle.canceled()
        elif goal.handle.is_active and outcome.succeeded:
            goal.handle.succeed()
        elif goal.handle.is_active:
            goal.handle.abort()
            self._node.get_logger().warning(
                f'follow_joint_trajectory goal aborted ({outcome.code.name}): '
                f'{outcome.message}')
        goal.done.set_result(self._result(outcome))

    @staticmethod
    def _result(outcome: Outcome) -> FollowJointTrajectory.Result:
        result = FollowJointTrajectory.Result()
        result.error_code, result.error_string = int(outcome.code), outcome.message
        return result

    def destroy(self) -> None:
        self._server.destroy()
