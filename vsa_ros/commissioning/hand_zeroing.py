"""The hand's motor zero offsets from its potentiometers (the single joint's
`vsa_ros.commissioning.zeroing`, for every cable at once). No ROS.

Our motor angle 0 is "cable just taut with every joint it crosses at 0". With the cables
pulled in a little, each lever angle says its deflection δ_c, and δ = R_M φ − R q (R: the
routing, every joint a cable crosses) gives the motor angle φ_c we are at, hence where 0
lies in the drive's own position. The drives' positions are never modified.
"""

from __future__ import annotations

import numpy as np

from vsa_ros.commissioning.zeroing import MIN_LEVER_ANGLE_RAD
from vsa_ros.model.coupled import CoupledModel
from vsa_ros.model.errors import ModelError

__all__ = ['hand_motor_zero']


def hand_motor_zero(hand: CoupledModel, motor_rad: np.ndarray, lever_rad: np.ndarray,
                    position_rad: np.ndarray) -> np.ndarray:
    """Where each motor's 0 lies in its present reading [rad at the output] (cable order):
    add it to the drive's zero offset.

    Args:
        motor_rad: every motor's reading now (with the offsets the driver applies now).
        lever_rad: every lever angle now (cable order: `<joint>_lever_<side>`).
        position_rad: every joint angle now.

    Raises:
        ModelError: a lever not deflected enough to say where its cable is, or one outside
            its travel (names the cable).
    """
    levers = np.asarray(lever_rad, float)
    slack = ~(levers >= MIN_LEVER_ANGLE_RAD)
    if slack.any():
        c = int(np.argmax(slack))
        raise ModelError(f'{hand.cable_names[c]}.lever_angle', float(levers[c]),
                         f'below {np.degrees(MIN_LEVER_ANGLE_RAD):.0f} deg: wind the cable in '
                         'until the lever moves, then zero')
    phi = hand.motor_angles(hand.deflections_from_levers(levers), position_rad)
    return np.asarray(motor_rad, float) - phi
