"""Slot mechanism (thesis §2.2.4, Appendix A): the spring pulley runs in a variable-radius
slot, path R(θ) in polar coordinates about the motor pulley centre.

`slot_state` is the statics at given pulley positions with the slot's normal taken from
the path (NormalVector.m: the path direction turned by −90°); with a constant radius it
is exactly the lever model. `generate_path` grows the path from the zero-stiffness
configuration, step by step, so that tension and cable length follow T = δ² (the
pseudocode of §2.2.4: halve the step when no next point matches, stop below a tolerance).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from vsa_ros.model.errors import ModelError
from vsa_ros.model.geometry import LeverGeometry

__all__ = ['slot_state', 'path_normals', 'SlotPath', 'generate_path', 'slot_sweep',
           'as_sweep', 'save_path_csv', 'load_path_csv']


def slot_state(g: LeverGeometry, radius, theta_deg, normal) -> tuple[np.ndarray, np.ndarray]:
    """Cable path length (no stretch) and tension with the pulley at (R, θ).

    Args:
        g: geometry (lever_length is R_i, the start radius; spring anchored from there).
        radius: R, motor centre to pulley centre [units], array.
        theta_deg: θ [deg], array of the same shape.
        normal: (2, ...) unit normals of the slot wall on the pulley (pointing at the
            reaction force direction).

    Raises:
        ModelError: pulleys overlap at some point, or the force balance is singular.
    """
    radius = np.asarray(radius, dtype=float)
    theta = np.radians(np.asarray(theta_deg, dtype=float))
    nx, ny = np.asarray(normal, dtype=float)
    cos_t, sin_t = np.cos(theta), np.sin(theta)
    cx, cy = radius * cos_t, radius * sin_t
    r_ms, r_sg = g.motor_radius + g.spring_radius, g.spring_radius + g.guide_radius
    if np.any(radius <= r_ms):
        raise ModelError('spring_radius', g.spring_radius, 'slot pulley meets the motor pulley')
    cos_a1 = r_ms / radius
    dir1 = theta - np.arccos(cos_a1)
    len_motor = np.sqrt(radius * radius - r_ms * r_ms)
    ox, oy = 1.0 - cx, -(g.motor_radius - g.guide_radius) - cy
    dist_sq = ox * ox + oy * oy
    if np.any(dist_sq <= r_sg * r_sg):
        raise ModelError('guide_radius', g.guide_radius, 'slot pulley meets the guide pulley')
    len_guide = np.sqrt(dist_sq - r_sg * r_sg)
    n2x = (ox * r_sg - oy * len_guide) / dist_sq
    n2y = (oy * r_sg + ox * len_guide) / dist_sq
    dir2 = np.arctan2(n2y, n2x)
    left = dir1 + np.pi
    wrap = left + (2 * np.pi) * (left < 0.0) - dir2
    motor_wrap = np.abs(np.mod(dir1 + 1.5 * np.pi, 2 * np.pi) - np.pi)
    guide_wrap = np.abs(np.mod(dir2 + 0.5 * np.pi, 2 * np.pi) - np.pi)
    path = (g.spring_radius * wrap + len_motor + len_guide
            + g.motor_radius * motor_wrap + g.guide_radius * guide_wrap)
    # Force balance T (u1 + u2) + N n = -F_s u_s; u1 = (n1_y, -n1_x), u2 = (n2_y, -n2_x).
    n1x, n1y = np.cos(dir1), np.sin(dir1)
    a11, a21 = n1y + n2y, -n1x - n2x
    th_i = math.radians(g.theta_i_deg)
    reach = g.lever_length + g.pretension + g.spring_length
    sx, sy = reach * math.cos(th_i) - cx, reach * math.sin(th_i) - cy
    spring_len = np.hypot(sx, sy)
    force = -g.spring_constant * (spring_len - g.spring_length) / spring_len
    det = a11 * ny - nx * a21
    if np.any(np.abs(det) < 1e-12):
        raise ModelError('path', 'normal', 'force balance is singular along the slot')
    tension = force * (sx * ny - nx * sy) / det
    return path, tension


def path_normals(radius: np.ndarray, theta_deg: np.ndarray) -> np.ndarray:
    """NormalVector.m along a polyline path: (point_k − point_{k−1}) turned by −90°.

    The first point gets the radial inward normal (the zero-stiffness configuration).
    """
    th = np.radians(theta_deg)
    x, y = radius * np.cos(th), radius * np.sin(th)
    dx, dy = np.diff(x), np.diff(y)
    length = np.hypot(dx, dy)
    normals = np.empty((2, radius.size))
    normals[:, 0] = -np.cos(th[0]), -np.sin(th[0])
    normals[0, 1:], normals[1, 1:] = dy / length, -dx / length
    return normals


@dataclasses.dataclass(frozen=True)
class SlotPath:
    """A generated slot path and what the mechanism does along it.

    Attributes:
        radius, theta_deg: polar path points, first = zero-stiffness configuration.
        deflection: cable deflection incl. stretch at each point [units].
        tension: cable tension at each point.
        objective: L*, the deflection tracked exactly (thesis: 1.1685 for Table 2).
        steps: accepted steps; halvings: failed attempts that halved the step.
    """

    radius: np.ndarray
    theta_deg: np.ndarray
    deflection: np.ndarray
    tension: np.ndarray
    objective: float
    steps: int
    halvings: int


def _point(g: LeverGeometry, r: float, th: float, prev: tuple[float, float]):
    """(path incl. stretch, tension) at one candidate point, normal from `prev`."""
    pr, pth = prev
    px, py = pr * math.cos(math.radians(pth)), pr * math.sin(math.radians(pth))
    x, y = r * math.cos(math.radians(th)), r * math.sin(math.radians(th))
    dx, dy = x - px, y - py
    norm = math.hypot(dx, dy)
    if norm == 0.0:
        normal = np.array([[-math.cos(math.radians(th))], [-math.sin(math.radians(th))]])
    else:
        normal = np.array([[dy / norm], [-dx / norm]])
    path, tension = slot_state(g, np.array([r]), np.array([th]), normal)
    return float(path[0]) - float(tension[0]) / g.cable_constant, float(tension[0])


def generate_path(g: LeverGeometry, *, first_step: float = 1e-3, min_step: float = 1e-10,
                  accept: float = 1e-10, max_points: int = 20000,
                  radius_window: float = 0.02) -> SlotPath:
    """Grow the slot path that makes T follow δ² exactly, for as long as possible.

    Each step asks for δ + step and T = (δ + step)²; the next (R, θ) is solved (bounded
    least squares, R within ±`radius_window` of the last point, θ not increasing) with the
    slot normal from the last point to the new one. A step whose squared error exceeds
    `accept` is halved; the path ends when the step falls below `min_step`.

    Raises:
        ModelError: the zero-stiffness configuration itself is invalid.
    """
    zero_normal = np.array([[-math.cos(math.radians(g.theta_i_deg))],
                            [-math.sin(math.radians(g.theta_i_deg))]])
    path0, _ = slot_state(g, np.array([g.lever_length]), np.array([g.theta_i_deg]),
                          zero_normal)
    length0 = float(path0[0])
    radii, thetas, deflections, tensions = [g.lever_length], [g.theta_i_deg], [0.0], [0.0]
    step, deflection, halvings = first_step, 0.0, 0
    guess = (g.lever_length, g.theta_i_deg - 0.5)
    while step > min_step and len(radii) < max_points:
        want = deflection + step
        prev = (radii[-1], thetas[-1])

        def residual(x, want=want, prev=prev):
            try:
                length, tension = _point(g, x[0], x[1], prev)
            except ModelError:
                return np.array([1e3, 1e3])
            return np.array([tension - want * want, (length0 - length) - want])

        low = (prev[0] - radius_window, -89.0)
        high = (prev[0] + radius_window, prev[1] - 1e-9)
        x, good = _newton(residual, guess, low, high, accept)
        if good:
            r, th = x
            guess = (2 * r - prev[0], 2 * th - prev[1])      # extrapolate the next point
            radii.append(r)
            thetas.append(th)
            deflection = want
            deflections.append(deflection)
            tensions.append(_point(g, r, th, prev)[1])
        else:
            step *= 0.5
            halvings += 1
            guess = (prev[0], prev[1] - 1e-3)
    return SlotPath(np.array(radii), np.array(thetas), np.array(deflections),
                    np.array(tensions), deflection, len(radii) - 1, halvings)


def _newton(residual, guess, low, high, accept: float, iterations: int = 25,
            h: float = 1e-7) -> tuple[tuple[float, float], bool]:
    """2-D Newton with forward-difference Jacobian, kept inside the box [low, high]."""
    x = np.clip(np.asarray(guess, dtype=float), low, high)
    f = residual(x)
    for _ in range(iterations):
        if float(f @ f) <= accept:
            return (float(x[0]), float(x[1])), True
        jac = np.empty((2, 2))
        for k in range(2):
            step = np.zeros(2)
            step[k] = h if x[k] + h <= high[k] else -h
            jac[:, k] = (residual(x + step) - f) / step[k]
        try:
            dx = np.linalg.solve(jac, -f)
        except np.linalg.LinAlgError:
            return (float(x[0]), float(x[1])), False
        x_new = np.clip(x + dx, low, high)
        f_new = residual(x_new)
        if float(f_new @ f_new) >= float(f @ f):           # no progress: damp once
            x_new = np.clip(x + 0.5 * dx, low, high)
            f_new = residual(x_new)
            if float(f_new @ f_new) >= float(f @ f):
                return (float(x[0]), float(x[1])), False
        x, f = x_new, f_new
    return (float(x[0]), float(x[1])), float(f @ f) <= accept


def slot_sweep(g: LeverGeometry, radius: np.ndarray, theta_deg: np.ndarray,
               normals: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(deflection incl. stretch, tension) along a given path (normals from the path)."""
    normals = path_normals(radius, theta_deg) if normals is None else normals
    path, tension = slot_state(g, radius, theta_deg, normals)
    return (path[0] - path) + tension / g.cable_constant, tension


def as_sweep(g: LeverGeometry, radius: np.ndarray, theta_deg: np.ndarray):
    """A `LeverSweep` of a slot path (lever angle = θ_i − θ, the slotted lever's reading),
    so the design figures and `MechanismCurve` take slots and levers alike."""
    from vsa_ros.model.lever import LeverSweep
    deflection, tension = slot_sweep(g, radius, theta_deg)
    if np.any(np.diff(deflection) <= 0):
        raise ModelError('path', 'deflection', 'does not grow along the path')
    stiffness = np.empty_like(tension)
    stiffness[1:-1] = (tension[2:] - tension[:-2]) / (deflection[2:] - deflection[:-2])
    stiffness[0] = (tension[1] - tension[0]) / (deflection[1] - deflection[0])
    stiffness[-1] = (tension[-1] - tension[-2]) / (deflection[-1] - deflection[-2])
    return LeverSweep(theta_deg=np.asarray(theta_deg, float),
                      lever_angle_deg=g.theta_i_deg - np.asarray(theta_deg, float),
                      deflection=deflection, tension=tension, stiffness=stiffness)


def save_path_csv(path: SlotPath, file) -> None:
    """Write radius, theta_deg, deflection, tension (one row per path point)."""
    np.savetxt(file, np.column_stack([path.radius, path.theta_deg, path.deflection,
                                      path.tension]), delimiter=',',
               header='radius,theta_deg,deflection,tension', comments='', fmt='%.12g')


def load_path_csv(file) -> tuple[np.ndarray, np.ndarray]:
    """(radius, theta_deg) of a path written by `save_path_csv`.

    Raises:
        ModelError: fewer than 3 points, or θ not strictly decreasing.
    """
    data = np.genfromtxt(file, delimiter=',', names=True)
    radius, theta = np.atleast_1d(data['radius']), np.atleast_1d(data['theta_deg'])
    if radius.size < 3:
        raise ModelError('path', str(file), f'{radius.size} points: need at least 3')
    if np.any(np.diff(theta) >= 0):
        raise ModelError('path', str(file), 'theta_deg must decrease along the path')
    return radius, theta
