"""Two lever mechanisms pulling one joint in opposition (DESIGN §3), in SI units.

    δ_u = R_M φ_u − r_j q        δ_l = R_M φ_l + r_j q
    τ_cables = r_j (T(δ_u) − T(δ_l))          (T = 0 for δ ≤ 0: a slack cable)
    k_cables = −dτ/dq = r_j² (T'(δ_u) + T'(δ_l))

The link's own weight adds τ_g = −m g l_c cos q (q = 0 horizontal, positive q up toward
the upper cable), whose stiffness −dτ_g/dq = −m g l_c sin q adds to the cables'. "Joint
stiffness" everywhere below is the total one an external torque feels.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from vsa_ros.model.curve import MechanismCurve
from vsa_ros.model.errors import ModelError
from vsa_ros.model.friction import Friction, NO_FRICTION
from vsa_ros.model.roots import brentq

__all__ = ['LinkParams', 'JointForces', 'AntagonisticJoint']


@dataclasses.dataclass(frozen=True)
class LinkParams:
    """The finger link's weight.

    Attributes:
        mass_kg: link mass [kg].
        com_m: joint axis to centre of mass [m].
        gravity_m_per_s2: g [m/s²] (0 for a link moving in a horizontal plane).
    """

    mass_kg: float = 0.02
    com_m: float = 0.025
    gravity_m_per_s2: float = 9.81

    def torque(self, position_rad: np.ndarray) -> np.ndarray:
        """Gravity torque on the joint [N·m] (negative: pulls the link down)."""
        return -self.mass_kg * self.gravity_m_per_s2 * self.com_m * np.cos(position_rad)

    def stiffness(self, position_rad: np.ndarray) -> np.ndarray:
        """−dτ_g/dq [N·m/rad]."""
        return -self.mass_kg * self.gravity_m_per_s2 * self.com_m * np.sin(position_rad)


@dataclasses.dataclass(frozen=True)
class JointForces:
    """Forward model result; arrays broadcast from the inputs.

    Attributes:
        deflection_upper_m, deflection_lower_m: cable deflections δ_u, δ_l [m].
        tension_upper_n, tension_lower_n: cable tensions [N].
        cable_torque_nm: r_j (T_u − T_l) [N·m].
        gravity_torque_nm: τ_g [N·m].
        stiffness_nm_per_rad: total joint stiffness [N·m/rad].
        slack_upper, slack_lower: True where that cable is slack (δ ≤ 0).
    """

    deflection_upper_m: np.ndarray
    deflection_lower_m: np.ndarray
    tension_upper_n: np.ndarray
    tension_lower_n: np.ndarray
    cable_torque_nm: np.ndarray
    gravity_torque_nm: np.ndarray
    stiffness_nm_per_rad: np.ndarray
    slack_upper: np.ndarray
    slack_lower: np.ndarray


class AntagonisticJoint:
    """One joint, two identical lever mechanisms.

    Args:
        curve: force-deflection curve of each mechanism.
        joint_radius_m: r_j, radius the cables wrap on at the joint [m].
        link: the link's weight.
        joint_limit_rad: |q| allowed for setpoints (the cable meets its screw near 75°).
        max_lever_angle_rad: lever angle the commander never asks beyond (the thesis found
            stiffness too sensitive to control above about 80°).
        friction: dry and viscous friction (`vsa_ros.model.friction`): the static torque
            band of the estimate and of `static_band`.
    """

    def __init__(self, curve: MechanismCurve, *, joint_radius_m: float = 0.02,
                 link: LinkParams = LinkParams(), joint_limit_rad: float = math.radians(75.0),
                 max_lever_angle_rad: float = math.radians(80.0),
                 friction: Friction = NO_FRICTION) -> None:
        if not (math.isfinite(joint_radius_m) and joint_radius_m > 0):
            raise ModelError('joint_radius_m', joint_radius_m, 'must be a finite number > 0')
        if not (math.isfinite(joint_limit_rad) and 0 < joint_limit_rad < math.pi / 2):
            raise ModelError('joint_limit_rad', joint_limit_rad, 'must lie in (0, pi/2)')
        if not 0 < max_lever_angle_rad <= curve.max_lever_angle_rad:
            raise ModelError('max_lever_angle_rad', max_lever_angle_rad,
                             f'must lie in (0, {curve.max_lever_angle_rad:.4g}] rad, the '
                             'lever travel to the cable-taut position')
        self.curve = curve
        self.joint_radius_m = float(joint_radius_m)
        self.motor_radius_m = curve.motor_radius_m
        self.link = link
        self.joint_limit_rad = float(joint_limit_rad)
        self.max_lever_angle_rad = float(max_lever_angle_rad)
        self.friction = friction
        #: Deflection at `max_lever_angle_rad`: the commander's per-cable limit [m].
        self.max_deflection_m = curve.deflection_at_lever_angle(max_lever_angle_rad)

    def cable_deflections(self, motor_upper_rad, motor_lower_rad, position_rad):
        """(δ_u, δ_l) [m] for motor angles at the gearhead output and joint angle."""
        r_q = self.joint_radius_m * np.asarray(position_rad, dtype=float)
        return (self.motor_radius_m * np.asarray(motor_upper_rad, dtype=float) - r_q,
                self.motor_radius_m * np.asarray(motor_lower_rad, dtype=float) + r_q)

    def motor_angles(self, deflection_upper_m, deflection_lower_m, position_rad):
        """Inverse of `cable_deflections`: (φ_u, φ_l) [rad]."""
        r_q = self.joint_radius_m * np.asarray(position_rad, dtype=float)
        return ((np.asarray(deflection_upper_m) + r_q) / self.motor_radius_m,
                (np.asarray(deflection_lower_m) - r_q) / self.motor_radius_m)

    def forces(self, motor_upper_rad, motor_lower_rad, position_rad, *,
               extrapolate: bool = True) -> JointForces:
        """Forward model (vectorised). `extrapolate` lets δ pass the lever's end stop."""
        d_u, d_l = self.cable_deflections(motor_upper_rad, motor_lower_rad, position_rad)
        c = self.curve
        t_u = c.tension(d_u, extrapolate=extrapolate)
        t_l = c.tension(d_l, extrapolate=extrapolate)
        k_cables = self.joint_radius_m ** 2 * (c.stiffness(d_u, extrapolate=extrapolate)
                                               + c.stiffness(d_l, extrapolate=extrapolate))
        q = np.asarray(position_rad, dtype=float)
        return JointForces(
            deflection_upper_m=d_u, deflection_lower_m=d_l, tension_upper_n=t_u,
            tension_lower_n=t_l, cable_torque_nm=self.joint_radius_m * (t_u - t_l),
            gravity_torque_nm=self.link.torque(q),
            stiffness_nm_per_rad=k_cables + self.link.stiffness(q),
            slack_upper=d_u <= 0.0, slack_lower=d_l <= 0.0)

    def net_torque(self, motor_upper_rad, motor_lower_rad, position_rad,
                   external_torque_nm=0.0) -> np.ndarray:
        """Cables + gravity + external torque on the link [N·m]."""
        f = self.forces(motor_upper_rad, motor_lower_rad, position_rad)
        return f.cable_torque_nm + f.gravity_torque_nm + external_torque_nm

    def static_band(self, motor_upper_rad: float, motor_lower_rad: float,
                    external_torque_nm: float = 0.0) -> tuple[float, float]:
        """Joint angles where a load comes to rest [rad]: (loading, unloading).

        Loading (the load put on, the joint moving toward it) stops where the spring torque
        is one friction band short of the load; unloading stops one band past it. Without
        friction both are `equilibrium`. The sign follows the load: for a positive load the
        loading angle is the smaller one.
        """
        def net(q: float, side: float) -> float:
            f = self.forces(motor_upper_rad, motor_lower_rad, q)
            band = self.friction.band_nm(self.joint_radius_m, f.tension_upper_n,
                                         f.tension_lower_n)
            return float(f.cable_torque_nm + f.gravity_torque_nm + external_torque_nm
                         - side * band)
        direction = 1.0 if external_torque_nm >= 0.0 else -1.0
        return (self._root(lambda q: net(q, direction), external_torque_nm),
                self._root(lambda q: net(q, -direction), external_torque_nm))

    def _root(self, net, external_torque_nm: float) -> float:
        lo, hi = -math.pi / 2, math.pi / 2
        if net(lo) * net(hi) > 0:
            raise ModelError('external_torque_nm', external_torque_nm,
                             'no static equilibrium within +-90 deg for these motor angles')
        return float(brentq(net, lo, hi, xtol=1e-12))

    def equilibrium(self, motor_upper_rad: float, motor_lower_rad: float,
                    external_torque_nm: float = 0.0) -> float:
        """Static joint angle [rad] for fixed motor angles and an external torque.

        Raises:
            ModelError: no equilibrium within ±90° (both cables slack, or the load wins).
        """
        def net(q: float) -> float:
            return float(self.net_torque(motor_upper_rad, motor_lower_rad, q,
                                         external_torque_nm))
        lo, hi = -math.pi / 2, math.pi / 2
        if net(lo) * net(hi) > 0:
            raise ModelError('external_torque_nm', external_torque_nm,
                             'no static equilibrium within +-90 deg for these motor angles')
        return float(brentq(net, lo, hi, xtol=1e-12))
