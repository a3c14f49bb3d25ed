"""The L* objective on synthetic curves whose answer is known."""

import numpy as np
import pytest

from vsa_ros.model.lever import LeverSweep
from vsa_ros.model.objective import band_objective


def _sweep(deflection, tension):
    z = np.zeros_like(deflection)
    return LeverSweep(z, z, deflection, tension, np.gradient(tension, deflection))


def test_exact_quadratic_is_in_band_everywhere():
    d = np.linspace(0.0, 1.2, 1001)
    result = band_objective(_sweep(d, d ** 2 + d * 0.001))   # forward diff adds ~h
    assert result.objective == pytest.approx(1.2)
    assert (result.band_start, result.band_end) == (0.0, pytest.approx(1.2))


def test_linear_spring_is_in_band_only_near_its_crossing():
    d = np.linspace(0.0, 1.0, 1001)
    result = band_objective(_sweep(d, 1.0 * d))        # dT/dδ = 1 crosses 2δ at 0.5
    assert result.objective == pytest.approx(0.05, abs=0.002)
    assert result.band_start == pytest.approx(0.475, abs=0.002)


def test_nothing_in_band():
    d = np.linspace(0.0, 1.0, 101)
    result = band_objective(_sweep(d, 10 * d))
    assert result.objective == 0.0 and np.isnan(result.band_start)
