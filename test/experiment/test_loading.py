"""The S-curve a simulated load goes on along, and the hung mass's predicted torque."""

import math

import numpy as np
import pytest

from vsa_ros.experiment.loading import (
    predicted_hanging_torque,
    ramp_fraction,
    ramp_torque,
    ramp_torques,
    RATE_HZ,
)
from vsa_ros.experiment.protocol import hanging_mass_torque


def test_the_curve_starts_and_ends_at_rest():
    s = np.linspace(0.0, 1.0, 2001)
    f = ramp_fraction(s)
    assert f[0] == 0.0 and f[-1] == 1.0 and np.all(np.diff(f) >= 0.0)
    rate = np.gradient(f, s)
    accel = np.gradient(rate, s)
    assert abs(rate[0]) < 1e-5 and abs(rate[-1]) < 1e-5
    # No jolt at either end (a half cosine starts and ends at pi^2/2 = 4.9).
    assert abs(accel[1]) < 0.1 and abs(accel[-2]) < 0.1
    assert ramp_fraction(1.5) == 1.0 and ramp_fraction(-0.2) == 0.0


def test_the_staircase_ends_on_the_target_with_tiny_last_steps():
    torques = ramp_torques(0.0, 0.05, 1.0)
    assert torques.size == round(RATE_HZ) and torques[-1] == 0.05
    assert abs(torques[-1] - torques[-2]) < 1e-4 * 0.05
    assert ramp_torques(0.01, -0.02, 0.0) == pytest.approx([-0.02])
    assert ramp_torque(0.0, 2.0, 0.5, 1.0) == pytest.approx(1.0)
    assert ramp_torque(0.0, 2.0, 0.3, 0.0) == 2.0


def test_the_predicted_torque_is_the_masss_torque_where_the_link_rests():
    mass, arm, q0, k = 0.2, 0.04, math.radians(20.0), 0.8
    torque = predicted_hanging_torque(mass, arm, q0, 0.0, k)
    rest = q0 + torque / k
    assert torque == pytest.approx(hanging_mass_torque(mass, arm, rest), rel=1e-6)
    assert torque != pytest.approx(hanging_mass_torque(mass, arm, q0), rel=1e-3)
    assert predicted_hanging_torque(mass, arm, q0, 0.0, math.inf) == \
        hanging_mass_torque(mass, arm, q0)
