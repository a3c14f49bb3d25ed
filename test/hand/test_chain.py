"""Gravity of the finger chains: one link is the single joint's link; K_g is −∂τ_g/∂q."""

import numpy as np

from vsa_ros.hand.chain import Chain
from vsa_ros.model.antagonistic import LinkParams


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
