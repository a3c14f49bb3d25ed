"""Torque excitations the simulated plant applies itself, at its physics rate.

A 36 Hz resonance cannot be driven through a 100 Hz topic: for the dynamic experiments the
plant generates the torque (a sine or a step, from a start time for a duration) and, while
one runs, publishes its ground truth at every physics step. Requested as JSON on
`sim/excitation` (std_msgs/String), checked here. No ROS.
"""

from __future__ import annotations

import dataclasses
import json
import math

__all__ = ['Excitation', 'parse_excitation', 'ExcitationError']

KINDS = ('sine', 'step')
#: Ground truth stays at the physics rate this long after an excitation ends [s].
TAIL_S = 0.5


class ExcitationError(ValueError):
    """A request that is not a usable excitation; names the field and value."""

    def __init__(self, field: str, value: object, reason: str) -> None:
        self.field, self.value = field, value
        super().__init__(f'sim/excitation {field}={value!r}: {reason}')


@dataclasses.dataclass(frozen=True)
class Excitation:
    """A sine (amplitude_nm · sin 2πf(t − start)) or a step (amplitude_nm from start) on
    one joint ('': the single joint's)."""

    kind: str
    amplitude_nm: float
    duration_s: float
    frequency_hz: float = 0.0
    start_s: float = 0.0
    joint: str = ''

    def torque(self, t_s: float) -> float:
        """The torque at plant time `t_s` [N·m] (0 outside the excitation)."""
        age = t_s - self.start_s
        if age < 0.0 or age > self.duration_s:
            return 0.0
        if self.kind == 'step':
            return self.amplitude_nm
        return self.amplitude_nm * math.sin(2.0 * math.pi * self.frequency_hz * age)

    def active(self, t_s: float) -> bool:
        """Running or in its tail (ground truth at the physics rate)."""
        return self.start_s <= t_s <= self.start_s + self.duration_s + TAIL_S

    def finished(self, t_s: float) -> bool:
        return t_s > self.start_s + self.duration_s + TAIL_S


def parse_excitation(text: str, now_s: float, *, max_torque_nm: float = 1.0,
                     max_frequency_hz: float = 400.0,
                     joints: tuple[str, ...] | list[str] = ()) -> Excitation:
    """An excitation from its JSON request, starting at `now_s` + its optional `delay_s`,
    on its `joint` (one of `joints`; optional when there is one).

    Raises:
        ExcitationError: not JSON, unknown kind or joint, a number missing, not finite or
            out of range (|amplitude| ≤ max_torque_nm, 0 < frequency ≤ max, 0 < duration
            ≤ 600 s).
    """
    try:
        spec = json.loads(text)
    except ValueError as exc:
        raise ExcitationError('json', text[:60], f'not JSON ({exc})') from exc
    if not isinstance(spec, dict):
        raise ExcitationError('json', text[:60], 'must be an object')
    kind = spec.get('kind')
    if kind not in KINDS:
        raise ExcitationError('kind', kind, f'must be one of {list(KINDS)}')

    def number(name: str, low: float, high: float, default: float | None = None) -> float:
        value = spec.get(name, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                not math.isfinite(value):
            raise ExcitationError(name, value, 'must be a finite number')
        if not low <= value <= high:
            raise ExcitationError(name, value, f'must lie in [{low:g}, {high:g}]')
        return float(value)
    amplitude = number('amplitude_nm', -max_torque_nm, max_torque_nm)
    duration = number('duration_s', 1e-3, 600.0)
    frequency = number('frequency_hz', 1e-3, max_frequency_hz) if kind == 'sine' else 0.0
    delay = number('delay_s', 0.0, 60.0, 0.0)
    joint = spec.get('joint', joints[0] if len(joints) == 1 else '')
    if joints and joint not in joints:
        raise ExcitationError('joint', joint, f'must be one of {list(joints)}')
    return Excitation(kind, amplitude, duration, frequency, now_s + delay, joint)
