"""Motor zero offsets from the potentiometers (instead of from configuration), for every
cable of a description at once (the single joint's two as the hand's 18). No ROS.

Our motor angle 0 is "cable just taut with every joint it crosses at 0". With the cables
pulled in a little, each lever angle says its deflection δ_c, and δ = R_M φ − R q (R: the
routing, every joint a cable crosses; δ_u = R_M φ_u − r_j q on the single joint) gives the
motor angle φ_c we are at, hence where 0 lies in the drive's own position. The drives'
positions are never modified: the offset is applied on our side.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence
import math

import numpy as np

from vsa_ros.model.coupled import CoupledModel
from vsa_ros.model.errors import ModelError

__all__ = ['motor_zero', 'check_still', 'MIN_LEVER_ANGLE_RAD', 'STILL_MOTOR_RAD',
           'STILL_POT_RAD']

#: Below this lever angle the cable may be slack and the lever says nothing about it.
MIN_LEVER_ANGLE_RAD = math.radians(3.0)
#: The largest spread of a motor (encoder) / a pot reading over the averaging that a zero
#: accepts [rad]: more means the joint was moving, and the average pairs angles that did
#: not belong together. (A pot's noise is about 1 mrad.)
STILL_MOTOR_RAD = 0.002
STILL_POT_RAD = 0.02


def check_still(samples: Mapping[str, Sequence[float]], motors: Collection[str]) -> None:
    """Raise ModelError naming the first reading that moved more than it may (motors:
    STILL_MOTOR_RAD, the others: STILL_POT_RAD) during the averaging."""
    for name, values in samples.items():
        spread = float(np.ptp(values)) if len(values) else 0.0
        limit = STILL_MOTOR_RAD if name in motors else STILL_POT_RAD
        if spread > limit:
            raise ModelError(name, round(spread, 6), f'moved {spread:.4f} rad while averaged '
                             f'(more than {limit:g} rad): let it settle, then zero')


def motor_zero(model: CoupledModel, motor_rad: np.ndarray, lever_rad: np.ndarray,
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
        raise ModelError(f'{model.cable_names[c]}.lever_angle', float(levers[c]),
                         f'below {math.degrees(MIN_LEVER_ANGLE_RAD):.0f} deg: wind the cable in '
                         'until the lever moves, then zero')
    phi = model.motor_angles(model.deflections_from_levers(levers), position_rad)
    return np.asarray(motor_rad, float) - phi
