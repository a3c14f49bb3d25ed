"""The hand's motor zeros from its levers: a known offset is found, a slack lever named."""

import numpy as np
import pytest

from vsa_ros.commissioning.zeroing import motor_zero
from vsa_ros.model.build import model_from_file
from vsa_ros.model.errors import ModelError
from vsa_ros.paths import config_file


@pytest.mark.parametrize('routing', ['serial', 'through_axis'])
def test_a_known_offset_of_every_motor_is_found(routing):
    hand = model_from_file(config_file('hand.yaml'), routing)
    q = np.tile([0.3, 0.5, 0.2], 3)
    motors = hand.solve(q, np.tile([0.9, 0.45, 0.25], 3)).motor_rad
    levers = hand.lever_angles(hand.deflections(motors, q))
    offset = np.random.default_rng(3).uniform(-0.2, 0.2, motors.size)
    zero = motor_zero(hand, motors + offset, levers, q)
    assert np.allclose(zero, offset, atol=1e-9)


def test_a_slack_lever_is_named():
    hand = model_from_file(config_file('hand.yaml'))
    levers = np.full(2 * hand.size, 0.3)
    levers[5] = 0.01
    with pytest.raises(ModelError, match=f'{hand.cable_names[5]}.lever_angle=0.01.*wind'):
        motor_zero(hand, np.zeros(2 * hand.size), levers, np.zeros(hand.size))
