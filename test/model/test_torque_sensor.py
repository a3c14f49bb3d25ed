"""Lever angles -> external torque and stiffness (the one estimate: a joint is N = 1)."""

from joint_solve import solve_joint
import numpy as np
import pytest

from vsa_ros.model import ModelError
from vsa_ros.model.build import joint_model


def test_estimate_recovers_the_load(joint):
    sp = solve_joint(joint, 0.4, 0.1)
    load = 0.03
    q = joint.equilibrium(sp.motor_upper_rad, sp.motor_lower_rad, load)
    d = np.array(joint.cable_deflections(sp.motor_upper_rad, sp.motor_lower_rad, q))
    torque, stiffness, _ = joint_model(joint).estimate(joint.curve.lever_angle(d), [q])
    assert float(torque[0]) == pytest.approx(load, rel=1e-6)
    expected_k = joint.forces(sp.motor_upper_rad, sp.motor_lower_rad, q).stiffness_nm_per_rad
    assert float(stiffness[0, 0]) == pytest.approx(float(expected_k), rel=1e-6)


def test_bad_lever_angle_raises_naming_the_cable(joint):
    with pytest.raises(ModelError, match='motor_upper.lever_angle'):
        joint_model(joint).estimate([np.nan, 0.2], [0.0])
