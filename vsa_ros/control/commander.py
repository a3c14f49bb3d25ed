"""The commander's logic, without ROS: setpoints in, rate-limited motor targets out.

Reactions (documented in msg_docs/stiffness_setpoint.md and position_setpoint.md):

- NaN / ±inf / ≤ 0 stiffness, NaN / ±inf position: **rejected**, the last valid setpoint
  is held.
- Stiffness outside the reachable range at q_0: **clamped** to the nearest limit.
- Position beyond ±joint limit: **clamped** to the limit (stiffness re-checked there).
- joint_states or motor_states older than their timeout: **hold** (motor targets frozen
  where they are) until fresh data returns.
- A motor not following its target (tracking error over the limit for longer than the
  timeout): **fault**, targets set to the measured angles and latched until cleared.

Trajectories (msg_docs/joint_trajectory.md): checked whole (`plan_trajectory`); a new one
preempts the running one from the current desired state, a stiffness or position setpoint
cancels it (the other quantity stays where the trajectory had it), stale sensors or a
tracking fault abort it (hold, as above). Each change of a trajectory's execution comes
back as a `TrajectoryStatus`.

Every reaction comes back as an `Event` naming the field and the value; the node logs it
and publishes it on /diagnostics.
"""

from __future__ import annotations

import dataclasses
import enum
import math

from vsa_ros.control.planning import PendingPlan, PlanJob
from vsa_ros.control.setpoints import position_setpoint_error, stiffness_setpoint_error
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
from vsa_ros.model.antagonistic import AntagonisticJoint
from vsa_ros.model.errors import InfeasibleRequest, ModelError
from vsa_ros.model.solver import MotorSetpoint, solve_setpoint, stiffness_range
from vsa_ros.model.torque_sensor import estimate_joint, JointEstimate
from vsa_ros.pacing import PreviousTick

__all__ = ['CommanderConfig', 'Commander', 'Mode', 'Event', 'Level', 'TrajectoryStatus',
           'TrajectoryState']


class Level(enum.IntEnum):
    """Severity, with diagnostic_msgs/DiagnosticStatus values."""

    OK = 0
    WARN = 1
    ERROR = 2


class Mode(enum.Enum):
    WAITING = 'waiting for motor_states'
    RUNNING = 'running'
    HOLDING = 'holding: sensor data stale'
    FAULT = 'fault: a motor is not following'


@dataclasses.dataclass(frozen=True)
class Event:
    level: Level
    field: str
    value: object
    message: str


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


@dataclasses.dataclass(frozen=True)
class CommanderConfig:
    """Commander behaviour (see config/commander.yaml for the units and ranges)."""

    max_motor_speed_rad_s: float = 2.0
    joint_state_timeout_s: float = 0.5
    motor_state_timeout_s: float = 0.5
    tracking_error_limit_rad: float = 0.3
    tracking_timeout_s: float = 1.0
    initial_stiffness_nm_per_rad: float = 0.3
    initial_position_rad: float = 0.0


def rejection(status_updates: list[TrajectoryStatus], trajectory_id: int,
              exc: TrajectoryRejected, then: str) -> list[Event]:
    """A trajectory rejected (both commanders): its status (point, field, value) appended
    to `status_updates`, and the event saying so and what the joint does `then`."""
    status_updates.append(TrajectoryStatus(trajectory_id, TrajectoryState.REJECTED, str(exc),
                                           exc.index, exc.field, exc.value))
    return [Event(Level.WARN, f'joint_trajectory.{exc.field}', exc.value,
                  f'joint_trajectory {trajectory_id} rejected: {exc}; {then}')]


def accept_plan(status_updates: list[TrajectoryStatus], trajectory_id: int,
                request: TrajectoryRequest, result: object, now_s: float, not_running: str,
                then: str) -> tuple[object | None, list[Event]]:
    """A finished plan (both commanders): (the plan, its clock set by `trajectory_start`,
    and the `accepted` event) or (None, the rejection: the plan's own, `not_running` when
    that is not empty, or a stamp so old the trajectory is over)."""
    try:
        if isinstance(result, ModelError):
            raise TrajectoryRejected(-1, result.field, result.value, result.reason)
        if isinstance(result, Exception):
            raise result
        if not_running:
            raise TrajectoryRejected(-1, 'joint_trajectory', trajectory_id, not_running)
        plan = dataclasses.replace(result, start_s=trajectory_start(request,
                                                                    result.duration_s, now_s))
    except TrajectoryRejected as exc:
        return None, rejection(status_updates, trajectory_id, exc, then)
    status_updates.append(TrajectoryStatus(
        trajectory_id, TrajectoryState.ACCEPTED, f'{plan.duration_s:.3g} s, '
        f'{len(plan.times_s)} samples, starting in {max(plan.start_s - now_s, 0.0):.3g} s'))
    return plan, [Event(Level.OK, 'joint_trajectory', trajectory_id,
                        f'joint_trajectory {trajectory_id} accepted ({plan.duration_s:.3g} s)')]


class Commander:
    """Turns (stiffness, position) requests into motor targets for one joint.

    Time is passed in (`now_s`), so the logic is deterministic under test.
    """

    def __init__(self, joint: AntagonisticJoint, config: CommanderConfig,
                 limits: MotionLimits = MotionLimits()) -> None:
        self.joint = joint
        self.config = config
        self.limits = limits
        self.plan: Plan | None = None
        self.trajectory_id = 0            # of the running (or last) trajectory
        self._last_id = 0                 # of the last one received
        self._executing = False
        self._pending = PendingPlan()
        self._sensor_ages = PreviousTick()
        self.status_updates: list[TrajectoryStatus] = []   # drained by the node
        self.output_velocity: tuple[float, float] | None = None   # with a trajectory
        self.requested_stiffness = config.initial_stiffness_nm_per_rad
        self.requested_position = config.initial_position_rad
        self.setpoint: MotorSetpoint | None = None
        self.mode = Mode.WAITING
        self.output: tuple[float, float] | None = None
        self.measured_motors: tuple[float, float] | None = None
        self._motor_time: float | None = None
        self._joint_time: float | None = None
        self._tracking_since: float | None = None
        events = self._resolve()
        if self.setpoint is None:
            raise ModelError('initial_stiffness_nm_per_rad', config.initial_stiffness_nm_per_rad,
                             '; '.join(e.message for e in events))

    # -- setpoints ---------------------------------------------------------------------
    def set_stiffness(self, value: float, now_s: float = 0.0) -> list[Event]:
        """A new stiffness request [N·m/rad]; cancels a running trajectory."""
        error = stiffness_setpoint_error(value)
        if error:
            return [Event(Level.WARN, 'stiffness_setpoint', value,
                          f'{error}; holding {self.setpoint.stiffness_nm_per_rad:.4g}')]
        self._end_plan(now_s, TrajectoryState.PREEMPTED, 'cancelled by stiffness_setpoint')
        self._drop_pending('cancelled by stiffness_setpoint')
        self.requested_stiffness = value
        return self._resolve()

    def set_position(self, value: float, now_s: float = 0.0) -> list[Event]:
        """A new equilibrium position request [rad]; cancels a running trajectory."""
        error = position_setpoint_error(value)
        if error:
            return [Event(Level.WARN, 'position_setpoint', value,
                          f'{error}; holding {self.setpoint.position_rad:.4g} rad')]
        self._end_plan(now_s, TrajectoryState.PREEMPTED, 'cancelled by position_setpoint')
        self._drop_pending('cancelled by position_setpoint')
        self.requested_position = value
        return self._resolve()

    # -- trajectories ------------------------------------------------------------------
    def desired(self, now_s: float) -> DesiredState:
        """What the joint is asked to do now: the trajectory's state, or the setpoint."""
        if self.plan is not None:
            return self.plan.desired(now_s - self.plan.start_s)
        return DesiredState(self.setpoint.position_rad, self.setpoint.stiffness_nm_per_rad)

    def set_trajectory(self, request: TrajectoryRequest, now_s: float) -> list[Event]:
        """Check, plan and accept a trajectory at once (`request_trajectory`, the job run
        here, `finish_trajectory`): for callers with no thread to plan in."""
        events, job = self.request_trajectory(request, now_s)
        if job is None:
            return events
        return events + self.finish_trajectory(job.trajectory_id, job.result(), now_s)

    def request_trajectory(self, request: TrajectoryRequest, now_s: float
                           ) -> tuple[list[Event], PlanJob | None]:
        """A trajectory arrives: the quick checks now (one that fails them changes
        nothing: the joint keeps doing what it did); if it passes, the running trajectory
        stops where it is (its desired state held) and the returned job plans the new one
        from there, off the control loop's thread. Its result goes to `finish_trajectory`."""
        self._last_id += 1
        new_id = self._last_id
        try:
            if self.mode is not Mode.RUNNING:
                raise TrajectoryRejected(-1, 'joint_trajectory', new_id,
                                         f'the joint is not running ({self.mode.value})')
            check_request(self.joint, request)
        except TrajectoryRejected as exc:
            return rejection(self.status_updates, new_id, exc,
                             'the joint keeps doing what it did'), None
        self._end_plan(now_s, TrajectoryState.PREEMPTED, f'preempted by trajectory {new_id}')
        self._drop_pending(f'preempted by trajectory {new_id}')
        start, joint, limits = self.desired(now_s), self.joint, self.limits
        self._pending.hold(new_id, request)
        return [], PlanJob(new_id, lambda: plan_trajectory(joint, request, start, limits,
                                                           now_s))

    def finish_trajectory(self, trajectory_id: int, result: Plan | Exception, now_s: float
                          ) -> list[Event]:
        """The plan of `request_trajectory`'s job, or why there is none: accepted, its clock
        starting now (or at its stamp: `trajectory_start`), or rejected. A job overtaken by
        a setpoint or a newer trajectory is dropped (its preemption was reported)."""
        request = self._pending.take(trajectory_id)
        if request is None:
            return []
        not_running = '' if self.mode is Mode.RUNNING else \
            f'the joint stopped running while it was planned ({self.mode.value})'
        plan, events = accept_plan(self.status_updates, trajectory_id, request, result, now_s,
                                   not_running, 'the joint holds where it was when it arrived')
        if plan is not None:
            self.plan, self.trajectory_id, self._executing = plan, trajectory_id, False
        return events

    @property
    def planning(self) -> bool:
        """Whether a trajectory is being planned (the joint holds meanwhile)."""
        return self._pending.active

    def _drop_pending(self, reason: str) -> None:
        """A trajectory still being planned will not run."""
        dropped = self._pending.drop()
        if dropped is not None:
            self.status_updates.append(TrajectoryStatus(
                dropped, TrajectoryState.PREEMPTED, f'{reason} before it started'))

    def _end_plan(self, now_s: float, state: TrajectoryState, reason: str, *,
                  keep_state: bool = True) -> None:
        """Stop the running trajectory; with `keep_state` its current desired state becomes
        the setpoint (the joint stays where the trajectory had it)."""
        if self.plan is None:
            return
        if keep_state:
            here = self.desired(now_s)
            self.requested_position = here.position_rad
            self.requested_stiffness = here.stiffness_nm_per_rad
        self.plan = None
        self.output_velocity = None
        self.status_updates.append(TrajectoryStatus(self.trajectory_id, state, reason))
        if keep_state:
            self._resolve()

    def _trajectory_step(self, now_s: float) -> bool:
        """Advance a running trajectory; False when none runs (or it has not started)."""
        plan = self.plan
        if plan is None or now_s < plan.start_s:
            return False
        if not self._executing:
            self._executing = True
            self.status_updates.append(TrajectoryStatus(self.trajectory_id,
                                                        TrajectoryState.EXECUTING))
        t = now_s - plan.start_s
        positions, velocities = plan.motors(t)
        self.output, self.output_velocity = positions, velocities
        if t >= plan.duration_s:
            self.output_velocity = (0.0, 0.0)
            self.requested_position = float(plan.position_rad[-1])
            self.requested_stiffness = float(plan.stiffness_nm_per_rad[-1])
            self._resolve()
            self.plan = None
            self.status_updates.append(TrajectoryStatus(self.trajectory_id,
                                                        TrajectoryState.SUCCEEDED))
        return True

    def _resolve(self) -> list[Event]:
        events = []
        limit = self.joint.joint_limit_rad
        q0 = self.requested_position
        if abs(q0) > limit:
            q0 = math.copysign(limit, q0)
            events.append(Event(Level.WARN, 'position_setpoint', self.requested_position,
                                f'position_setpoint={self.requested_position:.4g} rad beyond '
                                f'the joint range +-{limit:.4g} rad: clamped to {q0:.4g}'))
        span = stiffness_range(self.joint, q0)
        k = min(max(self.requested_stiffness, span.minimum_nm_per_rad),
                span.maximum_nm_per_rad)
        if k != self.requested_stiffness:
            events.append(Event(
                Level.WARN, 'stiffness_setpoint', self.requested_stiffness,
                f'stiffness_setpoint={self.requested_stiffness:.4g} N*m/rad outside the '
                f'reachable {span.minimum_nm_per_rad:.4g} ... {span.maximum_nm_per_rad:.4g} '
                f'at {q0:.4g} rad: clamped to {k:.4g}'))
        try:
            self.setpoint = solve_setpoint(self.joint, k, q0)
        except (InfeasibleRequest, ModelError) as exc:
            events.append(Event(Level.ERROR, exc.field, exc.value, f'{exc}; holding the '
                                'previous setpoint'))
        return events

    # -- measurements ------------------------------------------------------------------
    def on_motor_states(self, upper_rad: float, lower_rad: float, now_s: float) -> list[Event]:
        """Measured motor angles at the gearhead output."""
        self.measured_motors = (upper_rad, lower_rad)
        self._motor_time = now_s
        if self.output is None:      # start where the motors are: never jerk
            self.output = self.measured_motors
            return [Event(Level.OK, 'motor_states', self.output,
                          f'motors at {upper_rad:.4f}, {lower_rad:.4f} rad: starting from there')]
        return []

    def on_joint_states(self, lever_upper_rad: float, lever_lower_rad: float,
                        position_rad: float, now_s: float) -> tuple[JointEstimate | None,
                                                                    list[Event]]:
        """Measured lever and joint angles -> torque/stiffness estimate."""
        for field, value in (('lever_upper', lever_upper_rad), ('lever_lower', lever_lower_rad),
                             ('finger_joint', position_rad)):
            if not math.isfinite(value):
                return None, [Event(Level.WARN, f'joint_states.{field}', value,
                                    f'joint_states {field} position={value!r}: channel invalid, '
                                    'sample ignored')]
        try:
            estimate = estimate_joint(self.joint, lever_upper_rad, lever_lower_rad, position_rad)
        except ModelError as exc:
            return None, [Event(Level.WARN, f'joint_states.{exc.field}', exc.value,
                                f'joint_states rejected: {exc}')]
        self._joint_time = now_s
        return estimate, []

    def clear_fault(self) -> list[Event]:
        """Leave the tracking fault (the operator has looked at the motors)."""
        if self.mode is not Mode.FAULT:
            return []
        self.mode = Mode.RUNNING
        self._tracking_since = None
        return [Event(Level.OK, 'fault', 'cleared', 'tracking fault cleared by request')]

    # -- control step --------------------------------------------------------------------
    def step(self, now_s: float, dt_s: float) -> tuple[tuple[float, float] | None, list[Event]]:
        """Advance by `dt_s`; returns the motor targets to publish (None: nothing yet)."""
        if self.output is None:
            return None, []
        events: list[Event] = []
        if self.mode is Mode.WAITING:
            if self._joint_time is None:          # hold at the measured angles until
                return self.output, events        # the first valid joint_states
            self.mode = Mode.RUNNING
            events.append(Event(Level.OK, 'joint_states', None, 'sensors up: running'))
        stale = self._stale_source(self._sensor_ages.judge(now_s))    # `PreviousTick`
        if self.mode is Mode.FAULT:
            return self.output, events
        if stale:
            if self.mode is not Mode.HOLDING:
                self.mode = Mode.HOLDING
                message = f'{stale} stale (no valid message for longer than its timeout): ' \
                    'holding the motors where they are'
                events.append(Event(Level.ERROR, stale, None, message))
                self._end_plan(now_s, TrajectoryState.ABORTED, message)
            return self.output, events
        if self.mode is Mode.HOLDING:
            self.mode = Mode.RUNNING
            events.append(Event(Level.OK, 'sensors', None, 'sensor data fresh again: resuming'))
        if self._tracking_fault(now_s):
            self.mode = Mode.FAULT
            message = f'motors not following their targets by more than ' \
                f'{self.config.tracking_error_limit_rad} rad for ' \
                f'{self.config.tracking_timeout_s} s: holding at the measured angles until ' \
                'clear_faults'
            self._end_plan(now_s, TrajectoryState.ABORTED, message)
            self.output = self.measured_motors
            events.append(Event(Level.ERROR, 'motor_states', self.measured_motors, message))
            return self.output, events
        if self._trajectory_step(now_s):
            return self.output, events
        self.output_velocity = None
        limit = self.config.max_motor_speed_rad_s * dt_s
        targets = (self.setpoint.motor_upper_rad, self.setpoint.motor_lower_rad)
        self.output = tuple(o + min(max(t - o, -limit), limit)
                            for o, t in zip(self.output, targets, strict=True))
        return self.output, events

    def _stale_source(self, now_s: float) -> str:
        c = self.config
        if self._motor_time is None or now_s - self._motor_time > c.motor_state_timeout_s:
            return 'motor_states'
        if self._joint_time is None or now_s - self._joint_time > c.joint_state_timeout_s:
            return 'joint_states'
        return ''

    def _tracking_fault(self, now_s: float) -> bool:
        error = max(abs(o - m) for o, m in zip(self.output, self.measured_motors, strict=True))
        if error <= self.config.tracking_error_limit_rad:
            self._tracking_since = None
            return False
        if self._tracking_since is None:
            self._tracking_since = now_s
        return now_s - self._tracking_since > self.config.tracking_timeout_s
