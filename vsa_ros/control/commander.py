"""The commander's logic, without ROS, for any description (the single joint is one joint
of one finger): per-joint setpoints and trajectories in, rate-limited motor targets out.

A per-joint commander cannot run a finger: a distal joint's cables also act on the
proximal joints. Every change of any request is solved for the whole description at once
(`CoupledModel.solve_within_reach`). Reactions (msg_docs/stiffness_setpoint.md,
position_setpoint.md, hand.md), per joint:

- NaN / ±inf / ≤ 0 stiffness, NaN / ±inf position of a joint: **rejected** (the field
  names the joint's topic), that joint's last valid request is held.
- A position beyond the joint's range: **clamped** to the limit. A stiffness outside the
  band the solve can give there (which distal cables raise): **clamped** strictly inside
  the nearest edge.

Per finger (stale sensors hold it, a motor not following faults it): `supervision`.
Trajectories (msg_docs/joint_trajectory.md: checked whole, planned off the loop, a new one
preempting, a setpoint cancelling, a hold or fault aborting): `trajectory_runner`. Along
a trajectory the motor targets move at most 1.2 × the motion's motor speed limit per
second: a plan that starts while the motors are still on their way to the setpoint takes
them there at that speed instead of in one step. Every reaction is an `Event` naming the
field and the value (the node logs it and publishes it on /diagnostics).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from vsa_ros.control.events import Event, Level, Wording
from vsa_ros.control.planning import PlanJob
from vsa_ros.control.setpoints import position_setpoint_error, stiffness_setpoint_error
from vsa_ros.control.supervision import Estimate, FingerState, Mode, Supervision, Timeouts
from vsa_ros.control.trajectory import DesiredState, MotionLimits, Plan, TrajectoryRequest
from vsa_ros.control.trajectory_runner import (
    TrajectoryRunner,
    TrajectoryState,
    TrajectoryStatus,
)
from vsa_ros.model.coupled import CoupledModel, Setpoint
from vsa_ros.model.errors import ModelError

__all__ = ['CommanderConfig', 'Commander', 'Mode', 'Event', 'Level', 'TrajectoryStatus',
           'TrajectoryState', 'FingerState', 'Estimate']

#: How much faster than the motion limit a motor target may move along a trajectory.
_TRAJECTORY_HEADROOM = 1.2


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


class Commander:
    """Turns per-joint (stiffness, position) requests into the description's motor targets.

    Time is passed in (`now_s`), so the logic is deterministic under test. With one joint
    its fields and messages are the single joint's (`stiffness_setpoint`, `motor_states`);
    with more they carry the joint's or finger's name (`index_pip/stiffness_setpoint`).
    The setpoints and the solve are here; the trajectories' lifecycle is a
    `TrajectoryRunner`'s, the fingers' sensors and modes a `Supervision`'s.
    """

    def __init__(self, hand: CoupledModel, config: CommanderConfig,
                 limits: MotionLimits = MotionLimits()) -> None:
        self.hand, self.config, self.limits = hand, config, limits
        self._words = Wording(hand.description.labelled)
        n = hand.size
        self.requested_stiffness = np.full(n, config.initial_stiffness_nm_per_rad)
        self.requested_position = np.full(n, config.initial_position_rad)
        self.setpoint: Setpoint | None = None
        self.output: np.ndarray = np.full(2 * n, math.nan)       # NaN: no motor state yet
        self.output_velocity: np.ndarray | None = None
        #: Counts what was asked of the joints (a setpoint or a trajectory that passed its
        #: first checks); `last_request` names the latest: what preempted an action goal.
        self.requests = 0
        self.last_request = ''
        self.runner = TrajectoryRunner(hand, limits, self._hold)
        self.supervision = Supervision(hand, Timeouts(
            config.joint_state_timeout_s, config.motor_state_timeout_s,
            config.tracking_error_limit_rad, config.tracking_timeout_s), self._words)
        self._joint_index = {name: i for i, name in enumerate(hand.joint_names)}
        self._topic = {name: {t: hand.description.joint_topic(name, t)
                              for t in ('stiffness_setpoint', 'position_setpoint')}
                       for name in hand.joint_names}
        #: What starting said: an initial setpoint clamped into reach, named (the node logs
        #: it); none is refused (a position that no stiffness holds raises).
        self.start_events = self._resolve()
        if self.setpoint is None:
            raise ModelError('initial_position_rad', config.initial_position_rad,
                             '; '.join(e.message for e in self.start_events))

    # -- what the parts hold -----------------------------------------------------------
    motor_names = property(lambda self: self.hand.cable_names)
    mode = property(lambda self: self.supervision.mode,
                    doc="The worst of the fingers' modes (the single joint's mode).")
    fingers = property(lambda self: self.supervision.fingers)
    lever_names = property(lambda self: self.supervision.lever_names)
    measured_motors = property(lambda self: self.supervision.measured_motors)
    angles = property(lambda self: self.supervision.angles)
    plan = property(lambda self: self.runner.plan)
    trajectory_id = property(lambda self: self.runner.trajectory_id,
                             doc='The id of the running (or last) trajectory.')
    last_trajectory_id = property(lambda self: self.runner.last_id,
                                  doc='The id given to the latest trajectory request.')
    planning = property(lambda self: self.runner.planning,
                        doc='Whether a trajectory is being planned (the joints hold).')
    status_updates = property(lambda self: self.runner.status_updates)

    def take_status_updates(self) -> list[TrajectoryStatus]:
        """The trajectory statuses since the last call (the node publishes them)."""
        return self.runner.take_status_updates()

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
                          f'{self._words.who(joint)}{error}; holding {held:.4g}'
                          f'{"" if stiffness else " rad"}')]
        events = self.runner.stop(TrajectoryState.PREEMPTED, f'cancelled by {topic}', now_s)
        self._asked(self._topic[joint][topic])
        (self.requested_stiffness if stiffness else self.requested_position)[i] = value
        return events + self._resolve()

    def _asked(self, what: str) -> None:
        self.requests += 1
        self.last_request = what

    def _hold(self, desired: DesiredState) -> list[Event]:
        """A trajectory stopped or ended: the joints' requests become where it had them."""
        self.requested_position = desired.position_rad.copy()
        self.requested_stiffness = desired.stiffness_nm_per_rad.copy()
        self.output_velocity = None
        return self._resolve()

    def _resolve(self) -> list[Event]:
        """Solve the whole description for the requests, clamping what cannot be met."""
        events, who = [], self._words.who
        limit = self.hand.limit_rad
        q = np.clip(self.requested_position, -limit, limit)
        for i in np.flatnonzero(q != self.requested_position):
            name = self.hand.joint_names[i]
            events.append(Event(Level.WARN, self._topic[name]['position_setpoint'],
                                float(self.requested_position[i]),
                                f'{who(name)}position_setpoint='
                                f'{self.requested_position[i]:.4g} rad beyond the joint range '
                                f'+-{limit[i]:.4g} rad: clamped to {q[i]:.4g}'))
        try:
            self.setpoint, clamps = self.hand.solve_within_reach(q, self.requested_stiffness)
        except ModelError as failure:
            return events + [Event(Level.ERROR, failure.field, failure.value,
                                   f'{failure}; holding the previous setpoint')]
        return events + [Event(Level.WARN, self._topic[c.joint]['stiffness_setpoint'],
                               c.requested_nm_per_rad,
                               f'{who(c.joint)}stiffness_setpoint='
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
        tid, rejected = self.runner.check(request, self.supervision.not_running())
        if rejected:
            return rejected, None
        events = self.runner.stop(TrajectoryState.PREEMPTED,
                                  f'preempted by {source} (trajectory {tid})', now_s)
        self._asked(f'{source} (trajectory {tid})')
        return events, self.runner.job(tid, request, self.desired(now_s), now_s)

    def finish_trajectory(self, trajectory_id: int, result: Plan | Exception, now_s: float
                          ) -> list[Event]:
        """The plan of `request_trajectory`'s job, or why there is none (`TrajectoryRunner
        .finish`)."""
        return self.runner.finish(trajectory_id, result, now_s,
                                  self.supervision.not_running())

    def stop_trajectory(self, state: TrajectoryState, reason: str, now_s: float
                        ) -> list[Event]:
        """Stop the running (or still planning) trajectory, the joints held where it had
        them now: an action goal cancelled or out of its path tolerance."""
        return self.runner.stop(state, reason, now_s)

    # -- measurements ------------------------------------------------------------------
    def on_motor_states(self, positions: dict[str, float], now_s: float) -> list[Event]:
        """Measured motor angles (any fingers' whole sets; a finger counts as seen when all
        its motors are in one message)."""
        return self.supervision.on_motor_states(positions, now_s, self.output)

    def on_joint_states(self, positions: dict[str, float], now_s: float
                        ) -> tuple[Estimate | None, list[Event]]:
        """Measured lever and joint angles: the estimate once every channel is known, and
        what was wrong (`Supervision.on_joint_states`)."""
        return self.supervision.on_joint_states(positions, now_s)

    def clear_faults(self) -> list[Event]:
        """Leave the tracking fault of every faulted finger."""
        return self.supervision.clear_faults()

    # -- control step --------------------------------------------------------------------
    def step(self, now_s: float, dt_s: float) -> tuple[np.ndarray | None, list[Event]]:
        """Advance by `dt_s`: the motor targets to publish (None until any motor is known;
        NaN for a finger whose motors are not)."""
        if np.isnan(self.output).all():
            return None, []
        events: list[Event] = []
        along = self.runner.motors(now_s, events)
        targets, velocity = (self.setpoint.motor_rad, None) if along is None else along
        said, aborts = self.supervision.step(now_s, self.output)
        events += said
        for reason in aborts:
            events += self.runner.cancel(TrajectoryState.ABORTED, reason, now_s)
        # Along a trajectory the plan's own speed (checked against motion's limit), with
        # headroom for its interpolation: a plan that starts while the motors are still on
        # their way to the setpoint (just after start-up) does not make them jump there.
        step = self.config.max_motor_speed_rad_s * dt_s if velocity is None else \
            _TRAJECTORY_HEADROOM * max(self.config.max_motor_speed_rad_s,
                                       self.limits.max_motor_speed_rad_s) * dt_s
        for finger in self.fingers:
            m = finger.motors
            if finger.mode is Mode.RUNNING and not np.isnan(self.output[m]).any():
                self.output[m] += np.clip(targets[m] - self.output[m], -step, step)
        self.output_velocity = velocity
        return self.output.copy(), events
