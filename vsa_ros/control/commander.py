"""The commander's logic, without ROS, for any description (the single joint is one joint
of one finger): per-joint setpoints and trajectories in, rate-limited motor targets out.

A per-joint commander cannot run a finger: a distal joint's cables also act on the
proximal joints. Every change of any request is solved for the whole description at once
(`CoupledModel.solve`; with one joint, the single joint's solve). Reactions (documented in
msg_docs/stiffness_setpoint.md, position_setpoint.md, hand.md), per joint and per finger
(the unit that holds or faults, since its joints share cables):

- NaN / ±inf / ≤ 0 stiffness, NaN / ±inf position of a joint: **rejected** (the field
  names the joint's topic), that joint's last valid request is held.
- A position beyond the joint's range: **clamped** to the limit. A stiffness outside the
  band the solve can give there (which distal cables raise): **clamped** to the nearest
  edge.
- A finger whose motor_states or joint_states are older than their timeout: that finger
  **holds** (its motors frozen where they are) until fresh data; the others go on.
- A motor of a finger not following its target for longer than the timeout: that finger
  **faults** (targets at the measured angles, latched until clear_faults).

Trajectories (msg_docs/joint_trajectory.md): checked whole (`plan_trajectory`); a new one
preempts the running one from the current desired state, a setpoint cancels it (the
other quantities stay where the trajectory had them), stale sensors or a tracking fault
abort it (hold, as above). Along a trajectory the motor targets move at most 1.2 × the
motion's motor speed limit per second: a plan that starts while the motors are still on
their way to the setpoint takes them there at that speed instead of in one step. Each
change of a trajectory's execution comes back as a `TrajectoryStatus`; every reaction as
an `Event` naming the field and the value (the node logs it and publishes it on
/diagnostics).
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import math

import numpy as np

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
from vsa_ros.model.coupled import CoupledModel, Setpoint
from vsa_ros.model.errors import ModelError
from vsa_ros.pacing import PreviousTick

__all__ = ['CommanderConfig', 'Commander', 'Mode', 'Event', 'Level', 'TrajectoryStatus',
           'TrajectoryState', 'FingerState', 'Estimate']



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


#: How much faster than the motion limit a motor target may move along a trajectory.
_TRAJECTORY_HEADROOM = 1.2
#: The worst first: what a description's mode is when its fingers' differ.
_WORST_FIRST = (Mode.FAULT, Mode.HOLDING, Mode.WAITING, Mode.RUNNING)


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


@dataclasses.dataclass
class FingerState:
    """What the commander knows of one finger: joints and motors (indices), its mode."""

    name: str
    joints: np.ndarray
    motors: np.ndarray
    channels: np.ndarray
    mode: Mode = Mode.WAITING
    motor_time_s: float | None = None
    tracking_since_s: float | None = None
    stale: str = ''                  # while holding: the topic that is stale


@dataclasses.dataclass(frozen=True)
class Estimate:
    """What the lever and joint angles say (per joint): the external torque [N·m], the
    stiffness matrix K [N·m/rad], and the half-width of the band friction leaves around
    the torque [N·m]."""

    torque_nm: np.ndarray
    stiffness_matrix_nm_per_rad: np.ndarray
    torque_band_nm: np.ndarray


class Commander:
    """Turns per-joint (stiffness, position) requests into the description's motor targets.

    Time is passed in (`now_s`), so the logic is deterministic under test. With one joint
    its fields and messages are the single joint's (`stiffness_setpoint`, `motor_states`);
    with more they carry the joint's or finger's name (`index_pip/stiffness_setpoint`).
    """

    def __init__(self, hand: CoupledModel, config: CommanderConfig,
                 limits: MotionLimits = MotionLimits()) -> None:
        self.hand = hand
        self.config = config
        self.limits = limits
        #: Whether events name their joint or finger: not where the description's joints
        #: have the namespace's own topics (the single joint's `stiffness_setpoint`).
        self._labelled = hand.description.labelled
        n = hand.size
        self.requested_stiffness = np.full(n, config.initial_stiffness_nm_per_rad)
        self.requested_position = np.full(n, config.initial_position_rad)
        self.setpoint: Setpoint | None = None
        self.output: np.ndarray = np.full(2 * n, math.nan)       # NaN: no motor state yet
        self.output_velocity: np.ndarray | None = None
        self.measured_motors = np.full(2 * n, math.nan)
        self.plan: Plan | None = None
        self.trajectory_id = 0            # of the running (or last) trajectory
        self._last_id = 0                 # of the last one received
        #: Counts what was asked of the joints (a setpoint or a trajectory that passed its
        #: first checks); `last_request` names the latest: what preempted an action goal.
        self.requests = 0
        self.last_request = ''
        self.status_updates: list[TrajectoryStatus] = []   # drained by the node
        self._executing = False
        self._pending = PendingPlan()
        self._sensor_ages = PreviousTick()
        description = hand.description
        self.lever_names = description.lever_names
        # The pots: every lever (cable order), then every joint; when each was last valid.
        self._channels = {name: i for i, name in enumerate((*self.lever_names,
                                                            *hand.joint_names))}
        self.channel_time_s = np.full(len(self._channels), math.nan)
        self.angles: dict[str, float] = {}               # newest valid angle of each channel
        self.fingers: list[FingerState] = []
        for f, finger in enumerate(description.fingers):
            joints = np.flatnonzero(hand.finger_of_joint == f)
            motors = np.flatnonzero(hand.finger_of_joint[hand.cable_joint] == f)
            self.fingers.append(FingerState(finger.name, joints, motors,
                                            np.concatenate([motors, 2 * n + joints])))
        self._joint_index = {name: i for i, name in enumerate(hand.joint_names)}
        self._motor_index = {name: c for c, name in enumerate(hand.cable_names)}
        self._topic = {name: {t: description.joint_topic(name, t)
                              for t in ('stiffness_setpoint', 'position_setpoint')}
                       for name in hand.joint_names}
        #: What starting said: an initial setpoint clamped into reach, named (the node logs
        #: it); none is refused (a position that no stiffness holds raises).
        self.start_events = self._resolve()
        if self.setpoint is None:
            raise ModelError('initial_position_rad', config.initial_position_rad,
                             '; '.join(e.message for e in self.start_events))

    @property
    def motor_names(self) -> list[str]:
        return self.hand.cable_names

    @property
    def mode(self) -> Mode:
        """The worst of the fingers' modes (the single joint's mode)."""
        modes = {f.mode for f in self.fingers}
        return next(m for m in _WORST_FIRST if m in modes)

    def _field(self, owner: str, field: str) -> str:
        """An event's field, under its joint or finger where the description labels them."""
        return f'{owner}/{field}' if self._labelled else field

    def _who(self, owner: str) -> str:
        return f'{owner}: ' if self._labelled else ''

    # -- setpoints ---------------------------------------------------------------------
    def set_stiffness(self, joint: str, value: float, now_s: float = 0.0) -> list[Event]:
        """A new stiffness request for one joint [N·m/rad]; cancels a running trajectory."""
        return self._set(joint, 'stiffness_setpoint', value, now_s)

    def set_position(self, joint: str, value: float, now_s: float = 0.0) -> list[Event]:
        """A new equilibrium position for one joint [rad]; cancels a running trajectory."""
        return self._set(joint, 'position_setpoint', value, now_s)

    def _set(self, joint: str, topic: str, value: float, now_s: float) -> list[Event]:
        i = self._joint_index[joint]
        stiffness = topic == 'stiffness_setpoint'
        error = (stiffness_setpoint_error if stiffness else position_setpoint_error)(value)
        if error:
            held = self.setpoint.stiffness_nm_per_rad[i] if stiffness else \
                self.setpoint.position_rad[i]
            return [Event(Level.WARN, self._topic[joint][topic], value,
                          f'{self._who(joint)}{error}; holding {held:.4g}'
                          f'{"" if stiffness else " rad"}')]
        events = self._cancel_plan(TrajectoryState.PREEMPTED, f'cancelled by {topic}', now_s)
        events += self._drop_pending(f'cancelled by {topic}')
        self._asked(self._topic[joint][topic])
        (self.requested_stiffness if stiffness else self.requested_position)[i] = value
        return events + self._resolve()

    def _asked(self, what: str) -> None:
        self.requests += 1
        self.last_request = what

    def _resolve(self) -> list[Event]:
        """Solve the whole description for the requests, clamping what cannot be met."""
        events = []
        limit = self.hand.limit_rad
        q = np.clip(self.requested_position, -limit, limit)
        for i in np.flatnonzero(q != self.requested_position):
            name = self.hand.joint_names[i]
            events.append(Event(Level.WARN, self._topic[name]['position_setpoint'],
                                float(self.requested_position[i]),
                                f'{self._who(name)}position_setpoint='
                                f'{self.requested_position[i]:.4g} rad beyond the joint range '
                                f'+-{limit[i]:.4g} rad: clamped to {q[i]:.4g}'))
        try:
            self.setpoint, clamps = self.hand.solve_within_reach(q, self.requested_stiffness)
        except ModelError as failure:
            return events + [Event(Level.ERROR, failure.field, failure.value,
                                   f'{failure}; holding the previous setpoint')]
        return events + [Event(Level.WARN, self._topic[c.joint]['stiffness_setpoint'],
                               c.requested_nm_per_rad,
                               f'{self._who(c.joint)}stiffness_setpoint='
                               f'{c.requested_nm_per_rad:.4g} N*m/rad {c.reason}: clamped to '
                               f'{c.clamped_nm_per_rad:.4g}') for c in clamps]

    # -- trajectories ------------------------------------------------------------------
    def desired(self, now_s: float) -> DesiredState:
        """What the joints are asked for now: the trajectory's state, or the setpoint."""
        if self.plan is not None:
            return self.plan.desired(now_s - self.plan.start_s)
        return DesiredState(self.setpoint.position_rad.copy(),
                            self.setpoint.stiffness_nm_per_rad.copy())

    def set_trajectory(self, request: TrajectoryRequest, now_s: float) -> list[Event]:
        """Check, plan and accept a trajectory at once (`request_trajectory`, the job run
        here, `finish_trajectory`): for callers with no thread to plan in."""
        events, job = self.request_trajectory(request, now_s)
        if job is None:
            return events
        return events + self.finish_trajectory(job.trajectory_id, job.result(), now_s)

    def request_trajectory(self, request: TrajectoryRequest, now_s: float,
                           source: str = 'joint_trajectory'
                           ) -> tuple[list[Event], PlanJob | None]:
        """A trajectory arrives: the quick checks now (one that fails them changes
        nothing: the joints keep doing what they did); if it passes, the running
        trajectory stops where it is (its desired state held) and the returned job plans
        the new one from there, off the control loop's thread. Its result goes to
        `finish_trajectory`."""
        self._last_id += 1
        tid = self._last_id
        try:
            if self.mode is not Mode.RUNNING:
                raise TrajectoryRejected(-1, 'joint_trajectory', tid, self._not_running())
            check_request(self.hand, request)
        except TrajectoryRejected as exc:
            return self._rejected(tid, exc, 'keeps doing what it did'), None
        by = f'preempted by {source} (trajectory {tid})'
        events = self._cancel_plan(TrajectoryState.PREEMPTED, by, now_s)
        events += self._drop_pending(by)
        self._asked(f'{source} (trajectory {tid})')
        start, hand, limits = self.desired(now_s), self.hand, self.limits
        self._pending.hold(tid, request)
        return events, PlanJob(tid, functools.partial(plan_trajectory, hand, request, start,
                                                      limits, now_s))

    def finish_trajectory(self, trajectory_id: int, result: Plan | Exception, now_s: float
                          ) -> list[Event]:
        """The plan of `request_trajectory`'s job, or why there is none: accepted, its clock
        starting now (or at its stamp: `trajectory_start`), or rejected. A job overtaken by
        a setpoint or a newer trajectory is dropped (its preemption was reported)."""
        request = self._pending.take(trajectory_id)
        if request is None:
            return []
        try:
            if isinstance(result, ModelError):
                raise TrajectoryRejected(-1, result.field, result.value, result.reason)
            if isinstance(result, Exception):
                raise result
            if self.mode is not Mode.RUNNING:
                raise TrajectoryRejected(-1, 'joint_trajectory', trajectory_id,
                                         f'{self._not_running()} since it arrived')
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

    @property
    def last_trajectory_id(self) -> int:
        """The id given to the latest trajectory request (accepted or not)."""
        return self._last_id

    def stop_trajectory(self, state: TrajectoryState, reason: str, now_s: float
                        ) -> list[Event]:
        """Stop the running (or still planning) trajectory, the joints held where it had
        them now: an action goal cancelled or out of its path tolerance."""
        return self._cancel_plan(state, reason, now_s) + self._drop_pending(reason)

    def _not_running(self) -> str:
        return 'not running: ' + ', '.join(f'{f.name} ({f.mode.value})' for f in self.fingers
                                           if f.mode is not Mode.RUNNING)

    def _rejected(self, trajectory_id: int, exc: TrajectoryRejected, then: str) -> list[Event]:
        """A trajectory rejected: its status (point, field, value) and the event saying so
        and what the joints do `then`."""
        self.status_updates.append(TrajectoryStatus(trajectory_id, TrajectoryState.REJECTED,
                                                    str(exc), exc.index, exc.field, exc.value))
        return [Event(Level.WARN, f'joint_trajectory.{exc.field}', exc.value,
                      f'joint_trajectory {trajectory_id} rejected: {exc}; each joint {then}')]

    @property
    def planning(self) -> bool:
        """Whether a trajectory is being planned (the joints hold meanwhile)."""
        return self._pending.active

    def _drop_pending(self, reason: str) -> list[Event]:
        """A trajectory still being planned is preempted before it starts."""
        tid = self._pending.drop()
        if tid is None:
            return []
        self.status_updates.append(TrajectoryStatus(tid, TrajectoryState.PREEMPTED,
                                                    f'{reason} before it started'))
        return [Event(Level.OK, 'joint_trajectory', tid,
                      f'joint_trajectory {tid} {reason} before it started')]

    def _cancel_plan(self, state: TrajectoryState, reason: str, now_s: float, *,
                     keep_state: bool = True) -> list[Event]:
        """Stop the running trajectory (preempted or aborted, and why); with `keep_state`
        the joints' requests become its desired state now (they stay where the trajectory
        had them)."""
        if self.plan is None:
            return []
        self.status_updates.append(TrajectoryStatus(self.trajectory_id, state, reason))
        if keep_state:
            here = self.plan.desired(now_s - self.plan.start_s)
            self.requested_position = here.position_rad.copy()
            self.requested_stiffness = here.stiffness_nm_per_rad.copy()
        self.plan = None
        self.output_velocity = None
        level = Level.ERROR if state is TrajectoryState.ABORTED else Level.OK
        events = [Event(level, 'joint_trajectory', self.trajectory_id,
                        f'joint_trajectory {self.trajectory_id} {state.value}: {reason}')]
        return events + (self._resolve() if keep_state else [])

    # -- measurements ------------------------------------------------------------------
    def on_motor_states(self, positions: dict[str, float], now_s: float) -> list[Event]:
        """Measured motor angles (any fingers' whole sets; a finger counts as seen when all
        its motors are in one message)."""
        events = []
        seen = np.zeros(len(self.motor_names), bool)
        for name, value in positions.items():
            c = self._motor_index.get(name)
            if c is not None and math.isfinite(value):
                self.measured_motors[c] = value
                seen[c] = True
        for finger in self.fingers:
            m = finger.motors
            if not seen[m].all():
                continue
            finger.motor_time_s = now_s
            if np.isnan(self.output[m]).any():    # start where the motors are: never jerk
                self.output[m] = self.measured_motors[m]
                at = ', '.join(f'{v:.4f}' for v in self.output[m])
                events.append(Event(Level.OK, self._field(finger.name, 'motor_states'),
                                    tuple(self.output[m]), f'{self._who(finger.name)}motors '
                                    f'at {at} rad: starting from there'))
        return events

    def on_joint_states(self, positions: dict[str, float], now_s: float
                        ) -> tuple[Estimate | None, list[Event]]:
        """Measured lever and joint angles (any subset: a front end may publish each finger
        on its own): the estimate once every channel is known, and what was wrong. A
        non-finite angle is not used (nor estimated from); a sample whose levers are
        outside their travel is not used at all. A finger's joint_states are as old as
        its oldest channel's."""
        events, fresh = [], {}
        for name, value in positions.items():
            if name not in self._channels:
                continue
            if not math.isfinite(value):
                events.append(Event(Level.WARN, f'joint_states.{name}', value,
                                    f'joint_states {name} position={value!r}: channel '
                                    'invalid, sample ignored'))
                continue
            fresh[name] = value
        angles = {**self.angles, **fresh}
        estimate = None
        if len(angles) == len(self._channels) and not events:
            try:
                estimate = Estimate(*self.hand.estimate(
                    np.array([angles[n] for n in self.lever_names]),
                    np.array([angles[n] for n in self.hand.joint_names])))
            except ModelError as exc:
                field = exc.field
                for cable, lever in zip(self.hand.cable_names, self.lever_names, strict=True):
                    field = field.replace(f'{cable}.', f'{lever}.')
                return None, events + [Event(Level.WARN, f'joint_states.{field}', exc.value,
                                             f'joint_states rejected: {field}={exc.value!r}: '
                                             f'{exc.reason}')]
        self.angles = angles
        self.channel_time_s[[self._channels[name] for name in fresh]] = now_s
        return estimate, events

    def _joints_seen_s(self, finger: FingerState) -> float | None:
        """When the finger's oldest channel was last valid (None: one never was)."""
        times = self.channel_time_s[finger.channels]
        return None if np.isnan(times).any() else float(times.min())

    def clear_faults(self) -> list[Event]:
        """Leave the tracking fault of every faulted finger (the operator has looked at
        the motors)."""
        events = []
        for finger in self.fingers:
            if finger.mode is Mode.FAULT:
                finger.mode, finger.tracking_since_s = Mode.RUNNING, None
                events.append(Event(Level.OK, self._field(finger.name, 'fault'), 'cleared',
                                    f'{self._who(finger.name)}tracking fault cleared by '
                                    'request'))
        return events

    # -- control step --------------------------------------------------------------------
    def step(self, now_s: float, dt_s: float) -> tuple[np.ndarray | None, list[Event]]:
        """Advance by `dt_s`: the motor targets to publish (None until any motor is known;
        NaN for a finger whose motors are not)."""
        if np.isnan(self.output).all():
            return None, []
        events: list[Event] = []
        targets, velocity = self._targets(now_s, events)
        limit = self.config.max_motor_speed_rad_s * dt_s
        # Along a trajectory the plan's own speed (checked against motion's limit), with
        # headroom for its interpolation: a plan that starts while the motors are still on
        # their way to the setpoint (just after start-up) does not make them jump there.
        along = _TRAJECTORY_HEADROOM * max(self.config.max_motor_speed_rad_s,
                                           self.limits.max_motor_speed_rad_s) * dt_s
        # Sensor age is judged at the previous step (`PreviousTick`).
        judged_s = self._sensor_ages.judge(now_s)
        for finger in self.fingers:
            events += self._finger_step(finger, now_s, judged_s)
            m = finger.motors
            if finger.mode is not Mode.RUNNING or np.isnan(self.output[m]).any():
                continue
            step = limit if velocity is None else along
            self.output[m] += np.clip(targets[m] - self.output[m], -step, step)
        self.output_velocity = velocity
        return self.output.copy(), events

    def _targets(self, now_s: float, events: list[Event]):
        """Motor targets now: the trajectory's (with velocities) or the setpoint's."""
        plan = self.plan
        if plan is None or now_s < plan.start_s:
            return self.setpoint.motor_rad, None
        t = now_s - plan.start_s
        if not self._executing:
            self._executing = True
            self.status_updates.append(TrajectoryStatus(self.trajectory_id,
                                                        TrajectoryState.EXECUTING))
        positions, velocities = plan.motors(t)
        if t >= plan.duration_s:
            end = plan.desired(plan.duration_s)
            self.requested_position = end.position_rad.copy()
            self.requested_stiffness = end.stiffness_nm_per_rad.copy()
            self.plan = None
            self.status_updates.append(TrajectoryStatus(self.trajectory_id,
                                                        TrajectoryState.SUCCEEDED))
            events.append(Event(Level.OK, 'joint_trajectory', self.trajectory_id,
                                f'joint_trajectory {self.trajectory_id} succeeded'))
            events += self._resolve()
            return positions, np.zeros_like(velocities)
        return positions, velocities

    def _finger_step(self, finger: FingerState, now_s: float, judged_s: float) -> list[Event]:
        c, name = self.config, finger.name
        who = self._who(name)
        if finger.mode is Mode.WAITING:
            if self._joints_seen_s(finger) is None or finger.motor_time_s is None:
                return []
            finger.mode = Mode.RUNNING
            return [Event(Level.OK, self._field(name, 'joint_states'), None,
                          f'{who}sensors up: running')]
        if finger.mode is Mode.FAULT:
            return []
        stale = ''
        if finger.motor_time_s is None or \
                judged_s - finger.motor_time_s > c.motor_state_timeout_s:
            stale = 'motor_states'
        elif (seen := self._joints_seen_s(finger)) is None or \
                judged_s - seen > c.joint_state_timeout_s:
            stale = 'joint_states'
        if stale:
            if finger.mode is Mode.HOLDING and finger.stale == stale:
                return []
            holding, finger.mode, finger.stale = finger.mode is Mode.HOLDING, Mode.HOLDING, stale
            message = f'{who}{stale} stale (no valid message for longer than its timeout): ' \
                'holding the motors where they are'
            events = [Event(Level.ERROR, self._field(name, stale), None, message)]
            # Still holding, for another topic now (the first came back): say which.
            return events if holding else \
                events + self._cancel_plan(TrajectoryState.ABORTED, message, now_s)
        events = []
        if finger.mode is Mode.HOLDING:
            finger.mode, finger.stale = Mode.RUNNING, ''
            events.append(Event(Level.OK, self._field(name, 'sensors'), None,
                                f'{who}sensor data fresh again: resuming'))
        m = finger.motors
        error = np.abs(self.output[m] - self.measured_motors[m])
        if error.max() <= c.tracking_error_limit_rad:
            finger.tracking_since_s = None
            return events
        if finger.tracking_since_s is None:
            finger.tracking_since_s = now_s
        if now_s - finger.tracking_since_s > c.tracking_timeout_s:
            finger.mode = Mode.FAULT
            worst = self.motor_names[m[int(np.argmax(error))]]
            message = f'{who}motor {worst} not following its target by more than ' \
                f'{c.tracking_error_limit_rad} rad for {c.tracking_timeout_s} s: holding ' \
                'at the measured angles until clear_faults'
            self.output[m] = self.measured_motors[m]
            events.append(Event(Level.ERROR, self._field(name, 'motor_states'), worst, message))
            events += self._cancel_plan(TrajectoryState.ABORTED, message, now_s)
        return events
