"""C² interpolation through waypoints: quintic Hermite segments, vectorised.

Each segment matches position, velocity and acceleration at both of its knots, so the path
is twice continuously differentiable. Knot velocities are the caller's (a trajectory's
`velocities`) or, when absent, those of a C² cubic spline through the positions; knot
accelerations are those of that spline (or, with given velocities, their central
differences), zero at both ends.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from vsa_ros.model.splines import cubic_spline_slopes, hermite_coefficients

__all__ = ['QuinticPath', 'knot_derivatives', 'hermite_between']


def knot_derivatives(times_s: np.ndarray, positions: np.ndarray,
                     velocities: np.ndarray | None = None, *,
                     start_velocity: float | np.ndarray = 0.0
                     ) -> tuple[np.ndarray, np.ndarray]:
    """(velocity, acceleration) at each knot; the path starts at `start_velocity` and ends
    at rest unless `velocities` are given. `positions` may hold several paths, one per
    column (knots × paths; `start_velocity` then one per path): all solved at once."""
    t, p = np.asarray(times_s, float), np.asarray(positions, float)
    start = np.broadcast_to(np.asarray(start_velocity, float), p.shape[1:])
    if len(t) == 1:
        v0 = start if velocities is None else np.asarray(velocities, float)[0]
        return np.asarray(v0, float)[None, ...].copy(), np.zeros((1,) + p.shape[1:])
    if velocities is None:
        # The clamped cubic spline: its knot slopes, and at each inner knot the second
        # derivative of the piece that starts there (twice its square coefficient).
        v = cubic_spline_slopes(t, p, start, np.zeros_like(start))
        a = np.zeros_like(v)
        a[1:-1] = 2.0 * hermite_coefficients(t, p, v)[1, 1:]
        return v, a
    v = np.asarray(velocities, float)
    a = np.zeros_like(v)
    if len(t) > 2:
        span = (t[2:] - t[:-2]).reshape((-1,) + (1,) * (v.ndim - 1))
        a[1:-1] = (v[2:] - v[:-2]) / span
    return v, a


@dataclasses.dataclass(frozen=True)
class QuinticPath:
    """A C² path through knots (times strictly increasing) with given p, v, a at each."""

    times_s: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray

    @classmethod
    def through(cls, times_s, positions, velocities=None, *,
                start_velocity: float | np.ndarray = 0.0) -> QuinticPath:
        t, p = np.asarray(times_s, float), np.asarray(positions, float)
        v, a = knot_derivatives(t, p, velocities, start_velocity=start_velocity)
        return cls(t, p, v, a)

    @property
    def duration_s(self) -> float:
        return float(self.times_s[-1] - self.times_s[0])

    def __call__(self, t_s: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(position, velocity, acceleration) at times `t_s` (held at the ends outside);
        with several paths, samples × paths."""
        knots = self.times_s
        t = np.clip(np.asarray(t_s, float), knots[0], knots[-1])
        if len(knots) == 1:
            shape = np.shape(t) + self.positions.shape[1:]
            return (np.broadcast_to(self.positions[0], shape).copy(),
                    np.broadcast_to(self.velocities[0], shape).copy(), np.zeros(shape))
        i = np.clip(np.searchsorted(knots, t, side='right') - 1, 0, len(knots) - 2)
        h = knots[i + 1] - knots[i]
        s = (t - knots[i]) / h
        if self.positions.ndim == 2:            # one column per path
            h, s = h[..., None], s[..., None]
        p0, p1 = self.positions[i], self.positions[i + 1]
        v0, v1 = self.velocities[i] * h, self.velocities[i + 1] * h
        a0, a1 = self.accelerations[i] * h * h, self.accelerations[i + 1] * h * h
        # Quintic in s with p(0), p'(0), p''(0), p(1), p'(1), p''(1): c0 + c1 s + ... + c5 s⁵.
        c3 = 10 * (p1 - p0) - 6 * v0 - 4 * v1 - 1.5 * a0 + 0.5 * a1
        c4 = -15 * (p1 - p0) + 8 * v0 + 7 * v1 + 1.5 * a0 - a1
        c5 = 6 * (p1 - p0) - 3 * (v0 + v1) - 0.5 * (a0 - a1)
        c2 = 0.5 * a0
        pos = p0 + s * (v0 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
        vel = v0 + s * (2 * c2 + s * (3 * c3 + s * (4 * c4 + s * 5 * c5)))
        acc = 2 * c2 + s * (6 * c3 + s * (12 * c4 + s * 20 * c5))
        return pos, vel / h, acc / (h * h)


def hermite_between(p0, p1, v0, v1, s: float, h: float):
    """Cubic Hermite between two samples h apart (values p, rates v; arrays allowed) at the
    fraction s of the way: (value, rate)."""
    m0, m1 = v0 * h, v1 * h
    s2, s3 = s * s, s * s * s
    pos = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1 + \
        (s3 - s2) * m1
    vel = ((6 * s2 - 6 * s) * p0 + (3 * s2 - 4 * s + 1) * m0 + (-6 * s2 + 6 * s) * p1 +
           (3 * s2 - 2 * s) * m1) / h
    return pos, vel
