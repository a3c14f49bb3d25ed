"""The hand commander's logic, without ROS: per-joint setpoints and hand trajectories in,
coupled motor targets out.

A per-joint commander cannot run a finger: a distal joint's cables also act on the
proximal joints. Every change of any request is solved for the whole hand at once
(`CoupledHand.solve`). The single joint's reactions carry over, per joint and per finger
(the unit that holds or faults, since its joints share cables):

- NaN / ±inf / ≤ 0 stiffness, NaN / ±inf position of a joint: **rejected** (the field
  names the joint), that joint's last valid request is kept.
- A joint's position beyond its range: **clamped** to the limit. A stiffness outside the
  band the coupled solve can give there (which the distal cables raise): **clamped** to
  the nearest edge.
- A finger whose motor_states or joint_states are stale: that finger **holds** (its
  motors frozen where they are) until fresh data; the other fingers go on.
- A motor of a finger not following its target for longer than the timeout: that finger
  **faults** (targets at the measured angles, latched until clear_faults).

Every reaction is an `Event` (`vsa_ros.control.commander`) naming the field and value.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from vsa_ros.control.commander import (
    accept_plan,
    CommanderConfig,
    Event,
    Level,
    Mode,
    rejection,
    TrajectoryState,
    TrajectoryStatus,
)
from vsa_ros.control.planning import PendingPlan, PlanJob
from vsa_ros.control.setpoints import position_setpoint_error, stiffness_setpoint_error
from vsa_ros.control.trajectory import (
    MotionLimits,
    TrajectoryRejected,
    TrajectoryRequest,
)
from vsa_ros.hand.coupled import CoupledHand, HandInfeasible, HandSetpoint
from vsa_ros.hand.trajectory import check_hand_request, HandPlan, plan_hand_trajectory
from vsa_ros.model.errors import ModelError
from vsa_ros.pacing import PreviousTick

__all__ = ['HandCommander', 'FingerState']

#: A stiffness clamped into its band stays this fraction inside it, so that a torque of
#: rounding size (a feed-forward of 1e-7 N*m along a trajectory) does not push it out again.
CLAMP_MARGIN = 1e-3


@dataclasses.dataclass
class FingerState:
    """What the commander knows of one finger: joints and motors (indices), its mode."""

    name: str
    joints: np.ndarray
    motors: np.ndarray
    mode: Mode = Mode.WAITING
    motor_time_s: float | None = None
    tracking_since_s: float | None = None


class HandCommander:
    """Turns per-joint (stiffness, position) requests into the hand's motor targets.

    Time is passed in (`now_s`), so the logic is deterministic under test.
    """

    def __init__(self, hand: CoupledHand, config: CommanderConfig,
                 limits: MotionLimits = MotionLimits()) -> None:
        self.hand = hand
        self.config = config
        self.limits = limits
        n = hand.size
        self.requested_stiffness = np.full(n, config.initial_stiffness_nm_per_rad)
        self.requested_position = np.full(n, config.initial_position_rad)
        self.setpoint: HandSetpoint | None = None
        self.output: np.ndarray = np.full(2 * n, math.nan)       # NaN: no motor state yet
        self.output_velocity: np.ndarray | None = None
        self.measured_motors = np.full(2 * n, math.nan)
        self.measured_positions = np.full(n, math.nan)
        self.joint_time_s = np.full(n, math.nan)         # when each joint was last seen
        self.plan: HandPlan | None = None
        self.trajectory_id = 0            # of the running (or last) trajectory
        self._last_id = 0                 # of the last one received
        self.status_updates: list[TrajectoryStatus] = []   # drained by the node
        self._executing = False
        self._pending = PendingPlan()
        self._sensor_ages = PreviousTick()
        self.fingers: list[FingerState] = []
        for f in range(len(hand.description.fingers)):
            joints = np.flatnonzero(hand.finger_of_joint == f)
            motors = np.flatnonzero(hand.finger_of_joint[hand.cable_joint] == f)
            self.fingers.append(FingerState(hand.description.fingers[f].name, joints, motors))
        self._joint_index = {name: i for i, name in enumerate(hand.joint_names)}
        self._motor_index = {name: c for c, name in enumerate(hand.cable_names)}
        events = self._resolve()
        if self.setpoint is None:
            raise ModelError('initial_stiffness_nm_per_rad', config.initial_stiffness_nm_per_rad,
                             '; '.join(e.message for e in events))

    @property
    def motor_names(self) -> list[str]:
        return self.hand.cable_names

    # -- setpoints ---------------------------------------------------------------------
    def set_stiffness(self, joint: str, value: float, now_s: float = 0.0) -> list[Event]:
        """A new stiffness request for one joint [N·m/rad]; cancels a running trajectory."""
        i = self._joint_index[joint]
        error = stiffness_setpoint_error(value)
        if error:
            return [Event(Level.WARN, f'{joint}/stiffness_setpoint', value,
                          f'{joint}: {error}; holding '
                          f'{self.setpoint.stiffness_nm_per_rad[i]:.4g}')]
        events = self._cancel_plan(TrajectoryState.PREEMPTED, 'by a stiffness_setpoint', now_s)
        events += self._drop_pending('by a stiffness_setpoint')
        self.requested_stiffness[i] = value
        return events + self._resolve()

    def set_position(self, joint: str, value: float, now_s: float = 0.0) -> list[Event]:
        """A new equilibrium position for one joint [rad]; cancels a running trajectory."""
        i = self._joint_index[joint]
        error = position_setpoint_error(value)
        if error:
            return [Event(Level.WARN, f'{joint}/position_setpoint', value,
                          f'{joint}: {error}; holding {self.setpoint.position_rad[i]:.4g} rad')]
        events = self._cancel_plan(TrajectoryState.PREEMPTED, 'by a position_setpoint', now_s)
        events += self._drop_pending('by a position_setpoint')
        self.requested_position[i] = value
        return events + self._resolve()

    def _resolve(self) -> list[Event]:
        """Solve the whole hand for the requests, clamping what cannot be met."""
        events = []
        limit = self.hand.limit_rad
        q = np.clip(self.requested_position, -limit, limit)
        for i in np.flatnonzero(q != self.requested_position):
            name = self.hand.joint_names[i]
            events.append(Event(Level.WARN, f'{name}/position_setpoint',
                                float(self.requested_position[i]),
                                f'{name}: position_setpoint={self.requested_position[i]:.4g} rad '
                                f'beyond the joint range +-{limit[i]:.4g} rad: clamped to '
                                f'{q[i]:.4g}'))
        k = self.requested_stiffness.copy()
        failure: ModelError | None = None
        for _ in range(2 * self.hand.size + 1):
            try:
                self.setpoint = self.hand.solve(q, k)
                return events
            except HandInfeasible as exc:
                failure = exc
                if exc.what != 'stiffness' or exc.reachable is None:
                    break
                i = self._joint_index[exc.joint]
                low, high = exc.reachable
                clamped = min(max(k[i], low * (1 + CLAMP_MARGIN)), high * (1 - CLAMP_MARGIN))
                events.append(Event(Level.WARN, f'{exc.joint}/stiffness_setpoint', float(k[i]),
                                    f'{exc.joint}: stiffness_setpoint={k[i]:.4g} N*m/rad '
                                    f'{exc.reason}: clamped to {clamped:.4g}'))
                k[i] = clamped
            except ModelError as exc:
                failure = exc
                break
        events.append(Event(Level.ERROR, failure.field, failure.value,
                            f'{failure}; holding the previous setpoint'))
        return events

    # -- trajectories ------------------------------------------------------------------
    def desired(self, now_s: float) -> tuple[np.ndarray, np.ndarray]:
        """(positions, stiffnesses) the joints are asked for now."""
        if self.plan is not None:
            return self.plan.desired(now_s - self.plan.start_s)
        return self.setpoint.position_rad.copy(), self.setpoint.stiffness_nm_per_rad.copy()

    def desired_rates(self, now_s: float) -> tuple[np.ndarray, np.ndarray]:
        """(position rates [rad/s], stiffness rates [N·m/rad/s]) asked for now (0 without
        a trajectory)."""
        if self.plan is not None:
            return self.plan.rates(now_s - self.plan.start_s)
        zero = np.zeros(self.hand.size)
        return zero, zero.copy()

    def set_trajectory(self, request: TrajectoryRequest, now_s: float) -> list[Event]:
        """Check, plan and accept a hand trajectory at once (`request_trajectory`, the job
        run here, `finish_trajectory`): for callers with no thread to plan in."""
        events, job = self.request_trajectory(request, now_s)
        if job is None:
            return events
        return events + self.finish_trajectory(job.trajectory_id, job.result(), now_s)

    def request_trajectory(self, request: TrajectoryRequest, now_s: float
                           ) -> tuple[list[Event], PlanJob | None]:
        """A trajectory arrives: the quick checks now (a request that fails them changes
        nothing); if it passes them, the running trajectory stops (its desired state held)
        and the returned job plans the new one from there, off the control loop's thread.
        Hand the job's result to `finish_trajectory`."""
        self._last_id += 1
        tid = self._last_id
        try:
            if self._stopped_fingers:
                raise TrajectoryRejected(-1, 'joint_trajectory', tid,
                                         f'fingers {self._stopped_fingers} are not running')
            check_hand_request(self.hand, request)
        except TrajectoryRejected as exc:
            return rejection(self.status_updates, tid, exc,
                             'the hand keeps doing what it did'), None
        events = self._cancel_plan(TrajectoryState.PREEMPTED, f'by trajectory {tid}', now_s)
        events += self._drop_pending(f'by trajectory {tid}')
        q, k = self.desired(now_s)
        hand, limits = self.hand, self.limits
        self._pending.hold(tid, request)
        return events, PlanJob(tid, lambda: plan_hand_trajectory(hand, request, q, k, limits,
                                                                 now_s))

    def finish_trajectory(self, trajectory_id: int, result: HandPlan | Exception,
                          now_s: float) -> list[Event]:
        """The plan of `request_trajectory`'s job (or why there is none): accepted, its
        clock starting now (or at its stamp, `trajectory_start`), or rejected. A job
        overtaken by a setpoint or a newer trajectory is dropped (already reported)."""
        request = self._pending.take(trajectory_id)
        if request is None:
            return []
        waiting = self._stopped_fingers
        not_running = f'fingers {waiting} stopped running while it was planned' \
            if waiting else ''
        plan, events = accept_plan(self.status_updates, trajectory_id, request,
                                   result, now_s, not_running,
                                   'the hand holds where it was when it arrived')
        if plan is not None:
            self.plan, self.trajectory_id, self._executing = plan, trajectory_id, False
        return events

    @property
    def _stopped_fingers(self) -> list[str]:
        """The fingers not running (waiting, holding or faulted)."""
        return [f.name for f in self.fingers if f.mode is not Mode.RUNNING]

    @property
    def planning(self) -> bool:
        """Whether a trajectory is being planned (the hand holds meanwhile)."""
        return self._pending.active

    def _drop_pending(self, reason: str) -> list[Event]:
        """A trajectory still being planned is preempted before it starts."""
        tid = self._pending.drop()
        if tid is None:
            return []
        self.status_updates.append(TrajectoryStatus(tid, TrajectoryState.PREEMPTED,
                                                    f'{reason}, before it started'))
        return [Event(Level.OK, 'joint_trajectory', tid,
                      f'joint_trajectory {tid} preempted {reason}, before it started')]

    def _cancel_plan(self, state: TrajectoryState, reason: str, now_s: float, *,
                     keep_state: bool = True) -> list[Event]:
        """Stop the running trajectory (preempted or aborted, and why); with `keep_state`
        the joints' requests become its desired state now (they stay where the trajectory
        had them)."""
        if self.plan is None:
            return []
        self.status_updates.append(TrajectoryStatus(self.trajectory_id, state, reason))
        if keep_state:
            q, k = self.plan.desired(now_s - self.plan.start_s)
            self.requested_position, self.requested_stiffness = q.copy(), k.copy()
        self.plan = None
        self.output_velocity = None
        level = Level.ERROR if state is TrajectoryState.ABORTED else Level.OK
        events = [Event(level, 'joint_trajectory', self.trajectory_id,
                        f'joint_trajectory {self.trajectory_id} {state.value}: {reason}')]
        return events + (self._resolve() if keep_state else [])

    # -- measurements ------------------------------------------------------------------
    def on_motor_states(self, positions: dict[str, float], now_s: float) -> list[Event]:
        """Measured motor angles (any subset of the hand's motors, e.g. one finger's)."""
        events = []
        seen = np.zeros(len(self.motor_names), bool)
        for name, value in positions.items():
            c = self._motor_index.get(name)
            if c is not None and math.isfinite(value):
                self.measured_motors[c] = value
                seen[c] = True
        for finger in self.fingers:
            if not seen[finger.motors].all():
                continue
            finger.motor_time_s = now_s
            if np.isnan(self.output[finger.motors]).any():    # start where they are
                self.output[finger.motors] = self.measured_motors[finger.motors]
                events.append(Event(Level.OK, f'{finger.name}/motor_states', None,
                                    f'{finger.name}: motors found, starting from there'))
        return events

    def on_joint_states(self, positions: dict[str, float], now_s: float) -> list[Event]:
        """Measured joint angles (any subset of the hand's joints: a front end may publish
        each joint, or each finger, on its own). A finger's joint_states are as old as its
        oldest joint's."""
        events = []
        for name, value in positions.items():
            j = self._joint_index.get(name)
            if j is None:
                continue
            if not math.isfinite(value):
                events.append(Event(Level.WARN, f'joint_states.{name}', value,
                                    f'joint_states {name} position={value!r}: channel '
                                    'invalid, sample ignored'))
                continue
            self.measured_positions[j] = value
            self.joint_time_s[j] = now_s
        return events

    def _joints_seen_s(self, finger: FingerState) -> float | None:
        """When the finger's oldest joint was last seen (None: one never was)."""
        times = self.joint_time_s[finger.joints]
        return None if np.isnan(times).any() else float(times.min())

    def clear_faults(self) -> list[Event]:
        """Leave the tracking fault of every faulted finger."""
        events = []
        for finger in self.fingers:
            if finger.mode is Mode.FAULT:
                finger.mode, finger.tracking_since_s = Mode.RUNNING, None
                events.append(Event(Level.OK, f'{finger.name}/fault', 'cleared',
                                    f'{finger.name}: tracking fault cleared by request'))
        return events

    # -- control step --------------------------------------------------------------------
    def step(self, now_s: float, dt_s: float) -> tuple[np.ndarray | None, list[Event]]:
        """Advance by `dt_s`: the motor targets to publish (None until any motor is known)."""
        if np.isnan(self.output).all():
            return None, []
        events: list[Event] = []
        targets, velocity = self._targets(now_s, events)
        limit = self.config.max_motor_speed_rad_s * dt_s
        # Sensor age is judged at the previous step (`PreviousTick`).
        judged_s = self._sensor_ages.judge(now_s)
        for finger in self.fingers:
            events += self._finger_step(finger, now_s, judged_s)
            m = finger.motors
            if finger.mode is not Mode.RUNNING or np.isnan(self.output[m]).any():
                continue
            if velocity is not None:
                self.output[m] = targets[m]
            else:
                self.output[m] += np.clip(targets[m] - self.output[m], -limit, limit)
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
            q, k = plan.desired(plan.duration_s)
            self.requested_position, self.requested_stiffness = q.copy(), k.copy()
            self.plan = None
            self.status_updates.append(TrajectoryStatus(self.trajectory_id,
                                                        TrajectoryState.SUCCEEDED))
            events.append(Event(Level.OK, 'joint_trajectory', self.trajectory_id,
                                f'joint_trajectory {self.trajectory_id} succeeded'))
            events += self._resolve()
            return self.setpoint.motor_rad, None
        return positions, velocities

    def _finger_step(self, finger: FingerState, now_s: float, judged_s: float) -> list[Event]:
        c, name = self.config, finger.name
        if finger.mode is Mode.WAITING:
            if self._joints_seen_s(finger) is None or finger.motor_time_s is None:
                return []
            finger.mode = Mode.RUNNING
            return [Event(Level.OK, f'{name}/joint_states', None, f'{name}: sensors up: running')]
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
            if finger.mode is not Mode.HOLDING:
                finger.mode = Mode.HOLDING
                events = [Event(Level.ERROR, f'{name}/{stale}', None,
                                f'{name}: {stale} stale (no valid message for longer than '
                                'its timeout): holding its motors where they are')]
                return events + self._cancel_plan(TrajectoryState.ABORTED,
                                                  f'{name} {stale} stale', now_s)
            return []
        events = []
        if finger.mode is Mode.HOLDING:
            finger.mode = Mode.RUNNING
            events.append(Event(Level.OK, f'{name}/sensors', None,
                                f'{name}: sensor data fresh again: resuming'))
        m = finger.motors
        error = np.abs(self.output[m] - self.measured_motors[m]).max()
        if error <= c.tracking_error_limit_rad:
            finger.tracking_since_s = None
            return events
        if finger.tracking_since_s is None:
            finger.tracking_since_s = now_s
        if now_s - finger.tracking_since_s > c.tracking_timeout_s:
            finger.mode = Mode.FAULT
            worst = self.motor_names[m[int(np.argmax(np.abs(self.output[m]
                                                            - self.measured_motors[m])))]]
            self.output[m] = self.measured_motors[m]
            events.append(Event(Level.ERROR, f'{name}/motor_states', worst,
                                f'{name}: motor {worst} not following its target by more than '
                                f'{c.tracking_error_limit_rad} rad for {c.tracking_timeout_s} '
                                's: the finger holds at the measured angles until clear_faults'))
            events += self._cancel_plan(TrajectoryState.ABORTED, f'{name} faulted', now_s)
        return events
