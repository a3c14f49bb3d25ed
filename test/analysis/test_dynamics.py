"""Frequency response, second-order fit, step metrics, tracking error on known signals."""

import math

import numpy as np
import pytest

from vsa_ros.analysis.dynamics import (
    fit_second_order,
    frequency_point,
    step_metrics,
    tracking_error,
)

K, INERTIA, B = 1.0, 2.0e-5, 1.0e-3


def _model(f):
    w = 2 * np.pi * np.asarray(f)
    return 1.0 / (K - INERTIA * w ** 2 + 1j * B * w)


def test_frequency_point_reads_gain_and_phase_of_a_sine_pair():
    t = np.arange(0, 1.0, 0.001)
    h = _model(30.0)
    u = 0.01 * np.sin(2 * np.pi * 30 * t)
    y = 0.01 * abs(h) * np.sin(2 * np.pi * 30 * t + np.angle(h))
    assert frequency_point(t, u, y, 30.0) == pytest.approx(h, rel=1e-6)


def test_the_fit_recovers_k_i_and_b():
    f = np.array([10, 20, 30, 35, 40, 60, 90.0])
    fit = fit_second_order(f, _model(f))
    assert fit.stiffness_nm_per_rad == pytest.approx(K, rel=1e-9)
    assert fit.inertia_kg_m2 == pytest.approx(INERTIA, rel=1e-9)
    assert fit.natural_frequency_hz == pytest.approx(math.sqrt(K / INERTIA) / 2 / math.pi)
    assert fit.damping_ratio == pytest.approx(B / (2 * math.sqrt(K * INERTIA)))
    with pytest.raises(ValueError, match='at least 3'):
        fit_second_order(f[:2], _model(f[:2]))


def test_step_metrics_of_a_damped_oscillator():
    wn, zeta, final = 2 * math.pi * 35, 0.1, 0.02
    t = np.arange(-0.1, 1.0, 0.001)
    wd = wn * math.sqrt(1 - zeta ** 2)
    after = final * (1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(
        1 - zeta ** 2) * np.sin(wd * t)))
    q = np.where(t < 0, 0.0, after)
    m = step_metrics(t, q, 0.0, 0.02)
    overshoot = 100 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta ** 2))
    assert m.overshoot_pct == pytest.approx(overshoot, rel=0.02)
    assert m.stiffness_nm_per_rad == pytest.approx(1.0, rel=1e-3)
    assert m.settling_time_s == pytest.approx(4 / (zeta * wn), rel=0.15)


def test_tracking_error_interpolates_the_actual_signal():
    t = np.linspace(0, 1, 101)
    e = tracking_error(t, np.sin(t), t + 0.001, np.sin(t + 0.001) + 0.002, 0.2, 0.8)
    assert e.rms == pytest.approx(0.002, rel=0.05) and e.samples == 61
