"""Drive units <-> SI at the gearhead output (encoder increments, rpm at the motor)."""

from __future__ import annotations

import dataclasses
import math

__all__ = ['AxisUnits']


@dataclasses.dataclass(frozen=True)
class AxisUnits:
    """One motor axis.

    Attributes:
        encoder_pulses: encoder pulses (lines) per motor turn; the drive counts 4 per pulse.
        gear_ratio: motor turns per output turn.
        zero_offset_inc: drive position [inc] of our 0 (cable just taut); applied here, the
            drive's own position is left unmodified.
    """

    encoder_pulses: int = 512
    gear_ratio: float = 150.0
    zero_offset_inc: int = 0

    @property
    def inc_per_rad(self) -> float:
        return 4 * self.encoder_pulses * self.gear_ratio / (2 * math.pi)

    def to_inc(self, angle_rad: float) -> int:
        return round(angle_rad * self.inc_per_rad) + self.zero_offset_inc

    def to_rad(self, position_inc: int) -> float:
        return (position_inc - self.zero_offset_inc) / self.inc_per_rad

    def rpm_from_rad_s(self, rate_rad_s: float) -> int:
        """Motor rpm for an output speed (profile velocities, accelerations per s)."""
        return max(1, round(rate_rad_s * 60 * self.gear_ratio / (2 * math.pi)))

    def rad_s_from_rpm(self, rpm: int) -> float:
        return rpm * 2 * math.pi / 60 / self.gear_ratio
