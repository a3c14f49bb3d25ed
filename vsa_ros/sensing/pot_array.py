"""Potentiometer channels, all at once: calibration, checks, filters (pot_sensor's).

The hand has 27 pots (every joint and both levers of each), the single joint 3. Each call of
`PotArrayFilter.update` takes the newest raw reading of every channel with the time it was
taken; a channel whose reading is newer than the last one fed is calibrated, checked,
median-filtered, low-passed and differentiated, all channels in one pass. A channel never
turns a bad reading into a plausible angle: a non-finite reading, one unchanged for longer
than the freeze timeout, one outside the calibrated voltage or angle range, no reading yet,
or none for longer than the sample timeout makes it invalid (NaN, with the reason) until
good readings return.
"""

from __future__ import annotations

from collections.abc import Sequence
import dataclasses
import re

import numpy as np

from vsa_ros.sensing.potentiometer import Calibration

__all__ = ['PotArrayFilter', 'PotArrayReading', 'reason_kind']

_NUMBER = re.compile(r'[-+]?(\d+\.?\d*|\.\d+)(e[-+]?\d+)?|\bnan\b|\binf\b')


def reason_kind(reason: str) -> str:
    """A reason without its figures: what a log keys on, so that 'no sample for 0.31 s'
    and '... 0.32 s' are one event, not one line per tick."""
    return _NUMBER.sub('#', reason)


@dataclasses.dataclass(frozen=True)
class PotArrayReading:
    """State of every channel; position and velocity are NaN where a channel is invalid.

    Attributes:
        reasons: why each channel is invalid ('' where it is valid).
    """

    position_rad: np.ndarray
    velocity_rad_s: np.ndarray
    reasons: tuple[str, ...]

    @property
    def valid(self) -> np.ndarray:
        return np.array([not r for r in self.reasons], bool)


class PotArrayFilter:
    """Calibrate, check, median-filter, low-pass and differentiate N channels.

    Args:
        names: channel names, used in reasons.
        calibrations: one per name.
        median_window: odd number of samples for the median (1 = off).
        lowpass_cutoff_hz: first-order low-pass cut-off (0 = off).
        freeze_timeout_s: a raw value unchanged for this long is a fault (0 = off).
        sample_timeout_s: no reading for this long is a fault.
    """

    def __init__(self, names: Sequence[str], calibrations: Sequence[Calibration], *,
                 median_window: int = 5, lowpass_cutoff_hz: float = 20.0,
                 freeze_timeout_s: float = 0.5, sample_timeout_s: float = 0.2) -> None:
        if len(names) != len(calibrations):
            raise ValueError(f'{len(names)} names but {len(calibrations)} calibrations')
        if median_window < 1 or median_window % 2 == 0:
            raise ValueError(f'median_window={median_window}: must be an odd number >= 1')
        self.names = tuple(names)
        n = len(names)

        def field(name: str) -> np.ndarray:
            return np.array([getattr(c, name) for c in calibrations], float)
        self._volts_a, self._angle_a = field('volts_a'), field('angle_a_rad')
        self._rad_per_volt = np.array([c.rad_per_volt for c in calibrations], float)
        self._min_v, self._max_v = field('min_v'), field('max_v')
        self._min_rad, self._max_rad = field('min_rad'), field('max_rad')
        self._cutoff_hz = lowpass_cutoff_hz
        self._freeze_timeout_s = freeze_timeout_s
        self._sample_timeout_s = sample_timeout_s
        self._window = np.full((n, median_window), np.nan)
        self._slot = np.zeros(n, int)
        self._filtered = np.full(n, np.nan)
        self._velocity = np.full(n, np.nan)
        self._fed_at = np.full(n, -np.inf)           # time of the last reading fed
        self._last_time = np.full(n, np.nan)         # ... of the last valid one
        self._last_raw = np.full(n, np.nan)
        self._raw_changed_at = np.full(n, np.nan)
        self._reasons = np.array([f'{name}: no reading yet' for name in names], object)

    def update(self, volts: np.ndarray, sampled_at_s: np.ndarray, now_s: float
               ) -> PotArrayReading:
        """Feed the newest reading of every channel [V] and when it was taken [s] (NaN:
        never); returns every channel's state at `now_s` [s]."""
        volts = np.asarray(volts, float)
        sampled_at_s = np.asarray(sampled_at_s, float)
        with np.errstate(invalid='ignore'):
            new = sampled_at_s > self._fed_at             # NaN (never) compares False
            if new.any():
                self._feed(new, volts, sampled_at_s)
            age = now_s - sampled_at_s
            silent = ~(age <= self._sample_timeout_s)      # never heard, or too long ago
        reasons = self._reasons.copy()
        if silent.any():
            for i in np.flatnonzero(silent):
                reasons[i] = f'{self.names[i]}: no reading yet' if np.isnan(age[i]) else \
                    f'{self.names[i]}: no sample for {age[i]:.2f} s'
            self._reset(silent)
        bad = silent | (self._reasons != '')
        return PotArrayReading(np.where(bad, np.nan, self._filtered),
                               np.where(bad, np.nan, self._velocity), tuple(reasons.tolist()))

    def _feed(self, new: np.ndarray, volts: np.ndarray, t: np.ndarray) -> None:
        """Every array full length; `new` marks the channels with a reading to take."""
        self._fed_at = np.where(new, t, self._fed_at)
        finite = new & np.isfinite(volts)
        changed = finite & ((volts != self._last_raw) | np.isnan(self._raw_changed_at))
        self._last_raw = np.where(changed, volts, self._last_raw)
        self._raw_changed_at = np.where(changed, t, self._raw_changed_at)
        frozen = finite & ~changed & (self._freeze_timeout_s > 0) & \
            (t - self._raw_changed_at > self._freeze_timeout_s)
        angle = self._angle_a + (volts - self._volts_a) * self._rad_per_volt
        with np.errstate(invalid='ignore'):
            in_range = (volts >= self._min_v) & (volts <= self._max_v) & \
                (angle >= self._min_rad) & (angle <= self._max_rad)
        good = finite & ~frozen & in_range
        bad = new & ~good
        if bad.any():
            for i in np.flatnonzero(bad):
                self._reasons[i] = self._why(int(i), volts[i], angle[i], t[i], bool(frozen[i]))
            self._reset(bad)
        if good.any():
            self._advance(good, angle, t)

    def _why(self, i: int, volts: float, angle: float, t: float, frozen: bool) -> str:
        name = self.names[i]
        if not np.isfinite(volts):
            return f'{name}: reading {float(volts)!r} V is not a number'
        if frozen:
            return (f'{name}: reading frozen at {volts:.4f} V for '
                    f'{t - self._raw_changed_at[i]:.2f} s')
        if not self._min_v[i] <= volts <= self._max_v[i]:
            return (f'{name}: {volts:.4f} V outside {self._min_v[i]:g} ... {self._max_v[i]:g} V '
                    '(wiring fault?)')
        return (f'{name}: {angle:.4f} rad outside {self._min_rad[i]:.4g} ... '
                f'{self._max_rad[i]:.4g} rad')

    def _advance(self, good: np.ndarray, angle: np.ndarray, t: np.ndarray) -> None:
        """Median, low-pass and derivative of the `good` channels' new angles [rad]."""
        rows = np.flatnonzero(good)
        self._window[rows, self._slot[rows]] = angle[rows]
        self._slot[rows] = (self._slot[rows] + 1) % self._window.shape[1]
        median = _median_of_filled(self._window)
        first = np.isnan(self._filtered)
        dt = np.where(first, 0.0, t - self._last_time)
        alpha = np.ones_like(dt) if self._cutoff_hz <= 0 else \
            1.0 - np.exp(-2 * np.pi * self._cutoff_hz * dt)
        previous = np.where(first, median, self._filtered)
        filtered = np.where(first, median, previous + alpha * (median - previous))
        moved = dt > 0
        rate = (filtered - previous) / np.where(moved, dt, 1.0)
        velocity = np.where(first, 0.0, np.where(
            moved, self._velocity + alpha * (rate - self._velocity), self._velocity))
        self._filtered = np.where(good, filtered, self._filtered)
        self._velocity = np.where(good, velocity, self._velocity)
        self._last_time = np.where(good, t, self._last_time)
        self._reasons[good] = ''

    def _reset(self, channels: np.ndarray) -> None:
        """Forget the filter state of the channels marked True."""
        self._window[channels] = np.nan
        self._slot[channels] = 0
        self._filtered[channels] = np.nan
        self._velocity[channels] = np.nan
        self._last_time[channels] = np.nan


def _median_of_filled(window: np.ndarray) -> np.ndarray:
    """Median of each row's non-NaN entries (NaN for an empty row): np.sort puts NaN last,
    so the k filled values lead. (np.nanmedian takes masked arrays: ten times slower
    for the hand's 27 rows of 5.)"""
    ordered = np.sort(window, axis=1)
    count = np.maximum(np.count_nonzero(~np.isnan(window), axis=1), 1)
    rows = np.arange(window.shape[0])
    return 0.5 * (ordered[rows, (count - 1) // 2] + ordered[rows, count // 2])
