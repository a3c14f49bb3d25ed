"""A potentiometer channel's two-point volts -> angle calibration and its plausible
bands (`sensing.pot_array` checks and filters the channels with it)."""

from __future__ import annotations

import dataclasses
import math

__all__ = ['Calibration']


@dataclasses.dataclass(frozen=True)
class Calibration:
    """Two-point linear calibration with limits.

    Attributes:
        volts_a, angle_a_rad: a reading and the angle it was taken at.
        volts_b, angle_b_rad: a second one (volts_b != volts_a).
        min_v, max_v: readings outside this band are faults (rails: open or shorted wiper).
        min_rad, max_rad: angles outside this band are faults (beyond the mechanism).
    """

    volts_a: float
    angle_a_rad: float
    volts_b: float
    angle_b_rad: float
    min_v: float = 0.05
    max_v: float = 4.95
    min_rad: float = -math.pi
    max_rad: float = math.pi

    def __post_init__(self) -> None:
        if self.volts_a == self.volts_b:
            raise ValueError(f'volts_b={self.volts_b}: must differ from volts_a')
        if self.angle_a_rad == self.angle_b_rad:
            raise ValueError(f'angle_b_rad={self.angle_b_rad}: must differ from angle_a_rad')
        if not self.min_v < self.max_v:
            raise ValueError(f'max_v={self.max_v}: must be above min_v={self.min_v}')
        if not self.min_rad < self.max_rad:
            raise ValueError(f'max_rad={self.max_rad}: must be above min_rad={self.min_rad}')

    @property
    def rad_per_volt(self) -> float:
        return (self.angle_b_rad - self.angle_a_rad) / (self.volts_b - self.volts_a)

    def angle(self, volts: float) -> float:
        """Angle [rad] of a reading (no range check)."""
        return self.angle_a_rad + (volts - self.volts_a) * self.rad_per_volt
