"""MuJoCo's model of one joint reproduces the single joint's own sim (vsa_ros.sim.plant):
static stiffness, the response to a torque step and to a setpoint step, and the natural
frequency, each within 2 %."""

from joint_solve import solve_joint
import numpy as np
import pytest

from vsa_ros.description.description import description_from_mapping
from vsa_ros.model.build import build_model
from vsa_ros.model.params import joint_from_yaml
from vsa_ros.paths import config_file
from vsa_ros.sim import plant as single_sim
from vsa_ros.sim.mujoco_plant import MujocoPlant

Q0 = 0.2


@pytest.fixture(scope='module')
def pair():
    """(single-joint plant params, MuJoCo hand of that one joint), same dynamics."""
    single = joint_from_yaml()
    dynamics = single_sim.JointDynamics()
    link = single.link
    hand = build_model(description_from_mapping({
        'routing': 'none', 'routings': {'none': {}},
        'mechanisms': {'m': str(config_file('mechanism.yaml'))},
        'fingers': {'f': {'joints': [{
            'name': 'j', 'length_m': 0.05, 'mass_kg': link.mass_kg, 'com_m': link.com_m,
            'radius_m': single.joint_radius_m, 'limit_rad': single.joint_limit_rad,
            'mechanism': 'm', 'inertia_kg_m2': dynamics.inertia_kg_m2}]}},
        'sim': {'damping_nm_s_per_rad': dynamics.viscous_nm_s_per_rad,
                'frictionloss_nm': dynamics.coulomb_nm,
                'hard_limit_rad': dynamics.hard_limit_rad, 'object': None}}))
    return single_sim.PlantParams(joint=single, dynamics=dynamics), hand


def _motors(joint, k):
    s = solve_joint(joint, k, Q0)
    return np.array([s.motor_upper_rad, s.motor_lower_rad])


def run_single(params, start, targets, torque, steps):
    state = single_sim.PlantState(position_rad=Q0, motor_upper_rad=start[0],
                                  motor_lower_rad=start[1])
    out = np.empty(steps)
    for i in range(steps):
        state = single_sim.step(params, state, targets[0], targets[1], torque)
        out[i] = state.position_rad
    return out


def run_mujoco(hand, start, targets, torque, steps):
    plant = MujocoPlant(hand, with_object=False)
    plant.set_state([Q0], start)
    out = np.empty(steps)
    for i in range(steps):
        plant.step(targets, joint_torque_nm=[torque])
        out[i] = plant.data.qpos[plant.joint_qpos[0]]
    return out


def natural_frequency_hz(x, dt=1e-3):
    """|s| of the discrete AR(2) pole fitted to a free or step response."""
    a = np.column_stack([x[1:-1], x[:-2], np.ones(x.size - 2)])
    a1, a2, _ = np.linalg.lstsq(a, x[2:], rcond=None)[0]
    pole = np.roots([1.0, -a1, -a2])[0]
    return abs(np.log(pole)) / dt / (2 * np.pi)


@pytest.mark.parametrize('k', [0.3, 1.0])
def test_static_stiffness_and_torque_step(pair, k):
    params, hand = pair
    phi = _motors(params.joint, k)
    results = {}
    for name, run, model in (('single', run_single, params), ('mujoco', run_mujoco, hand)):
        up = run(model, phi, phi, 0.01, 1500)[-1]
        down = run(model, phi, phi, -0.01, 1500)[-1]
        step = run(model, phi, phi, 0.02, 400) - Q0
        results[name] = (0.02 / (up - down), natural_frequency_hz(step[:150]), step.max(),
                         int(step.argmax()), step[-1])
    (k_s, f_s, peak_s, t_s, end_s), (k_m, f_m, peak_m, t_m, end_m) = results.values()
    assert k_m == pytest.approx(k_s, rel=0.02) and k_m == pytest.approx(k, rel=0.02)
    assert f_m == pytest.approx(f_s, rel=0.02)
    assert abs(t_m - t_s) <= 1 and end_m == pytest.approx(end_s, rel=0.02)
    # The overshoot of the continuous second-order joint: MuJoCo keeps it; the single
    # sim's θ = 0.6 integration damps it a little more as the stiffness rises (1.3 % at
    # 0.3 N*m/rad, 3 % at 1.0), hence the comparison with the analytic peak.
    inertia, damping = 2e-5, params.dynamics.viscous_nm_s_per_rad
    zeta = damping / (2 * np.sqrt(k * inertia))
    analytic_peak = 0.02 / k * (1 + np.exp(-np.pi * zeta / np.sqrt(1 - zeta ** 2)))
    assert peak_m == pytest.approx(analytic_peak, rel=0.02)
    if k <= 0.3:
        assert peak_m == pytest.approx(peak_s, rel=0.02)


def test_setpoint_step_follows_the_same_path(pair):
    """The motors move from 0.3 N*m/rad at 0.2 rad to 1.0 N*m/rad at 0.5 rad (EPOS4
    profile): the joint's path in both sims agrees within 2 % of its travel."""
    params, hand = pair
    start = _motors(params.joint, 0.3)
    end = solve_joint(params.joint, 1.0, 0.5)
    target = np.array([end.motor_upper_rad, end.motor_lower_rad])
    single = run_single(params, start, target, 0.0, 2500)
    mujoco = run_mujoco(hand, start, target, 0.0, 2500)
    travel = np.ptp(single)
    assert travel > 0.2
    assert np.abs(mujoco - single).max() <= 0.02 * travel
    assert mujoco[-1] == pytest.approx(0.5, abs=2e-3)
