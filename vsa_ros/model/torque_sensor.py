"""The actuator as a torque sensor: measured lever angles -> tensions -> joint torque."""

from __future__ import annotations

import dataclasses

import numpy as np

from vsa_ros.model.antagonistic import AntagonisticJoint

__all__ = ['JointEstimate', 'estimate_joint']


@dataclasses.dataclass(frozen=True)
class JointEstimate:
    """What the lever angles say about the joint (arrays broadcast from the inputs).

    Attributes:
        external_torque_nm: the torque the world applies to the link, positive toward +q
            (at rest it balances cables and gravity) [N·m].
        stiffness_nm_per_rad: total joint stiffness at this state [N·m/rad].
        tension_upper_n, tension_lower_n: cable tensions [N].
        torque_band_nm: half-width of the band friction leaves around the torque: at rest
            the true external torque lies in ``external_torque_nm ± torque_band_nm``
            (0 without friction in the model) [N·m].
    """

    external_torque_nm: np.ndarray
    stiffness_nm_per_rad: np.ndarray
    tension_upper_n: np.ndarray
    tension_lower_n: np.ndarray
    torque_band_nm: np.ndarray = 0.0


def estimate_joint(joint: AntagonisticJoint, lever_upper_rad, lever_lower_rad,
                   position_rad) -> JointEstimate:
    """Static estimate from two lever angles and the joint angle.

    Raises:
        ModelError: a lever angle is not finite or outside the mechanism's travel.
    """
    curve, r = joint.curve, joint.joint_radius_m
    d_u = curve.deflection_from_lever_angle(lever_upper_rad)
    d_l = curve.deflection_from_lever_angle(lever_lower_rad)
    t_u, t_l = curve.tension(d_u), curve.tension(d_l)
    q = np.asarray(position_rad, dtype=float)
    torque = -(r * (t_u - t_l) + joint.link.torque(q))
    stiffness = r ** 2 * (curve.stiffness(d_u) + curve.stiffness(d_l)) + joint.link.stiffness(q)
    band = joint.friction.band_nm(r, t_u, t_l)
    return JointEstimate(torque, stiffness, t_u, t_l, band)
