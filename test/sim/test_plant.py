"""Plant physics, unit-level (no ROS)."""

import math

from joint_solve import solve_joint
import numpy as np
import pytest

from vsa_ros.model import AntagonisticJoint, BUILT_LEVER, MechanismCurve
from vsa_ros.sim.motors import MotorParams, quantise_encoder
from vsa_ros.sim.plant import Faults, PlantParams, PlantState, readout, step
from vsa_ros.sim.pots import PotAdc


@pytest.fixture(scope='module')
def plant():
    return PlantParams(AntagonisticJoint(MechanismCurve.from_geometry(BUILT_LEVER)))


def _run(plant, state, targets, seconds, torque=0.0, faults=Faults()):
    for _ in range(int(round(seconds / plant.step_s))):
        state = step(plant, state, *targets, torque, faults)
    return state


def test_settles_at_the_solved_position(plant):
    sp = solve_joint(plant.joint, 0.3, 0.2)
    s = _run(plant, PlantState(), (sp.motor_upper_rad, sp.motor_lower_rad), 3.0)
    assert s.position_rad == pytest.approx(0.2, abs=2e-3)
    assert readout(plant, s).stiffness_nm_per_rad == pytest.approx(0.3, rel=0.01)


def test_load_step_deflects_by_tau_over_k(plant):
    sp = solve_joint(plant.joint, 0.5, 0.0)
    targets = (sp.motor_upper_rad, sp.motor_lower_rad)
    s = _run(plant, PlantState(), targets, 3.0)
    q0 = s.position_rad
    s = _run(plant, s, targets, 2.0, torque=0.02)
    assert (s.position_rad - q0) == pytest.approx(0.02 / 0.5, rel=0.03)


def test_motor_profile_respects_velocity_and_lands_on_target(plant):
    m = plant.motors
    s = PlantState()
    speeds = []
    for _ in range(2000):
        s = step(plant, s, 2.0, 0.0)
        speeds.append(abs(s.motor_upper_rad_s))
    assert max(speeds) <= m.profile_velocity_rad_s + 1e-9
    assert s.motor_upper_rad == pytest.approx(2.0, abs=1e-12)
    assert s.motor_upper_rad_s == 0.0


def test_stable_at_the_stiffest_setting_and_past_the_lever_stop(plant):
    span_max = 3.4
    sp = solve_joint(plant.joint, span_max, 0.0)
    s = _run(plant, PlantState(), (sp.motor_upper_rad, sp.motor_lower_rad), 3.0, torque=0.8)
    assert math.isfinite(s.position_rad) and abs(s.velocity_rad_s) < 1e-3
    assert abs(s.position_rad) < plant.dynamics.hard_limit_rad


def test_slack_cables_let_gravity_win_until_the_upper_cable_catches(plant):
    s = _run(plant, PlantState(), (0.0, 0.0), 2.0)
    assert -0.5 < s.position_rad < 0.0      # droops; the upper cable tightens and holds


def test_stalled_motor_does_not_move(plant):
    s = _run(plant, PlantState(), (1.0, 1.0), 1.0, faults=Faults(stall_motor='motor_lower'))
    assert s.motor_lower_rad == 0.0 and s.motor_upper_rad == pytest.approx(1.0)


def test_encoder_quantisation():
    m = MotorParams(encoder_counts_per_rev=2048, gear_ratio=150.0)
    lsb = 2 * math.pi / (2048 * 150)
    assert quantise_encoder(0.4 * lsb, m) == 0.0
    assert quantise_encoder(1.0, m) == pytest.approx(1.0, abs=lsb / 2)


def test_adc_noise_quantisation_and_freeze():
    channels = ('lever_upper', 'lever_lower', 'finger_joint')
    gain = 5 / math.radians(300)
    adc = PotAdc(channels, [gain] * 3, [0.5, 0.5, 2.5], noise_std_v=0.0, seed=1)
    angles = np.array([0.5, 0.0, -0.2])
    volts = adc.sample(angles)
    lsb = 5.0 / 4095
    assert volts[0] == pytest.approx(0.5 + 0.5 * gain, abs=lsb)
    assert round(volts[2] / lsb) * lsb == pytest.approx(volts[2])
    frozen = adc.sample(np.array([1.0, 0.0, -0.2]), np.array([True, False, False]))
    assert frozen[0] == volts[0]
    noisy = PotAdc(channels, [gain] * 3, [0.5, 0.5, 2.5], noise_std_v=0.01, seed=1)
    assert not np.array_equal(noisy.sample(angles), noisy.sample(angles))


def test_the_plant_interface_gives_the_true_models_stiffness_and_the_scalar_motor_step(plant):
    """AnalyticPlant (the plant node's joint) reports K as the coupled model of its truth
    computes it, and its motors move as the scalar `step` moves them."""
    from vsa_ros.model.build import joint_model
    from vsa_ros.sim.plant import AnalyticPlant
    model = joint_model(plant.joint)
    wrapped = AnalyticPlant(plant, model)
    sp = solve_joint(plant.joint, 0.8, 0.1)
    targets = np.array([sp.motor_upper_rad, sp.motor_lower_rad])
    state = PlantState()
    for _ in range(1500):
        wrapped.step(targets)
        state = step(plant, state, *targets)
    out = wrapped.readout()
    assert out.motor_rad.tolist() == [state.motor_upper_rad, state.motor_lower_rad]
    assert out.position_rad[0] == pytest.approx(state.position_rad, abs=1e-12)
    k = np.diag(model.forces(out.motor_rad, out.position_rad).stiffness_nm_per_rad)
    assert out.stiffness_nm_per_rad == pytest.approx(k, rel=1e-9)
    assert out.stiffness_nm_per_rad[0] == pytest.approx(0.8, rel=0.02)
