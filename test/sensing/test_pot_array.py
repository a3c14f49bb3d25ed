"""PotArrayFilter: the single channel's rules for many channels at once, against a plain
one-channel reference written here."""

from collections import deque
import dataclasses
import math
import statistics

import numpy as np
import pytest

from vsa_ros.sensing.pot_array import PotArrayFilter
from vsa_ros.sensing.potentiometer import Calibration

CAL = Calibration(2.5, 0.0, 3.5, 1.0, min_v=0.05, max_v=4.95, min_rad=-1.5, max_rad=1.5)


@dataclasses.dataclass(frozen=True)
class Reading:
    position_rad: float
    velocity_rad_s: float
    valid: bool
    reason: str = ''


class ReferenceChannel:
    """The rules for one channel, written plainly: the oracle PotArrayFilter must match.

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

    def update(self, volts: float, now_s: float) -> Reading:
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
        return Reading(self._filtered, self._velocity, True)

    def _invalid(self, reason: str) -> Reading:
        self.reset()
        return Reading(math.nan, math.nan, False, reason)


def _array(n=3, **kwargs):
    return PotArrayFilter([f'ch{i}' for i in range(n)], [CAL] * n, **kwargs)


def test_matches_the_single_channel_filter_sample_for_sample():
    rng = np.random.default_rng(3)
    n, options = 4, dict(median_window=5, lowpass_cutoff_hz=15.0, freeze_timeout_s=0.0)
    array = _array(n, sample_timeout_s=10.0, **options)
    singles = [ReferenceChannel(f'ch{i}', CAL, **options) for i in range(n)]
    t = np.zeros(n)
    for step in range(300):
        t = t + rng.uniform(0.005, 0.015, n)       # channels sampled at their own times
        volts = 2.5 + 0.8 * np.sin(t * (1 + np.arange(n))) + rng.normal(0, 0.01, n)
        if step == 150:
            volts[2] = 6.0                         # one bad reading resets channel 2
        got = array.update(volts, t, float(t.max()))
        want = [f.update(v, s) for f, v, s in zip(singles, volts, t, strict=True)]
        np.testing.assert_allclose(got.position_rad, [w.position_rad for w in want],
                                   rtol=0, atol=1e-12, equal_nan=True)
        np.testing.assert_allclose(got.velocity_rad_s, [w.velocity_rad_s for w in want],
                                   rtol=0, atol=1e-9, equal_nan=True)
        assert list(got.valid) == [w.valid for w in want]


def test_a_reading_not_newer_than_the_last_is_not_fed_twice():
    array = _array(1, median_window=1, lowpass_cutoff_hz=0.0)
    array.update([2.6], [0.0], 0.0)
    got = array.update([2.7], [0.0], 0.01)                 # same sample time: old news
    assert got.position_rad[0] == pytest.approx(0.1)
    got = array.update([2.7], [0.01], 0.01)
    assert got.position_rad[0] == pytest.approx(0.2)
    assert got.velocity_rad_s[0] == pytest.approx(10.0)


@pytest.mark.parametrize('volts, reason', [
    (math.nan, 'ch1: reading nan V is not a number'),
    (math.inf, 'ch1: reading inf V is not a number'),
    (4.99, 'ch1: 4.9900 V outside 0.05 ... 4.95 V (wiring fault?)'),
    (4.2, 'ch1: 1.7000 rad outside -1.5 ... 1.5 rad'),
])
def test_a_bad_reading_makes_only_its_channel_invalid_and_says_why(volts, reason):
    array = _array(3)
    got = array.update([2.5, volts, 2.6], [0.0, 0.0, 0.0], 0.0)
    assert got.reasons == ('', reason, '')
    assert math.isnan(got.position_rad[1]) and math.isnan(got.velocity_rad_s[1])
    assert got.position_rad[2] == pytest.approx(0.1)
    got = array.update([2.5, 2.7, 2.6], [0.01, 0.01, 0.01], 0.01)
    assert got.valid.all() and got.position_rad[1] == pytest.approx(0.2)  # filter restarted


def test_silent_unheard_and_frozen_channels_are_invalid():
    array = _array(3, freeze_timeout_s=0.1, sample_timeout_s=0.05)
    got = array.update([2.5, 2.5, math.nan], [0.0, 0.0, math.nan], 0.0)
    assert got.reasons[2] == 'ch2: no reading yet'
    for k in range(1, 21):
        t = 0.01 * k
        got = array.update([2.5 + 0.001 * k, 2.5, 2.5], [t, min(t, 0.03), t], t)
    assert got.reasons[0] == ''
    assert got.reasons[1] == 'ch1: no sample for 0.17 s'
    assert got.reasons[2].startswith('ch2: reading frozen at 2.5000 V for')
    assert np.isnan(got.position_rad[1:]).all()


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match='median_window=4'):
        _array(2, median_window=4)
    with pytest.raises(ValueError, match='2 names but 1 calibrations'):
        PotArrayFilter(['a', 'b'], [CAL])
