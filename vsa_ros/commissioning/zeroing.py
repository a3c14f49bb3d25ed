"""Motor zero offsets from the potentiometers (instead of from configuration).

Our motor angle 0 is "cable just taut at the zero-stiffness configuration". With the cable
pulled in a little, the lever angle says how far: δ = δ(ψ), and δ_u = R_M φ_u − r_j q
(δ_l = R_M φ_l + r_j q) gives the motor angle φ we are at, hence where 0 lies in the drive's
own position. The drive's position is never modified: the offset is applied on our side.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence
import math

import numpy as np

from vsa_ros.model.antagonistic import AntagonisticJoint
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


def motor_zero(joint: AntagonisticJoint, side: str, raw_motor_rad: float,
               lever_angle_rad: float, joint_angle_rad: float) -> float:
    """The raw motor reading [rad at the output, drive position / inc_per_rad] of our 0.

    Args:
        joint: the joint model.
        side: 'upper' or 'lower'.
        raw_motor_rad: the drive's position now, converted without any offset.
        lever_angle_rad: that side's lever angle now (pot_sensor).
        joint_angle_rad: the joint angle now.

    Raises:
        ModelError: the lever is not deflected enough, or the angle is out of travel.
    """
    if side not in ('upper', 'lower'):
        raise ValueError(f'side={side!r}: must be upper or lower')
    if not lever_angle_rad >= MIN_LEVER_ANGLE_RAD:
        raise ModelError('lever_angle', lever_angle_rad,
                         f'below {math.degrees(MIN_LEVER_ANGLE_RAD):.0f} deg: wind the cable in '
                         'until the lever moves, then zero')
    deflection = joint.curve.deflection_at_lever_angle(lever_angle_rad)
    r_q = joint.joint_radius_m * joint_angle_rad
    phi = (deflection + r_q if side == 'upper' else deflection - r_q) / joint.motor_radius_m
    return raw_motor_rad - phi
