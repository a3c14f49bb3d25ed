"""Potentiometer channels: calibration, range checks, freeze, filtering (one channel of a
PotArrayFilter, as pot_sensor runs them); IIO source."""

import math

import numpy as np
import pytest

from vsa_ros.sensing import Calibration, IioChannel, PotArrayFilter, SensorReadError

CAL = Calibration(0.5, 0.0, 1.5, 1.0, min_v=0.05, max_v=4.95, min_rad=-0.05, max_rad=2.0)


def test_two_point_calibration():
    assert CAL.angle(0.5) == 0.0
    assert CAL.angle(1.0) == pytest.approx(0.5)


@pytest.mark.parametrize('kwargs, text', [
    ({'volts_b': 0.5}, 'volts_b'), ({'angle_b_rad': 0.0}, 'angle_b_rad'),
    ({'max_v': 0.0}, 'max_v'), ({'max_rad': -4.0}, 'max_rad')])
def test_bad_calibration(kwargs, text):
    base = dict(volts_a=0.5, angle_a_rad=0.0, volts_b=1.5, angle_b_rad=1.0)
    with pytest.raises(ValueError, match=text):
        Calibration(**{**base, **kwargs})


class OneChannel:
    """One channel of a PotArrayFilter: `update(volts, t)` -> (valid, q, qd, reason)."""

    def __init__(self, name, cal, **kwargs):
        self.filter = PotArrayFilter([name], [cal], **kwargs)

    def update(self, volts, t):
        r = self.filter.update(np.array([volts]), np.array([t]), t)
        return bool(r.valid[0]), float(r.position_rad[0]), float(r.velocity_rad_s[0]), \
            r.reasons[0]


def test_filter_converges_and_estimates_velocity():
    f = OneChannel('lever_upper', CAL, median_window=3, lowpass_cutoff_hz=50.0)
    for i in range(400):                          # ramp at 0.5 rad/s sampled at 200 Hz
        t = i / 200
        valid, q, qd, _ = f.update(0.6 + 0.5 * t, t)
    assert valid
    assert qd == pytest.approx(0.5, rel=0.02)
    assert q == pytest.approx(0.1 + 0.5 * 399 / 200, abs=0.02)


@pytest.mark.parametrize('volts, text', [(math.nan, 'not a number'), (0.0, 'wiring'),
                                         (5.0, 'wiring'), (3.0, 'rad outside')])
def test_bad_readings_invalidate_never_clamp(volts, text):
    f = OneChannel('lever_upper', CAL)
    f.update(1.0, 0.0)
    valid, q, _, reason = f.update(volts, 0.01)
    assert not valid and math.isnan(q) and text in reason
    assert 'lever_upper' in reason


def test_frozen_reading_is_reported():
    f = OneChannel('finger_joint', CAL, freeze_timeout_s=0.5)
    for i in range(40):
        valid, *_ = f.update(1.0, i * 0.01)
    assert valid                                    # unchanged for 0.39 s: still fine
    valid, _, _, reason = f.update(1.0, 0.7)
    assert not valid and 'frozen' in reason
    assert f.update(1.001, 0.71)[0]                 # a change clears it


def test_even_median_window_rejected():
    with pytest.raises(ValueError, match='median_window'):
        PotArrayFilter(['x'], [CAL], median_window=4)


def test_iio_channel_reads_sysfs_files(tmp_path):
    (tmp_path / 'in_voltage2_raw').write_text('2048\n')
    (tmp_path / 'in_voltage_scale').write_text('1.220703125\n')
    assert IioChannel(tmp_path, 2).read() == pytest.approx(2048 * 1.220703125e-3)
    (tmp_path / 'in_voltage2_raw').write_text('garbage')
    with pytest.raises(SensorReadError, match='in_voltage2_raw'):
        IioChannel(tmp_path, 2).read()
    with pytest.raises(SensorReadError, match='in_voltage_scale'):
        IioChannel(tmp_path / 'missing', 0)
