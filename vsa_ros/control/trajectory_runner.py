"""A trajectory's life in the commander (msg_docs/joint_trajectory.md): checked whole,
planned off the control loop's thread, accepted (its clock starting now or at its stamp),
executing, and how it ended. Each change comes back as a `TrajectoryStatus`. Whoever stops
a trajectory (a setpoint, a newer one, a fault) gets the joints held where it had them: the
runner hands that state to the commander's `hold`.
"""

from __future__ import annotations

from collections.abc import Callable
import dataclasses
import enum
import functools

import numpy as np

from vsa_ros.control.events import Event, Level
from vsa_ros.control.planning import PlanJob
from vsa_ros.control.trajectory import (
    check_request,
    DesiredState,
    MotionLimits,
    Plan,
    plan_trajectory,
    trajectory_start,
    TrajectoryRejected,
    TrajectoryRequest,
)
from vsa_ros.model.coupled import CoupledModel
from vsa_ros.model.errors import ModelError

__all__ = ['TrajectoryState', 'TrajectoryStatus', 'TrajectoryRunner']


class TrajectoryState(enum.Enum):
    ACCEPTED = 'accepted'
    REJECTED = 'rejected'
    EXECUTING = 'executing'
    SUCCEEDED = 'succeeded'
    ABORTED = 'aborted'
    PREEMPTED = 'preempted'


@dataclasses.dataclass(frozen=True)
class TrajectoryStatus:
    """A change in a trajectory's execution; `reason` says why (rejections name point,
    field and value)."""

    trajectory_id: int
    state: TrajectoryState
    reason: str = ''
    index: int = -1
    field: str = ''
    value: object = None


class TrajectoryRunner:
    """The running trajectory (one at most), the one being planned, and their statuses."""

    def __init__(self, model: CoupledModel, limits: MotionLimits,
                 hold: Callable[[DesiredState], list[Event]]) -> None:
        self.model, self.limits, self._hold = model, limits, hold
        self.plan: Plan | None = None
        self.trajectory_id = 0            # of the running (or last) trajectory
        self.last_id = 0                  # of the last one received
        self.status_updates: list[TrajectoryStatus] = []   # drained by the node
        self._executing = False
        self._pending: tuple[int, TrajectoryRequest] | None = None

    @property
    def planning(self) -> bool:
        """Whether a trajectory is being planned (the joints hold meanwhile)."""
        return self._pending is not None

    def take_status_updates(self) -> list[TrajectoryStatus]:
        updates, self.status_updates = self.status_updates, []
        return updates

    def check(self, request: TrajectoryRequest, refusal: str) -> tuple[int, list[Event]]:
        """A new trajectory's id and, if its quick checks fail (or `refusal` says why the
        joints take none now), its rejection: nothing changes then."""
        self.last_id += 1
        try:
            if refusal:
                raise TrajectoryRejected(-1, 'joint_trajectory', self.last_id, refusal)
            check_request(self.model, request)
        except TrajectoryRejected as exc:
            return self.last_id, self._rejected(self.last_id, exc, 'keeps doing what it did')
        return self.last_id, []

    def job(self, trajectory_id: int, request: TrajectoryRequest, start: DesiredState,
            now_s: float) -> PlanJob:
        """The checked trajectory's plan from `start`, as a job to run off the loop."""
        self._pending = (trajectory_id, request)
        return PlanJob(trajectory_id, functools.partial(
            plan_trajectory, self.model, request, start, self.limits, now_s))

    def finish(self, trajectory_id: int, result: Plan | Exception, now_s: float,
               refusal: str) -> list[Event]:
        """The job's plan, or why there is none: accepted, its clock starting now (or at
        its stamp: `trajectory_start`), or rejected (`refusal`: the joints stopped running
        meanwhile). A job overtaken by a setpoint or a newer trajectory is dropped (its
        preemption was reported)."""
        if self._pending is None or self._pending[0] != trajectory_id:
            return []
        request, self._pending = self._pending[1], None
        try:
            if isinstance(result, ModelError):
                raise TrajectoryRejected(-1, result.field, result.value, result.reason)
            if isinstance(result, Exception):
                raise result
            if refusal:
                raise TrajectoryRejected(-1, 'joint_trajectory', trajectory_id,
                                         f'{refusal} since it arrived')
            plan = dataclasses.replace(result, start_s=trajectory_start(
                request, result.duration_s, now_s))
        except TrajectoryRejected as exc:
            return self._rejected(trajectory_id, exc, 'holds where it was when it arrived')
        self.status_updates.append(TrajectoryStatus(
            trajectory_id, TrajectoryState.ACCEPTED, f'{plan.duration_s:.3g} s, '
            f'{len(plan.times_s)} samples, starting in {max(plan.start_s - now_s, 0.0):.3g} s'))
        self.plan, self.trajectory_id, self._executing = plan, trajectory_id, False
        return [Event(Level.OK, 'joint_trajectory', trajectory_id,
                      f'joint_trajectory {trajectory_id} accepted ({plan.duration_s:.3g} s)')]

    def stop(self, state: TrajectoryState, reason: str, now_s: float) -> list[Event]:
        """`cancel` the running trajectory and drop the one being planned."""
        events = self.cancel(state, reason, now_s)
        if self._pending is not None:
            tid, self._pending = self._pending[0], None
            self.status_updates.append(TrajectoryStatus(tid, TrajectoryState.PREEMPTED,
                                                        f'{reason} before it started'))
            events.append(Event(Level.OK, 'joint_trajectory', tid,
                                f'joint_trajectory {tid} {reason} before it started'))
        return events

    def cancel(self, state: TrajectoryState, reason: str, now_s: float) -> list[Event]:
        """Stop the running trajectory, held where it had the joints now: preempted or
        aborted, and why."""
        if self.plan is None:
            return []
        self.status_updates.append(TrajectoryStatus(self.trajectory_id, state, reason))
        here = self.plan.desired(now_s - self.plan.start_s)
        self.plan = None
        level = Level.ERROR if state is TrajectoryState.ABORTED else Level.OK
        return [Event(level, 'joint_trajectory', self.trajectory_id,
                      f'joint_trajectory {self.trajectory_id} {state.value}: {reason}'),
                *self._hold(here)]

    def motors(self, now_s: float, events: list[Event]
               ) -> tuple[np.ndarray, np.ndarray] | None:
        """The running trajectory's motor targets and velocities now (None: none runs or
        it has not started); at its end it succeeds, the joints held at its last point."""
        plan = self.plan
        if plan is None or now_s < plan.start_s:
            return None
        t = now_s - plan.start_s
        if not self._executing:
            self._executing = True
            self.status_updates.append(TrajectoryStatus(self.trajectory_id,
                                                        TrajectoryState.EXECUTING))
        positions, velocities = plan.motors(t)
        if t < plan.duration_s:
            return positions, velocities
        self.plan = None
        self.status_updates.append(TrajectoryStatus(self.trajectory_id,
                                                    TrajectoryState.SUCCEEDED))
        events.append(Event(Level.OK, 'joint_trajectory', self.trajectory_id,
                            f'joint_trajectory {self.trajectory_id} succeeded'))
        events += self._hold(plan.desired(plan.duration_s))
        return positions, np.zeros_like(velocities)

    def _rejected(self, trajectory_id: int, exc: TrajectoryRejected, then: str) -> list[Event]:
        """A trajectory rejected: its status (point, field, value) and the event saying so
        and what the joints do `then`."""
        self.status_updates.append(TrajectoryStatus(trajectory_id, TrajectoryState.REJECTED,
                                                    str(exc), exc.index, exc.field, exc.value))
        return [Event(Level.WARN, f'joint_trajectory.{exc.field}', exc.value,
                      f'joint_trajectory {trajectory_id} rejected: {exc}; each joint {then}')]
