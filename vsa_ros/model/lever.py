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
        stiffness: dT/dδ by central differences (one-sided at the ends), one per point.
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


def lever_state(geometry: LeverGeometry, theta_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cable path length inside the mechanism and cable tension at lever angles θ.

    Crossed tangents as in Crosstan.m: between circles a and b (offset = b − a) the cable
    touches a at a + r_a n and b at b − r_b n, where n is at angle
    atan2(offset) ∓ acos((r_a + r_b) / |offset|); here evaluated with angle sums.

    Args:
        geometry: the mechanism.
        theta_deg: lever angles from the x axis [deg], in (-180, 180], any shape.

    Returns:
        (path_length, tension) arrays of the shape of `theta_deg` (no cable stretch).

    Raises:
        ModelError: pulleys overlap, the force balance is singular or the cable has passed
            straight at some angle (the message names the parameter and the angle).
    """
    g = geometry
    theta_deg = np.asarray(theta_deg, dtype=float)
    theta = np.radians(theta_deg)
    cos_t, sin_t = np.cos(theta), np.sin(theta)
    r_ms, r_sg = g.motor_radius + g.spring_radius, g.spring_radius + g.guide_radius

    # Motor -> spring pulley (the thesis' tb = 1 tangent). The centre distance is R_i
    # throughout, so n1 is the lever direction turned back by a constant α1.
    cos_a1 = r_ms / g.lever_length
    dir1 = theta - math.acos(cos_a1)
    len_motor = math.sqrt(g.lever_length ** 2 - r_ms ** 2)

    # Spring -> guide pulley (tb = 0 tangent): n2 is the centre line turned on by α2,
    # written with angle sums: n2 = (o r + perp(o) len) / |o|², perp(o) = (-o_y, o_x).
    ox = 1.0 - g.lever_length * cos_t
    oy = -(g.motor_radius - g.guide_radius) - g.lever_length * sin_t
    dist_sq = ox * ox + oy * oy
    if dist_sq.min() <= r_sg * r_sg:
        at = float(np.ravel(theta_deg)[np.argmin(np.ravel(dist_sq))])
        raise ModelError('guide_radius', g.guide_radius,
                         f'spring and guide pulleys overlap at lever angle {at:.4g} deg')
    len_guide = np.sqrt(dist_sq - r_sg * r_sg)
    n2x = (ox * r_sg - oy * len_guide) / dist_sq
    n2y = (oy * r_sg + ox * len_guide) / dist_sq
    dir2 = np.arctan2(n2y, n2x)                      # in (-π, π]

    # Wrap on the spring pulley: from the motor-side tangent point (at dir1 + π, taken in
    # [0, 2π)) back to the guide-side one (at dir2).
    left = dir1 + np.pi
    wrap = left + (2 * np.pi) * (left < 0.0) - dir2
    if wrap.min() < 0.0:
        at = float(np.ravel(theta_deg)[np.argmin(np.ravel(wrap))])
        raise ModelError('theta_deg', at, 'cable has passed straight: it no longer wraps the '
                         'spring pulley')
    # Wraps on motor and guide pulleys from their bottom points (A, F) to the tangent points:
    # the unsigned angle between n1 and straight down, and between n2 and straight up.
    motor_wrap = np.abs(np.mod(dir1 + 1.5 * np.pi, 2 * np.pi) - np.pi)
    guide_wrap = np.abs(np.mod(dir2 + 0.5 * np.pi, 2 * np.pi) - np.pi)
    path = (g.spring_radius * wrap + len_motor + len_guide
            + g.motor_radius * motor_wrap + g.guide_radius * guide_wrap)

    # Force balance (Eq. 7): T (u1 + u2) + N n = -F_s u_s, n = -(cos θ, sin θ) the lever.
    # The cable pulls along the tangents, u1 = (n1_y, -n1_x) and u2 = (n2_y, -n2_x);
    # Cramer's rule for T then needs only n1·n = -cos α1 and n2·n.
    th_i = math.radians(g.theta_i_deg)
    reach = g.lever_length + g.pretension + g.spring_length   # pivot to spring anchor
    cos_d = math.cos(th_i) * cos_t + math.sin(th_i) * sin_t   # cos(θ_i - θ)
    sin_d = math.sin(th_i) * cos_t - math.cos(th_i) * sin_t   # sin(θ_i - θ)
    spring_len = np.sqrt(reach * reach + g.lever_length ** 2
                         - 2.0 * reach * g.lever_length * cos_d)
    det = cos_a1 + n2x * cos_t + n2y * sin_t
    if np.abs(det).min() < _SINGULAR_DET:
        at = float(np.ravel(theta_deg)[np.argmin(np.abs(np.ravel(det)))])
        raise ModelError('theta_deg', at, 'force balance is singular (cable and lever '
                         'directions are parallel)')
    spring_force = g.spring_constant * (spring_len - g.spring_length)
    tension = spring_force * reach * sin_d / (spring_len * det)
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
    theta_deg = geometry.theta_i_deg + (theta_f - geometry.theta_i_deg) / (n - 1) * np.arange(n)
    path, tension = lever_state(geometry, theta_deg)   # theta_deg[0] is θ_i: path[0] = L_0
    if tension.min() < -1e-9:
        at = float(theta_deg[np.argmin(tension)])
        raise ModelError('theta_deg', at, f'cable tension {tension.min():.4g} < 0: the spring '
                         'pushes the cable (check theta_i_deg, pretension)')
    deflection = (path[0] - path) + tension / geometry.cable_constant
    if (deflection[1:] <= deflection[:-1]).any():
        raise ModelError('cable_constant', geometry.cable_constant,
                         'deflection does not grow along the sweep')
    stiffness = np.empty_like(tension)
    stiffness[1:-1] = (tension[2:] - tension[:-2]) / (deflection[2:] - deflection[:-2])
    stiffness[0] = (tension[1] - tension[0]) / (deflection[1] - deflection[0])
    stiffness[-1] = (tension[-1] - tension[-2]) / (deflection[-1] - deflection[-2])
    return LeverSweep(theta_deg=theta_deg, lever_angle_deg=geometry.theta_i_deg - theta_deg,
                      deflection=deflection, tension=tension, stiffness=stiffness)
