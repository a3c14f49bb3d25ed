"""The coupled hand model: one joint is the single joint; the coupled solve holds every
joint with the requested diagonal stiffness; K is the derivative of the forward torque."""

import math

import numpy as np
import pytest

from vsa_ros.description.description import description_from_mapping
from vsa_ros.model.build import build_model
from vsa_ros.model.coupled import JointInfeasible
from vsa_ros.model.errors import ModelError
from vsa_ros.model.params import joint_from_yaml
from vsa_ros.paths import config_file

Q = np.tile([0.2, 0.4, 0.3], 3)
K = np.tile([0.6, 0.3, 0.2], 3)


def one_joint_hand():
    """The single joint of config/mechanism.yaml as a hand of one finger of one joint."""
    single = joint_from_yaml()
    link = single.link
    return build_model(description_from_mapping({
        'routing': 'none', 'routings': {'none': {}},
        'mechanisms': {'m': str(config_file('mechanism.yaml'))},
        'fingers': {'f': {'joints': [{
            'name': 'j', 'length_m': 0.05, 'mass_kg': link.mass_kg, 'com_m': link.com_m,
            'radius_m': single.joint_radius_m, 'limit_rad': single.joint_limit_rad,
            'mechanism': 'm'}]}}}), link.gravity_m_per_s2), single


@pytest.mark.parametrize('k, q, tau', [(0.3, 0.2, 0.0), (0.05, -0.6, 0.0), (1.2, 1.0, 0.01),
                                       (0.3, 0.0, -0.02)])
def test_one_joint_is_the_single_joint_to_1e9(k, q, tau):
    """A one-joint description holds the single joint's model where it was asked to: its
    motors, in the single joint's own forward model, balance the load at q with stiffness
    k (to 1e-9), and it comes to rest there."""
    hand, single = one_joint_hand()
    assert np.allclose(hand.routing, [[single.joint_radius_m], [-single.joint_radius_m]])
    got = hand.solve([q], [k], [tau])
    f = single.forces(*got.motor_rad, q)
    assert float(f.cable_torque_nm + f.gravity_torque_nm + tau) == pytest.approx(0, abs=1e-10)
    assert float(f.stiffness_nm_per_rad) == pytest.approx(k, rel=1e-9)
    assert single.equilibrium(*got.motor_rad, tau) == pytest.approx(q, abs=1e-9)
    assert got.stiffness_matrix_nm_per_rad[0, 0] == pytest.approx(k, rel=1e-9)


def test_one_joint_refuses_what_the_single_joint_refuses():
    hand, single = one_joint_hand()
    with pytest.raises(JointInfeasible) as caught:
        hand.solve([0.2], [50.0])
    assert caught.value.joint == 'f_j' and caught.value.field == 'f_j.stiffness'
    assert 'outside the reachable' in str(caught.value)
    low, high = caught.value.reachable
    assert high < 50.0 and single.forces(*hand.solve([0.2], [high]).motor_rad, 0.2) \
        .stiffness_nm_per_rad == pytest.approx(high, rel=1e-9)


@pytest.mark.parametrize('routing', ['serial', 'through_axis'])
def test_coupled_solve_holds_every_joint_with_its_stiffness(request, routing):
    hand = request.getfixturevalue('serial_hand' if routing == 'serial' else 'axis_hand')
    tau = np.linspace(-0.01, 0.01, 9)
    solved = hand.solve(Q, K, tau)
    forces = hand.forces(solved.motor_rad, Q)
    assert np.abs(forces.cable_torque_nm + forces.gravity_torque_nm + tau).max() < 1e-10
    assert np.allclose(np.diag(forces.stiffness_nm_per_rad), K, rtol=1e-9)
    assert np.all(solved.deflection_m > 0)
    assert np.all(solved.deflection_m <= hand.max_deflection_m)


def test_stiffness_matrix_is_the_derivative_of_the_torque(serial_hand):
    solved = serial_hand.solve(Q, K)
    eps = 1e-6
    numeric = np.zeros((9, 9))
    for i in range(9):
        step = np.zeros(9)
        step[i] = eps
        up, down = (serial_hand.forces(solved.motor_rad, Q + s) for s in (step, -step))
        numeric[:, i] = -((up.cable_torque_nm + up.gravity_torque_nm)
                          - (down.cable_torque_nm + down.gravity_torque_nm)) / (2 * eps)
    assert np.abs(numeric - solved.stiffness_matrix_nm_per_rad).max() < 1e-7
    assert np.allclose(solved.stiffness_matrix_nm_per_rad,
                       solved.stiffness_matrix_nm_per_rad.T)


def test_serial_routing_couples_as_the_idlers_say(serial_hand):
    solved = serial_hand.solve(Q, K)
    _, slope = serial_hand.tensions(solved.deflection_m)
    gravity = serial_hand.chain.stiffness(Q)
    # index_dip's cables cross index_pip on 8 mm idlers, each on its own side.
    pip, dip = 1, 2
    r_dip = serial_hand.joints[dip].joint_radius_m
    want = 0.008 * r_dip * (slope[2 * dip] + slope[2 * dip + 1]) + gravity[pip, dip]
    assert solved.stiffness_matrix_nm_per_rad[pip, dip] == pytest.approx(want, rel=1e-12)
    assert solved.off_diagonal_nm_per_rad[pip, dip] > 0.05     # a real coupling
    assert np.all(solved.off_diagonal_nm_per_rad[:3, 3:] == 0)  # fingers do not couple


def test_through_axis_routing_leaves_only_the_chains_gravity(axis_hand):
    solved = axis_hand.solve(Q, K)
    gravity = axis_hand.chain.stiffness(Q)
    off = solved.off_diagonal_nm_per_rad
    assert np.allclose(off, gravity - np.diag(np.diag(gravity)), atol=1e-15)
    assert np.abs(off).max() < 0.01


def test_distal_cables_raise_the_least_proximal_stiffness(serial_hand, axis_hand):
    k = K.copy()
    k[0] = 0.2
    axis_hand.solve(Q, k)                    # reachable when the cables pass the axis
    with pytest.raises(JointInfeasible) as caught:
        serial_hand.solve(Q, k)
    assert caught.value.joint == 'index_mcp'
    assert 'from the distal cables crossing it' in caught.value.reason


@pytest.mark.parametrize('joint, field, value, reason', [
    (4, 'position', math.nan, 'not a finite number'),
    (2, 'position', 1.5, 'beyond the joint range'),
    (7, 'stiffness', -1.0, 'must be > 0'),
    (0, 'stiffness', math.inf, 'not a finite number'),
])
def test_bad_requests_name_joint_field_and_value(serial_hand, joint, field, value, reason):
    q, k = Q.copy(), K.copy()
    (q if field == 'position' else k)[joint] = value
    with pytest.raises(JointInfeasible) as caught:
        serial_hand.solve(q, k)
    name = serial_hand.joint_names[joint]
    assert caught.value.field == f'{name}.{field}' and reason in str(caught.value)


def test_a_request_of_the_wrong_size_is_refused(serial_hand):
    with pytest.raises(ModelError, match='need 9 values'):
        serial_hand.solve(Q[:3], K)


def test_a_load_no_cable_can_hold_names_the_joint(serial_hand):
    tau = np.zeros(9)
    tau[5] = -5.0
    with pytest.raises(JointInfeasible) as caught:
        serial_hand.solve(Q, K, tau)
    assert caught.value.joint == 'middle_dip' and 'cable tension' in caught.value.reason


@pytest.mark.parametrize('routing', ['serial', 'through_axis'])
def test_the_batched_solve_is_the_solve_of_each_sample(hand_file, routing):
    from vsa_ros.model.build import model_from_file
    from vsa_ros.model.coupled import JointInfeasible
    hand = model_from_file(hand_file, routing)
    rng = np.random.default_rng(3)
    q = rng.uniform(0.0, 0.6, (120, hand.size))
    k = rng.uniform(0.6, 1.0, (120, hand.size))
    tau = rng.uniform(-0.01, 0.01, (120, hand.size))
    q[5, 2], k[9, 4] = np.nan, -1.0                    # bad rows have no answer either
    batched = hand.solve_samples(q, k, -tau)
    solvable = 0
    for s in range(q.shape[0]):
        try:
            want = hand.solve(q[s], k[s], external_torque_nm=-tau[s]).motor_rad
        except JointInfeasible:
            assert np.isnan(batched[s]).all(), s
            continue
        solvable += 1
        assert np.allclose(batched[s], want, atol=1e-9), s
    assert 10 < solvable < q.shape[0]               # both kinds of row were tried
