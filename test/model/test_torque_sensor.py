"""Lever angles -> external torque and stiffness."""

from joint_solve import solve_joint
import numpy as np
import pytest

from vsa_ros.model import estimate_joint, ModelError


def test_estimate_recovers_the_load(joint):
    sp = solve_joint(joint, 0.4, 0.1)
    load = 0.03
    q = joint.equilibrium(sp.motor_upper_rad, sp.motor_lower_rad, load)
    d_u, d_l = joint.cable_deflections(sp.motor_upper_rad, sp.motor_lower_rad, q)
    est = estimate_joint(joint, joint.curve.lever_angle(d_u), joint.curve.lever_angle(d_l), q)
    assert float(est.external_torque_nm) == pytest.approx(load, rel=1e-6)
    expected_k = joint.forces(sp.motor_upper_rad, sp.motor_lower_rad, q).stiffness_nm_per_rad
    assert float(est.stiffness_nm_per_rad) == pytest.approx(float(expected_k), rel=1e-6)


def test_estimate_is_vectorised(joint):
    angles = np.linspace(0.1, 0.8, 5)
    est = estimate_joint(joint, angles, angles[::-1], np.zeros(5))
    assert est.external_torque_nm.shape == (5,)


def test_bad_lever_angle_raises(joint):
    with pytest.raises(ModelError, match='lever_angle'):
        estimate_joint(joint, np.nan, 0.2, 0.0)
