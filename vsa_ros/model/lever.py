"""Lever mechanism statics (thesis Ch. 2, Appendix B), vectorised over lever positions.

The spring pulley rides on a lever pivoting about the motor pulley centre (the origin).
The cable runs from the motor pulley (fixed end at its bottom point, A) along a crossed
tangent to the spring pulley, around it, along a second crossed tangent to the guide
pulley at (1, -(R_M - R_G)) and leaves from the guide's bottom point (F). Swinging the
lever down from θ_i shortens that path; the difference is the cable deflection δ. The
force balance on the spring pulley (Eq. 5-7) gives the cable tension T. Cable stretch
T/K_c adds to δ, as in the thesis code.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from vsa_ros.model.errors import ModelError
from vsa_ros.model.geometry import LeverGeometry

__all__ = ['LeverSweep', 'sweep_lever', 'lever_state', 'taut_angle_deg', 'TAUT_MARGIN_DEG']

#: The sweep stops this far short of the cable-taut angle, as the thesis code does.
TAUT_MARGIN_DEG = 2.0
_SINGULAR_DET = 1e-12


@dataclasses.dataclass(frozen=True)
class LeverSweep:
    """Arrays along a sweep from the zero-stiffness to the (nearly) cable-taut position.

    Attributes:
        theta_deg: lever angle from the x axis [deg], decreasing from θ_i.
        lever_angle_deg: lever angle from the zero-stiffness configuration [deg] (DESIGN §2).
        deflection: cable deflection δ including stretch T/K_c [units].
        tension: cable tension T (dimensionless force, K_s·unit).
        stiffness: dT/dδ by second-order finite differences, one entry per point.
    """

    theta_deg: np.ndarray
    lever_angle_deg: np.ndarray
    deflection: np.ndarray
    tension: np.ndarray
    stiffness: np.ndarray

    def forward_stiffness(self) -> np.ndarray:
        """dT/dδ by forward differences (n - 1 entries), the thesis' ``dTdL``."""
        return np.diff(self.tension) / np.diff(self.deflection)


def taut_angle_deg(geometry: LeverGeometry) -> float:
    """Lever angle from the x axis [deg] at which the cable becomes straight (Fig. 12)."""
    ratio = (geometry.motor_radius + geometry.spring_radius) / geometry.lever_length
    if ratio >= 1.0:
        raise ModelError('lever_length', geometry.lever_length,
                         'no cable-taut position: motor_radius + spring_radius >= lever_length')
    return math.degrees(math.asin(-ratio))


def _crossed_tangent(radius_a: float, radius_b: float, offset: np.ndarray, lower: bool):
    """Unit normal n of the crossed tangent between two circles, offset = centre_b - centre_a.

    The tangent touches circle a at a + r_a n and circle b at b - r_b n (Crosstan.m);
    `lower` picks the tangent the thesis calls tb = 1.
    """
    distance = np.hypot(offset[0], offset[1])
    cos_alpha = (radius_a + radius_b) / distance
    alpha = np.arccos(cos_alpha)
    direction = np.arctan2(offset[1], offset[0]) + (-alpha if lower else alpha)
    return np.stack([np.cos(direction), np.sin(direction)]), distance


def lever_state(geometry: LeverGeometry, theta_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cable path length inside the mechanism and cable tension at lever angles θ.

    Args:
        geometry: the mechanism.
        theta_deg: lever angles from the x axis [deg], any shape.

    Returns:
        (path_length, tension) arrays of the shape of `theta_deg` (no cable stretch).

    Raises:
        ModelError: pulleys overlap, the force balance is singular or the cable has passed
            straight at some angle (the message names the parameter and the angle).
    """
    g = geometry
    theta_deg = np.asarray(theta_deg, dtype=float)
    theta = np.radians(theta_deg)
    center = g.lever_length * np.stack([np.cos(theta), np.sin(theta)])
    guide = np.array([1.0, -(g.motor_radius - g.guide_radius)]).reshape(2, *([1] * theta.ndim))

    n1, _ = _crossed_tangent(g.motor_radius, g.spring_radius, center, lower=True)
    to_guide = guide - center
    clearance = np.hypot(to_guide[0], to_guide[1]) - (g.spring_radius + g.guide_radius)
    if np.any(clearance <= 0.0):
        at = float(np.ravel(theta_deg)[np.argmin(np.ravel(clearance))])
        raise ModelError('guide_radius', g.guide_radius,
                         f'spring and guide pulleys overlap at lever angle {at:.4g} deg')
    n2, _ = _crossed_tangent(g.spring_radius, g.guide_radius, to_guide, lower=False)

    # Straight segments: B->C (motor to spring) and D->E (spring to guide).
    seg_motor = center - g.spring_radius * n1 - g.motor_radius * n1
    seg_guide = guide - g.guide_radius * n2 - (center + g.spring_radius * n2)
    len_motor = np.hypot(seg_motor[0], seg_motor[1])
    len_guide = np.hypot(seg_guide[0], seg_guide[1])

    # Wrap on the spring pulley: from the motor-side tangent point round to the guide side.
    left = np.arctan2(-n1[1], -n1[0])
    left = np.where(left < 0.0, left + 2 * np.pi, left)
    wrap = left - np.arctan2(n2[1], n2[0])
    if np.any(wrap < 0.0):
        at = float(np.ravel(theta_deg)[np.argmin(np.ravel(wrap))])
        raise ModelError('theta_deg', at, 'cable has passed straight: it no longer wraps the '
                         'spring pulley')
    # Wraps on motor and guide pulleys: from their bottom points (A, F) to the tangent points.
    motor_wrap = np.arctan2(np.abs(n1[0]), -n1[1])
    guide_wrap = np.arctan2(np.abs(n2[0]), n2[1])
    path = (g.spring_radius * wrap + len_motor + len_guide
            + g.motor_radius * motor_wrap + g.guide_radius * guide_wrap)

    # Force balance (Eq. 7): T (u1 + u2) + N n = -F_s u_s, solved by Cramer's rule.
    u1 = -seg_motor / len_motor
    u2 = seg_guide / len_guide
    th_i = math.radians(g.theta_i_deg)
    reach = g.lever_length + g.pretension + g.spring_length
    anchor = np.array([reach * math.cos(th_i), reach * math.sin(th_i)]).reshape(guide.shape)
    spring_vec = anchor - center
    spring_len = np.hypot(spring_vec[0], spring_vec[1])
    spring_force = g.spring_constant * (spring_len - g.spring_length)
    rhs = -spring_force * spring_vec / spring_len
    normal = -center / g.lever_length
    a11, a21 = u1[0] + u2[0], u1[1] + u2[1]
    det = a11 * normal[1] - normal[0] * a21
    if np.any(np.abs(det) < _SINGULAR_DET):
        at = float(np.ravel(theta_deg)[np.argmin(np.abs(np.ravel(det)))])
        raise ModelError('theta_deg', at, 'force balance is singular (cable and lever '
                         'directions are parallel)')
    tension = (rhs[0] * normal[1] - normal[0] * rhs[1]) / det
    return path, tension


def sweep_lever(geometry: LeverGeometry, n: int = 1000) -> LeverSweep:
    """Sweep the lever from θ_i to 2° short of the cable-taut angle in `n` equal steps.

    Raises:
        ModelError: degenerate geometry (see `lever_state`), or a tension that turns
            negative (the cable would have to push).
        ValueError: `n` < 3.
    """
    if n < 3:
        raise ValueError(f'n={n}: a sweep needs at least 3 points')
    theta_f = taut_angle_deg(geometry) + TAUT_MARGIN_DEG
    if theta_f >= geometry.theta_i_deg:
        raise ModelError('theta_i_deg', geometry.theta_i_deg,
                         f'must be above the cable-taut angle {theta_f:.4g} deg')
    theta_deg = np.linspace(geometry.theta_i_deg, theta_f, n)
    path, tension = lever_state(geometry, theta_deg)
    path0, _ = lever_state(geometry, np.array([geometry.theta_i_deg]))
    if np.any(tension < -1e-9):
        at = float(theta_deg[np.argmin(tension)])
        raise ModelError('theta_deg', at, f'cable tension {tension.min():.4g} < 0: the spring '
                         'pushes the cable (check theta_i_deg, pretension)')
    deflection = (path0[0] - path) + tension / geometry.cable_constant
    if np.any(np.diff(deflection) <= 0.0):
        raise ModelError('cable_constant', geometry.cable_constant,
                         'deflection does not grow along the sweep')
    stiffness = np.gradient(tension, deflection)
    return LeverSweep(theta_deg=theta_deg, lever_angle_deg=geometry.theta_i_deg - theta_deg,
                      deflection=deflection, tension=tension, stiffness=stiffness)
