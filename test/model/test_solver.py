"""The setpoint inverse of the single joint (the one solve with N = 1): round trips,
the closed form it starts from, every infeasible case, both edges of the band."""

import math

from joint_solve import joint_band, solve_joint
import numpy as np
import pytest

from vsa_ros.model import AntagonisticJoint, InfeasibleRequest, LinkParams
from vsa_ros.model.build import joint_model
from vsa_ros.model.solver import band, ideal_balance


def _check_round_trip(joint, setpoint, k, q0, tau=0.0):
    f = joint.forces(setpoint.motor_upper_rad, setpoint.motor_lower_rad, q0)
    assert float(f.cable_torque_nm + f.gravity_torque_nm + tau) == pytest.approx(0.0, abs=1e-10)
    assert float(f.stiffness_nm_per_rad) == pytest.approx(k, rel=1e-9)
    assert joint.equilibrium(setpoint.motor_upper_rad, setpoint.motor_lower_rad, tau) == \
        pytest.approx(q0, abs=1e-9)


@pytest.mark.parametrize('q0', [-1.2, -0.35, 0.0, 0.2, 0.9, 1.3])
def test_lever_round_trip_across_the_reachable_range(joint, q0):
    span = joint_band(joint, q0)
    for k in np.geomspace(span.minimum_nm_per_rad * 1.001, span.maximum_nm_per_rad * 0.999, 9):
        _check_round_trip(joint, solve_joint(joint, float(k), q0), float(k), q0)


@pytest.mark.parametrize('q0', [-1.2, 0.0, 0.9])
def test_both_edges_of_the_band_solve_exactly(joint, q0):
    span = joint_band(joint, q0)
    for k in (span.minimum_nm_per_rad, span.maximum_nm_per_rad):
        _check_round_trip(joint, solve_joint(joint, k, q0), k, q0)
    low = solve_joint(joint, span.minimum_nm_per_rad, q0)     # the unloaded cable just taut
    assert min(low.deflection_upper_m, low.deflection_lower_m) == pytest.approx(0.0, abs=1e-9)


def test_round_trip_with_a_known_external_torque(joint):
    sp = solve_joint(joint, 0.5, 0.1, external_torque_nm=0.05)
    _check_round_trip(joint, sp, 0.5, 0.1, tau=0.05)


def test_ideal_closed_form_is_thesis_eq4(curve):
    """The solve's start: the ideal cables T = K δ², stiffness 2K(x_R − x_L) r_j² and the
    equilibrium (x_L + x_R)/2 (DESIGN §3)."""
    joint = AntagonisticJoint(curve, link=LinkParams(mass_kg=0.0))
    k_coef, r = curve.ideal_coefficient_n_per_m2, joint.joint_radius_m
    d_u, d_l = ideal_balance(curve, 0.0, 0.3 / r ** 2)          # no weight: D = 0
    (phi_u,), (phi_l,) = joint.motor_angles(np.array([d_u]), np.array([d_l]), 0.2)
    x_r = joint.motor_radius_m * phi_u                          # DESIGN §3 mapping
    x_l = -joint.motor_radius_m * phi_l
    assert 2 * k_coef * (x_r - x_l) * r ** 2 == pytest.approx(0.3, rel=1e-12)
    assert (x_l + x_r) / 2 == pytest.approx(r * 0.2, rel=1e-12)


def test_ideal_and_lever_solutions_are_close_in_the_band(joint):
    real = solve_joint(joint, 0.3, 0.0)
    weight = joint.link.mass_kg * joint.link.gravity_m_per_s2 * joint.link.com_m
    ideal_u, _ = ideal_balance(joint.curve, weight / joint.joint_radius_m,
                               0.3 / joint.joint_radius_m ** 2)
    assert real.deflection_upper_m == pytest.approx(ideal_u, rel=0.15)


def test_reachable_range_at_zero(joint):
    span = joint_band(joint, 0.0)
    assert 0.0 < span.minimum_nm_per_rad < 0.1 < 1.0 < span.maximum_nm_per_rad


@pytest.mark.parametrize('k, q0, field, text', [
    (float('nan'), 0.0, 'stiffness', 'finite'),
    (float('inf'), 0.0, 'stiffness', 'finite'),
    (-0.2, 0.0, 'stiffness', '> 0'),
    (0.0, 0.0, 'stiffness', '> 0'),
    (50.0, 0.0, 'stiffness', 'reachable'),
    (0.001, 0.0, 'stiffness', 'reachable'),
    (0.3, float('nan'), 'position', 'finite'),
    (0.3, 1.5, 'position', 'joint range'),
    (0.3, -math.inf, 'position', 'finite'),
])
def test_infeasible_requests_name_field_and_value(joint, k, q0, field, text):
    with pytest.raises(InfeasibleRequest, match=text) as info:
        solve_joint(joint, k, q0)
    assert info.value.field == f'finger_joint.{field}' and info.value.what == field


@pytest.mark.parametrize('k, slack', [(50.0, False), (0.001, True)])
def test_ideal_infeasible(joint, k, slack):
    """The ideal model refuses what the lever curve refuses: too low a stiffness slackens a
    cable (δ < 0), too high a one passes the lever's limit."""
    weight = joint.link.mass_kg * joint.link.gravity_m_per_s2 * joint.link.com_m
    d_u, d_l = ideal_balance(joint.curve, weight / joint.joint_radius_m,
                             k / joint.joint_radius_m ** 2)
    assert (min(d_u, d_l) <= 0.0) if slack else (max(d_u, d_l) > joint.max_deflection_m)
    with pytest.raises(InfeasibleRequest, match='reachable'):
        solve_joint(joint, k, 0.0)


def test_torque_beyond_one_cable_is_infeasible(joint):
    with pytest.raises(InfeasibleRequest, match='cable tension') as info:
        joint_band(joint, 0.0, external_torque_nm=5.0)
    assert info.value.what == 'position'
    assert band(joint.curve, joint.max_deflection_m, 5.0 / joint.joint_radius_m) is None


def test_linear_range_ends_where_a_cable_goes_slack(joint):
    sp = solve_joint(joint, 0.3, 0.0)
    (low,), (high,) = joint_model(joint).linear_range(sp.setpoint)
    assert low < 0.0 < high
    f = joint.forces(sp.motor_upper_rad, sp.motor_lower_rad, np.array([high, low]))
    # at each end one cable is just slack or one lever is at its limit
    at_end = np.isclose(f.deflection_upper_m, 0.0, atol=1e-12) | np.isclose(
        f.deflection_lower_m, 0.0, atol=1e-12) | np.isclose(
        np.maximum(f.deflection_upper_m, f.deflection_lower_m), joint.max_deflection_m)
    assert np.all(at_end)
