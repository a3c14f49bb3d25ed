"""Potentiometer channels: volts -> angle calibration, range checks, filtering, freeze watch.

A channel never turns a bad reading into a plausible angle: a reading outside the
calibrated voltage or angle range, a non-finite one, or one that has not changed for
longer than the freeze timeout makes the channel invalid (`ChannelReading.valid` False,
`reason` says why) until good readings return.
"""

from __future__ import annotations

from collections import deque
import dataclasses
import math
import statistics

__all__ = ['Calibration', 'ChannelReading', 'PotChannelFilter']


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


@dataclasses.dataclass(frozen=True)
class ChannelReading:
    """Filtered state of one channel; position/velocity are NaN when invalid."""

    position_rad: float
    velocity_rad_s: float
    valid: bool
    reason: str = ''


class PotChannelFilter:
    """Calibrate, check, median-filter, low-pass and differentiate one channel.

    Args:
        name: channel name, used in reasons.
        calibration: the channel's calibration.
        median_window: odd number of samples for the median (1 = off).
        lowpass_cutoff_hz: first-order low-pass cut-off (0 = off).
        freeze_timeout_s: a raw value unchanged for this long is a fault (0 = off).
    """

    def __init__(self, name: str, calibration: Calibration, *, median_window: int = 5,
                 lowpass_cutoff_hz: float = 20.0, freeze_timeout_s: float = 0.5) -> None:
        if median_window < 1 or median_window % 2 == 0:
            raise ValueError(f'median_window={median_window}: must be an odd number >= 1')
        self.name = name
        self.calibration = calibration
        self._window: deque[float] = deque(maxlen=median_window)
        self._cutoff_hz = lowpass_cutoff_hz
        self._freeze_timeout_s = freeze_timeout_s
        self._filtered: float | None = None
        self._velocity = 0.0
        self._last_time: float | None = None
        self._last_raw: float | None = None
        self._raw_changed_at: float | None = None

    def reset(self) -> None:
        self._window.clear()
        self._filtered, self._velocity, self._last_time = None, 0.0, None

    def update(self, volts: float, now_s: float) -> ChannelReading:
        """Feed one raw reading taken at `now_s` [s]; returns the channel's state."""
        cal = self.calibration
        if not math.isfinite(volts):
            return self._invalid(f'{self.name}: reading {volts!r} V is not a number')
        if volts != self._last_raw or self._raw_changed_at is None:
            self._last_raw, self._raw_changed_at = volts, now_s
        elif self._freeze_timeout_s > 0 and now_s - self._raw_changed_at > self._freeze_timeout_s:
            return self._invalid(f'{self.name}: reading frozen at {volts:.4f} V for '
                                 f'{now_s - self._raw_changed_at:.2f} s')
        if not cal.min_v <= volts <= cal.max_v:
            return self._invalid(f'{self.name}: {volts:.4f} V outside {cal.min_v} ... '
                                 f'{cal.max_v} V (wiring fault?)')
        angle = cal.angle(volts)
        if not cal.min_rad <= angle <= cal.max_rad:
            return self._invalid(f'{self.name}: {angle:.4f} rad outside {cal.min_rad:.4g} ... '
                                 f'{cal.max_rad:.4g} rad')
        self._window.append(angle)
        median = statistics.median(self._window)
        if self._filtered is None or self._last_time is None:
            self._filtered, self._velocity = median, 0.0
        else:
            dt = now_s - self._last_time
            if dt > 0:
                alpha = 1.0 if self._cutoff_hz <= 0 else \
                    1.0 - math.exp(-2 * math.pi * self._cutoff_hz * dt)
                previous = self._filtered
                self._filtered += alpha * (median - self._filtered)
                self._velocity += alpha * ((self._filtered - previous) / dt - self._velocity)
        self._last_time = now_s
        return ChannelReading(self._filtered, self._velocity, True)

    def _invalid(self, reason: str) -> ChannelReading:
        self.reset()
        return ChannelReading(math.nan, math.nan, False, reason)
