"""Gravity of the finger chains: one link is the single joint's link; K_g is −∂τ_g/∂q."""

import numpy as np
import pytest

from vsa_ros.model.antagonistic import LinkParams
from vsa_ros.model.chain import Chain


def test_one_link_is_the_single_joint_link():
    link = LinkParams(0.02, 0.025, 9.81)
    chain = Chain([0], [0.05], [0.02], [0.025])
    q = np.array([0.7])
    assert np.allclose(chain.torque(q), link.torque(q))
    assert np.allclose(chain.stiffness(q), link.stiffness(q))


def test_chain_stiffness_is_the_derivative_of_its_torque():
    chain = Chain([0, 0, 0, 1, 1], [0.05, 0.03, 0.02, 0.04, 0.03],
                  [0.02, 0.012, 0.008, 0.02, 0.01], [0.02, 0.015, 0.01, 0.02, 0.015])
    q = np.array([0.3, -0.5, 0.9, 0.1, 1.2])
    eps = 1e-7
    numeric = np.column_stack([-(chain.torque(q + e) - chain.torque(q - e)) / (2 * eps)
                               for e in np.eye(5) * eps])
    assert np.allclose(numeric, chain.stiffness(q), atol=1e-9)
    assert np.all(chain.stiffness(q)[:3, 3:] == 0)


def test_a_straight_horizontal_finger_carries_all_its_weight_at_the_root():
    chain = Chain([0, 0], [0.05, 0.03], [0.02, 0.01], [0.025, 0.015])
    tau = chain.torque(np.zeros(2))
    assert np.allclose(tau, [-9.81 * (0.02 * 0.025 + 0.01 * 0.065), -9.81 * 0.01 * 0.015])


def test_inverse_dynamics_is_mujocos():
    """M(q)·q̈ + c(q, q̇) of the chain against MuJoCo's own (mj_rne, gravity off) on the
    MJCF of config/hand.yaml, at random states of all nine joints."""
    import mujoco

    from vsa_ros.model.build import model_from_file
    from vsa_ros.paths import config_file
    from vsa_ros.sim.mujoco_plant import MujocoPlant
    hand = model_from_file(config_file('hand.yaml'))
    plant = MujocoPlant(hand, with_object=False)
    model, data = plant.model, plant.data
    model.opt.gravity[:] = 0.0
    dofs = np.array([model.jnt_dofadr[model.joint(n).id] for n in hand.joint_names])
    rng = np.random.default_rng(4)
    states = rng.uniform(-1, 1, (3, 5, hand.size)) * np.array([[1.0], [3.0], [40.0]])[:, :, None]
    ours = hand.chain.inverse_dynamics(*states)
    for q, qd, qdd, tau in zip(*states, ours, strict=True):
        data.qpos[plant.joint_qpos], data.qvel[dofs] = q, qd
        mujoco.mj_forward(model, data)                     # positions and velocities
        data.qacc[dofs] = qdd
        result = np.zeros(model.nv)
        mujoco.mj_rne(model, data, 1, result)
        armature = model.dof_armature[dofs] * qdd
        assert np.allclose(tau, result[dofs] - armature, rtol=1e-9, atol=1e-12), (tau, result)
    assert np.abs(ours).max() > 1e-4                      # not trivially zero


def test_one_link_inverse_dynamics_is_inertia_times_acceleration():
    chain = Chain([0], [0.05], [0.02], [0.025], axis_inertia_kg_m2=[2e-5])
    assert chain.central_inertia_kg_m2[0] == 2e-5 - 0.02 * 0.025 ** 2
    tau = chain.inverse_dynamics(np.array([0.4]), np.array([3.0]), np.array([7.0]))
    assert tau == pytest.approx([2e-5 * 7.0], rel=1e-12)       # no velocity term alone
