"""Per-finger supervision (the unit that holds or faults, since its joints share cables):
whether a finger's sensors are fresh and its motors follow their targets. No ROS; time is
passed in.

- A finger's motors are seen when all of them are in one motor_states message; its
  joint_states are as old as its oldest channel's (every lever, then every joint).
- Stale motor_states or joint_states (older than their timeout, judged at the previous
  step: `PreviousTick`): the finger **holds** until fresh data.
- A motor further than the limit from its target for longer than the timeout: the finger
  **faults** (its targets set to the measured angles, latched until `clear_faults`).
"""

from __future__ import annotations

import dataclasses
import enum
import math

import numpy as np

from vsa_ros.control.events import Event, Level, Wording
from vsa_ros.model.coupled import CoupledModel
from vsa_ros.model.errors import ModelError
from vsa_ros.pacing import PreviousTick

__all__ = ['Mode', 'FingerState', 'Estimate', 'Timeouts', 'Supervision']


class Mode(enum.Enum):
    WAITING = 'waiting for motor_states'
    RUNNING = 'running'
    HOLDING = 'holding: sensor data stale'
    FAULT = 'fault: a motor is not following'


#: The worst first: what a description's mode is when its fingers' differ.
_WORST_FIRST = (Mode.FAULT, Mode.HOLDING, Mode.WAITING, Mode.RUNNING)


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


@dataclasses.dataclass(frozen=True)
class Timeouts:
    """The sensor timeouts and the tracking limit (the commander's configuration's)."""

    joint_state_timeout_s: float
    motor_state_timeout_s: float
    tracking_error_limit_rad: float
    tracking_timeout_s: float


class Supervision:
    """The fingers of a description: their sensors' ages, measured angles and modes."""

    def __init__(self, model: CoupledModel, timeouts: Timeouts, wording: Wording) -> None:
        self.model, self.timeouts, self._words = model, timeouts, wording
        n = model.size
        self.lever_names = model.description.lever_names
        self.measured_motors = np.full(2 * n, math.nan)
        self._motor_index = {name: c for c, name in enumerate(model.cable_names)}
        self._channels = {name: i for i, name in enumerate((*self.lever_names,
                                                            *model.joint_names))}
        self.channel_time_s = np.full(len(self._channels), math.nan)  # when last valid
        self.angles: dict[str, float] = {}               # newest valid angle of each channel
        self.fingers: list[FingerState] = []
        for f, finger in enumerate(model.description.fingers):
            joints = np.flatnonzero(model.finger_of_joint == f)
            motors = np.flatnonzero(model.finger_of_joint[model.cable_joint] == f)
            self.fingers.append(FingerState(finger.name, joints, motors,
                                            np.concatenate([motors, 2 * n + joints])))
        self._ages = PreviousTick()

    @property
    def mode(self) -> Mode:
        """The worst of the fingers' modes (the single joint's mode)."""
        modes = {f.mode for f in self.fingers}
        return next(m for m in _WORST_FIRST if m in modes)

    def not_running(self) -> str:
        """Why the joints take no trajectory now ('' when every finger runs)."""
        waiting = [f'{f.name} ({f.mode.value})' for f in self.fingers
                   if f.mode is not Mode.RUNNING]
        return 'not running: ' + ', '.join(waiting) if waiting else ''

    def on_motor_states(self, positions: dict[str, float], now_s: float,
                        output: np.ndarray) -> list[Event]:
        """Measured motor angles; a finger seen for the first time starts its `output`
        (the motor targets, NaN until then) where its motors are: never a jerk."""
        events = []
        seen = np.zeros(len(self._motor_index), bool)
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
            if np.isnan(output[m]).any():
                output[m] = self.measured_motors[m]
                at = ', '.join(f'{v:.4f}' for v in output[m])
                events.append(Event(Level.OK, self._words.field(finger.name, 'motor_states'),
                                    tuple(output[m]), f'{self._words.who(finger.name)}'
                                    f'motors at {at} rad: starting from there'))
        return events

    def on_joint_states(self, positions: dict[str, float], now_s: float
                        ) -> tuple[Estimate | None, list[Event]]:
        """Measured lever and joint angles (any subset: a front end may publish each finger
        on its own): the estimate once every channel is known, and what was wrong. A
        non-finite angle is not used (nor estimated from); a sample whose levers are
        outside their travel is not used at all."""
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
            model = self.model
            try:
                estimate = Estimate(*model.estimate(
                    np.array([angles[n] for n in self.lever_names]),
                    np.array([angles[n] for n in model.joint_names])))
            except ModelError as exc:
                field = exc.field
                for cable, lever in zip(model.cable_names, self.lever_names, strict=True):
                    field = field.replace(f'{cable}.', f'{lever}.')
                return None, events + [Event(Level.WARN, f'joint_states.{field}', exc.value,
                                             f'joint_states rejected: {field}={exc.value!r}: '
                                             f'{exc.reason}')]
        self.angles = angles
        self.channel_time_s[[self._channels[name] for name in fresh]] = now_s
        return estimate, events

    def clear_faults(self) -> list[Event]:
        """Leave the tracking fault of every faulted finger (the operator has looked at
        the motors)."""
        events = []
        for finger in self.fingers:
            if finger.mode is Mode.FAULT:
                finger.mode, finger.tracking_since_s = Mode.RUNNING, None
                events.append(Event(Level.OK, self._words.field(finger.name, 'fault'),
                                    'cleared', f'{self._words.who(finger.name)}tracking '
                                    'fault cleared by request'))
        return events

    def step(self, now_s: float, output: np.ndarray) -> tuple[list[Event], list[str]]:
        """Each finger's mode now (a faulting finger's `output` set to its measured
        angles): what changed, and why a running trajectory must abort (if it must)."""
        judged_s = self._ages.judge(now_s)
        events, aborts = [], []
        for finger in self.fingers:
            said, abort = self._finger_step(finger, now_s, judged_s, output)
            events += said
            aborts += [abort] if abort else []
        return events, aborts

    def _joints_seen_s(self, finger: FingerState) -> float | None:
        """When the finger's oldest channel was last valid (None: one never was)."""
        times = self.channel_time_s[finger.channels]
        return None if np.isnan(times).any() else float(times.min())

    def _finger_step(self, finger: FingerState, now_s: float, judged_s: float,
                     output: np.ndarray) -> tuple[list[Event], str]:
        c, name = self.timeouts, finger.name
        who, field = self._words.who(name), self._words.field
        if finger.mode is Mode.WAITING:
            if self._joints_seen_s(finger) is None or finger.motor_time_s is None:
                return [], ''
            finger.mode = Mode.RUNNING
            return [Event(Level.OK, field(name, 'joint_states'), None,
                          f'{who}sensors up: running')], ''
        if finger.mode is Mode.FAULT:
            return [], ''
        stale = ''
        if finger.motor_time_s is None or \
                judged_s - finger.motor_time_s > c.motor_state_timeout_s:
            stale = 'motor_states'
        elif (seen := self._joints_seen_s(finger)) is None or \
                judged_s - seen > c.joint_state_timeout_s:
            stale = 'joint_states'
        if stale:
            if finger.mode is Mode.HOLDING and finger.stale == stale:
                return [], ''
            holding, finger.mode, finger.stale = finger.mode is Mode.HOLDING, Mode.HOLDING, stale
            message = f'{who}{stale} stale (no valid message for longer than its timeout): ' \
                'holding the motors where they are'
            # Still holding, for another topic now (the first came back): say which.
            return [Event(Level.ERROR, field(name, stale), None, message)], \
                '' if holding else message
        events = []
        if finger.mode is Mode.HOLDING:
            finger.mode, finger.stale = Mode.RUNNING, ''
            events.append(Event(Level.OK, field(name, 'sensors'), None,
                                f'{who}sensor data fresh again: resuming'))
        m = finger.motors
        error = np.abs(output[m] - self.measured_motors[m])
        if error.max() <= c.tracking_error_limit_rad:
            finger.tracking_since_s = None
            return events, ''
        if finger.tracking_since_s is None:
            finger.tracking_since_s = now_s
        if now_s - finger.tracking_since_s <= c.tracking_timeout_s:
            return events, ''
        finger.mode = Mode.FAULT
        worst = self.model.cable_names[m[int(np.argmax(error))]]
        message = f'{who}motor {worst} not following its target by more than ' \
            f'{c.tracking_error_limit_rad} rad for {c.tracking_timeout_s} s: holding ' \
            'at the measured angles until clear_faults'
        output[m] = self.measured_motors[m]
        return events + [Event(Level.ERROR, field(name, 'motor_states'), worst, message)], \
            message
