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
           'as_sweep', 'save_path_csv', 'load_path_csv', 'radius_limits', 'ENDINGS']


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
        ended_by: why it ended (one of ENDINGS): the solve lost T = δ² ('tracking lost'),
            a collision constraint stopped it, the failures had mixed reasons ('step
            floor'), or `max_points` was reached.
    """

    radius: np.ndarray
    theta_deg: np.ndarray
    deflection: np.ndarray
    tension: np.ndarray
    objective: float
    steps: int
    halvings: int
    ended_by: str = 'step floor'


def _slot_point(g: LeverGeometry, radius: float, theta_deg: float, nx: float, ny: float
                ) -> tuple[float, float] | None:
    """`slot_state` for one point in plain floats (the path generation's hot path: numpy
    on one-element arrays costs ten times more); None where pulleys would overlap or the
    balance is singular. Kept equal to `slot_state` by a test."""
    theta = math.radians(theta_deg)
    cos_t, sin_t = math.cos(theta), math.sin(theta)
    cx, cy = radius * cos_t, radius * sin_t
    r_ms, r_sg = g.motor_radius + g.spring_radius, g.spring_radius + g.guide_radius
    if radius <= r_ms:
        return None
    dir1 = theta - math.acos(r_ms / radius)
    len_motor = math.sqrt(radius * radius - r_ms * r_ms)
    ox, oy = 1.0 - cx, -(g.motor_radius - g.guide_radius) - cy
    dist_sq = ox * ox + oy * oy
    if dist_sq <= r_sg * r_sg:
        return None
    len_guide = math.sqrt(dist_sq - r_sg * r_sg)
    n2x = (ox * r_sg - oy * len_guide) / dist_sq
    n2y = (oy * r_sg + ox * len_guide) / dist_sq
    dir2 = math.atan2(n2y, n2x)
    left = dir1 + math.pi
    wrap = left + (2 * math.pi if left < 0.0 else 0.0) - dir2
    motor_wrap = abs((dir1 + 1.5 * math.pi) % (2 * math.pi) - math.pi)
    guide_wrap = abs((dir2 + 0.5 * math.pi) % (2 * math.pi) - math.pi)
    path = (g.spring_radius * wrap + len_motor + len_guide
            + g.motor_radius * motor_wrap + g.guide_radius * guide_wrap)
    n1x, n1y = math.cos(dir1), math.sin(dir1)
    a11, a21 = n1y + n2y, -n1x - n2x
    th_i = math.radians(g.theta_i_deg)
    reach = g.lever_length + g.pretension + g.spring_length
    sx, sy = reach * math.cos(th_i) - cx, reach * math.sin(th_i) - cy
    spring_len = math.hypot(sx, sy)
    force = -g.spring_constant * (spring_len - g.spring_length) / spring_len
    det = a11 * ny - nx * a21
    if abs(det) < 1e-12:
        return None
    return path, force * (sx * ny - nx * sy) / det


def _point(g: LeverGeometry, r: float, th: float, prev: tuple[float, float]
           ) -> tuple[float, float] | None:
    """(path incl. stretch, tension) at one candidate point, normal from `prev`; None
    where the statics have no answer."""
    pr, pth = prev
    px, py = pr * math.cos(math.radians(pth)), pr * math.sin(math.radians(pth))
    x, y = r * math.cos(math.radians(th)), r * math.sin(math.radians(th))
    dx, dy = x - px, y - py
    norm = math.hypot(dx, dy)
    if norm == 0.0:
        nx, ny = -math.cos(math.radians(th)), -math.sin(math.radians(th))
    else:
        nx, ny = dy / norm, -dx / norm
    state = _slot_point(g, r, th, nx, ny)
    if state is None:
        return None
    path, tension = state
    return path - tension / g.cable_constant, tension


#: Why a path ended (`SlotPath.ended_by`).
ENDINGS = ('tracking lost', 'motor-pulley clearance', 'guide-pulley clearance', 'step floor',
           'point limit')
#: Appendix A's collision constraints (A·x ≤ b): R_M + R_S − R ≤ −0.1 and
#: R_S + R_G + R·cos θ ≤ 0.95, on every path point; and K_c ≥ 10 K_s.
MOTOR_CLEARANCE, GUIDE_LIMIT, CABLE_FACTOR = 0.1, 0.95, 10.0


def radius_limits(g: LeverGeometry, theta_deg: float) -> tuple[float, float]:
    """(least, greatest) slot radius at θ that keeps the slot pulley clear of the motor and
    guide pulleys (Appendix A's A·x ≤ b; the greatest is inf where cos θ ≤ 0)."""
    low = g.motor_radius + g.spring_radius + MOTOR_CLEARANCE
    c = math.cos(math.radians(theta_deg))
    high = (GUIDE_LIMIT - g.spring_radius - g.guide_radius) / c if c > 0 else math.inf
    return low, high


def generate_path(g: LeverGeometry, *, first_step: float = 1e-3, min_step: float = 1e-10,
                  accept: float = 1e-10, max_points: int = 20000,
                  radius_window: float = 0.02, constraints: bool = True,
                  anchor_offset_deg: float = 0.0) -> SlotPath:
    """Grow the slot path that makes T follow δ² exactly, for as long as possible.

    Each step asks for δ + step and T = (δ + step)²; the next (R, θ) is solved (Newton in a
    box: R within ±`radius_window` of the last point and, with `constraints`, within the
    collision limits of `radius_limits`; θ not increasing) with the slot normal from the
    last point to the new one. A step whose squared error exceeds `accept` is halved; the
    path ends when the step falls below `min_step`, and says why (`ended_by`).
    `anchor_offset_deg` moves the spring anchor off the θ_i line (the Appendix A listing
    read literally, `theta_i = x0(6) - 3`: −3), for comparison only.

    Raises:
        ModelError: the zero-stiffness configuration itself is invalid, or (with
            `constraints`) the cable is less than 10× as stiff as the spring.
    """
    if constraints and g.cable_constant < CABLE_FACTOR * g.spring_constant:
        raise ModelError('cable_constant', g.cable_constant, f'must be at least '
                         f'{CABLE_FACTOR:g} x spring_constant = '
                         f'{CABLE_FACTOR * g.spring_constant:g} (Appendix A)')
    start_theta = g.theta_i_deg
    if anchor_offset_deg:
        g = dataclasses.replace(g, theta_i_deg=g.theta_i_deg + anchor_offset_deg)
    zero_normal = np.array([[-math.cos(math.radians(start_theta))],
                            [-math.sin(math.radians(start_theta))]])
    path0, _ = slot_state(g, np.array([g.lever_length]), np.array([start_theta]),
                          zero_normal)
    length0 = float(path0[0])
    radii, thetas, deflections, tensions = [g.lever_length], [start_theta], [0.0], [0.0]
    step, deflection, halvings = first_step, 0.0, 0
    guess = (g.lever_length, start_theta - 0.5)
    ended_by, jac = 'step floor', None
    if constraints:
        low, high = radius_limits(g, start_theta)
        if not low <= g.lever_length <= high:
            ended_by = 'motor-pulley clearance' if g.lever_length < low else \
                'guide-pulley clearance'
            step = 0.0
    reasons: list[str] = []
    while step > min_step:
        if len(radii) >= max_points:
            ended_by = 'point limit'
            break
        want = deflection + step
        prev = (radii[-1], thetas[-1])
        window = ((prev[0] - radius_window, -89.0), (prev[0] + radius_window, prev[1] - 1e-9))
        clear = radius_limits(g, prev[1]) if constraints else (-math.inf, math.inf)
        box = ((max(window[0][0], clear[0]), -89.0), (min(window[1][0], clear[1]),
                                                       prev[1] - 1e-9))
        solved = _solve_point(g, want, prev, length0, guess, box, accept, jac)
        if solved.ok:
            r, th = solved.x
            guess = (2 * r - prev[0], 2 * th - prev[1])      # extrapolate the next point
            jac = solved.jacobian                            # reused at the next point
            radii.append(r)
            thetas.append(th)
            deflection = want
            deflections.append(deflection)
            tensions.append(solved.tension)
            reasons.clear()
        else:
            step *= 0.5
            halvings += 1
            guess = (prev[0], prev[1] - 1e-3)
            jac = None
            reasons.append(_why_not(g, want, prev, length0, guess, window, box, clear,
                                    accept))
    if reasons:
        # the failures since the last accepted point ended it: one reason, or several
        ended_by = reasons[-1] if len(set(reasons[-4:])) == 1 else 'step floor'
    return SlotPath(np.array(radii), np.array(thetas), np.array(deflections),
                    np.array(tensions), deflection, len(radii) - 1, halvings, ended_by)


def _why_not(g: LeverGeometry, want: float, prev, length0: float, guess, window, box,
             clear: tuple[float, float], accept: float) -> str:
    """Why a point was not found: a collision limit (without it the solve heads beyond
    the limit) or 'tracking lost' (T = δ² cannot be met within the step's window)."""
    if box == window:
        return 'tracking lost'
    r = _solve_point(g, want, prev, length0, guess, window, accept, None).x[0]
    return 'motor-pulley clearance' if r < clear[0] else \
        'guide-pulley clearance' if r > clear[1] else 'tracking lost'


@dataclasses.dataclass(frozen=True)
class _Solved:
    ok: bool
    x: tuple[float, float]
    tension: float
    jacobian: tuple[float, float, float, float] | None


def _solve_point(g: LeverGeometry, want: float, prev: tuple[float, float], length0: float,
                 guess: tuple[float, float], box, accept: float,
                 jac: tuple[float, float, float, float] | None, iterations: int = 25,
                 h: float = 1e-7) -> _Solved:
    """2-D Newton for (R, θ) with T = want² and travel = want, in plain floats, kept in
    `box`; the Jacobian (forward differences) is reused from the last point while it
    makes progress, and rebuilt when it stops doing so."""
    (r_lo, t_lo), (r_hi, t_hi) = box

    def residual(r: float, t: float):
        state = _point(g, r, t, prev)
        if state is None:
            return None
        length, tension = state
        return tension - want * want, (length0 - length) - want, tension

    def fd_jacobian(r: float, t: float, f):
        cols = []
        for dr, dt in ((h if r + h <= r_hi else -h, 0.0), (0.0, h if t + h <= t_hi else -h)):
            g2 = residual(r + dr, t + dt)
            if g2 is None:
                return None
            d = dr or dt
            cols.append(((g2[0] - f[0]) / d, (g2[1] - f[1]) / d))
        return cols[0][0], cols[1][0], cols[0][1], cols[1][1]

    r = min(max(guess[0], r_lo), r_hi)
    t = min(max(guess[1], t_lo), t_hi)
    f = residual(r, t)
    if f is None:
        return _Solved(False, (r, t), 0.0, None)
    fresh = jac is None
    if fresh:
        jac = fd_jacobian(r, t, f)
    for _ in range(iterations):
        err = f[0] * f[0] + f[1] * f[1]
        if err <= accept:
            return _Solved(True, (r, t), f[2], jac)
        if jac is None:
            break
        a, b, c, d = jac
        det = a * d - b * c
        if det == 0.0:
            break
        dr = -(d * f[0] - b * f[1]) / det
        dt = -(-c * f[0] + a * f[1]) / det
        moved = None
        for scale in (1.0, 0.5):
            r_new = min(max(r + scale * dr, r_lo), r_hi)
            t_new = min(max(t + scale * dt, t_lo), t_hi)
            f_new = residual(r_new, t_new)
            if f_new is not None and f_new[0] ** 2 + f_new[1] ** 2 < err:
                moved = r_new, t_new, f_new
                break
        if moved is None:
            if fresh:
                break
            jac, fresh = fd_jacobian(r, t, f), True        # stale Jacobian: rebuild it
            continue
        r, t, f = moved
        if f[0] * f[0] + f[1] * f[1] > 1e-4 * err:         # converging slowly: rebuild
            jac, fresh = fd_jacobian(r, t, f), True
        else:
            fresh = False
    return _Solved(f[0] * f[0] + f[1] * f[1] <= accept, (r, t), f[2], jac)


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
