"""Friction in the static model: the band of the estimate and the two branches."""

import math

from joint_solve import solve_joint
import numpy as np
import pytest

from vsa_ros.model import (
    AntagonisticJoint,
    BUILT_LEVER,
    Friction,
    MechanismCurve,
    ModelError,
)
from vsa_ros.model.build import joint_model

CURVE = MechanismCurve.from_geometry(BUILT_LEVER)


def _joint(friction=Friction()):
    return AntagonisticJoint(CURVE, friction=friction)


def test_band_grows_with_the_cable_tensions():
    f = Friction(coulomb_nm=1e-3, tension_ratio=0.01)
    assert f.band_nm(0.02, 0.0, 0.0) == pytest.approx(1e-3)
    assert f.band_nm(0.02, 10.0, 5.0) == pytest.approx(1e-3 + 0.01 * 0.02 * 15.0)
    with pytest.raises(ModelError, match='coulomb_nm'):
        Friction(coulomb_nm=-1e-3)
    with pytest.raises(ModelError, match='tension_ratio'):
        Friction(tension_ratio=math.nan)


def test_estimate_carries_the_band():
    joint = _joint(Friction(coulomb_nm=2e-3, tension_ratio=0.005))
    sp = solve_joint(joint, 0.5, 0.0)
    deflections = np.array([sp.deflection_upper_m, sp.deflection_lower_m])
    psi = CURVE.lever_angle(deflections)
    _, _, band = joint_model(joint).estimate(psi, [0.0])
    expected = 2e-3 + 0.005 * joint.joint_radius_m * CURVE.tension(deflections).sum()
    assert float(band[0]) == pytest.approx(expected)
    assert float(joint_model(_joint()).estimate(psi, [0.0])[2][0]) == 0.0


def test_loading_and_unloading_branches_straddle_the_frictionless_rest():
    frictionless, rough = _joint(), _joint(Friction(coulomb_nm=5e-3))
    sp = solve_joint(frictionless, 0.5, 0.0)
    load = -0.02                                       # a mass pulling the link down
    q = frictionless.equilibrium(sp.motor_upper_rad, sp.motor_lower_rad, load)
    loading, unloading = rough.static_band(sp.motor_upper_rad, sp.motor_lower_rad, load)
    assert unloading < q < loading                     # loading stops short of q (above it)
    # The band is 2 * 5 mN*m wide in torque: at ~0.5 N*m/rad, about 20 mrad of angle.
    assert (loading - unloading) * 0.5 == pytest.approx(2 * 5e-3, rel=0.1)
    assert frictionless.static_band(sp.motor_upper_rad, sp.motor_lower_rad, load) == \
        pytest.approx((q, q), abs=1e-9)
