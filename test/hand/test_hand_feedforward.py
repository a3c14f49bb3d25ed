"""A hand trajectory fed forward with the fingers' dynamics tracks closer in MuJoCo."""

import numpy as np
import pytest

from vsa_ros.control.trajectory import (
    DesiredState,
    MotionLimits,
    path_torque,
    plan_trajectory,
    TrajectoryRequest,
)
from vsa_ros.model.build import model_from_file
from vsa_ros.paths import config_file
from vsa_ros.sim.mujoco_plant import MujocoPlant


@pytest.fixture(scope='module')
def hand():
    return model_from_file(config_file('hand.yaml'))


def _track(hand, feedforward: bool) -> tuple[np.ndarray, np.ndarray]:
    """Close the index finger (0 -> 0.6, 0.8, 0.7 rad in 1.7 s) at half the grasp
    stiffness, the MuJoCo motors streamed the plan's angles and velocities; (per-joint
    largest error [rad], the plan's feed-forward torques)."""
    k = np.tile([0.45, 0.225, 0.125], 3)
    q0 = np.zeros(hand.size)
    request = TrajectoryRequest(names=tuple(hand.joint_names[:3]), times_s=(1.7,),
                                positions=((0.6, 0.8, 0.7),))
    plan = plan_trajectory(hand, request, DesiredState(q0, k), MotionLimits(
        max_motor_speed_rad_s=3.0, feedforward=feedforward), 0.0)
    plant = MujocoPlant(hand, with_object=False)
    start = hand.solve(q0, k).motor_rad
    plant.set_state(q0, start)
    for _ in range(300):
        plant.step(start)
    errors = []
    for i in range(2000):
        t = i * plant.dt
        motors, velocity = plan.motors(t)
        plant.step(motors, target_velocity_rad_s=velocity)
        errors.append(plant.readout().position_rad[:3] - plan.desired(t).position_rad[:3])
    return np.abs(errors).max(axis=0), plan.feedforward_torque_nm


def test_feedforward_more_than_halves_the_tracking_error(hand):
    without, tau_off = _track(hand, False)
    with_ff, tau_on = _track(hand, True)
    assert not tau_off.any() and np.abs(tau_on[:, :3]).max() > 5e-4
    assert not tau_on[:, 3:].any()                 # the other fingers stand still
    assert with_ff.max() < 0.5 * without.max(), (with_ff, without)
    assert with_ff.max() < 2.5e-3, with_ff


def test_feedforward_is_inverse_dynamics_plus_friction(hand):
    rng = np.random.default_rng(2)
    q, qd, qdd = rng.uniform(-1, 1, (3, 4, hand.size)) * np.array([[1.0], [2.0], [20.0]])[
        :, :, None]
    limits = MotionLimits(viscous_nm_s_per_rad=2e-3, coulomb_nm=0.0)
    tau = path_torque(hand, limits, q, qd, qdd)
    assert np.allclose(tau, hand.chain.inverse_dynamics(q, qd, qdd) + 2e-3 * qd)
    off = path_torque(hand, MotionLimits(feedforward=False), q, qd, qdd)
    assert off.shape == q.shape and not off.any()
