"""The kernel of the inverse problem: a joint's own two cables, given what they must hold.

Once the links' weight, the known load and the distal cables crossing a joint are known
(`vsa_ros.model.coupled`), its own two cables must give

    T(δ_u) − T(δ_l) = D        T'(δ_u) + T'(δ_l) = S

(D [N]: the tension difference that holds the torque, S [N/m]: the stiffness the request
leaves to them), both taut and within the lever-angle limit: 0 ≤ δ ≤ limit. For the ideal
T = K δ² this is the thesis' Eq. 4 in closed form (δ_u + δ_l = S / 2K, δ_u − δ_l =
D / (K (δ_u + δ_l))), which starts a 2-D Newton on the lever curve. Where Newton does not
settle (near a band's edges) a bracketed 1-D search on the loaded cable finishes: the
torque balance fixes the other cable, and S(δ_loaded) runs from the band's lower edge (the
other cable just taut, δ = 0) to its upper one (the loaded cable at the limit). The edges
themselves are solutions. `balance` takes many balances of one curve at once: a few as
plain floats (a setpoint: about 10 µs each), many as arrays (a trajectory's samples).
"""

from __future__ import annotations

from bisect import bisect_right
import math

import numpy as np

from vsa_ros.model.curve import MechanismCurve
from vsa_ros.model.roots import brentq

__all__ = ['balance', 'band', 'ideal_balance']

_NEWTON_ITERATIONS = 30
_TOL = 1e-12          # relative, on Newton's residuals
_EDGE_TOL = 1e-9      # relative, on S: a request this close to a band's edge is the edge
_TAUT_M = 1e-12       # a cable just taut [m]
#: Up to this many balances go through the scalar path (numpy's overhead on small arrays
#: costs more than the floats' loop).
SCALAR_BALANCES = 4


def balance(curve: MechanismCurve, limit_m: float, d: np.ndarray, s: np.ndarray,
            out: np.ndarray, upper: slice, lower: slice) -> np.ndarray | None:
    """The balances (D [N], S [N/m], (samples, m) each) of cables on `curve` within
    `limit_m`, all at once, written into `out` (deflection [m], tension [N], slope [N/m]:
    its first three rows, (rows, samples, cables)) at the `upper` and `lower` cables'
    columns; 0 where there is none. Returns where a balance solved (None: all did)."""
    if d.size == 1:                           # a setpoint of one joint per curve
        one = _one(curve, limit_m, d.item(), s.item())
        if one is None:
            return np.zeros(d.shape, bool)
        u, lo = upper.start, lower.start
        out[0, 0, u], out[0, 0, lo], out[1, 0, u], out[1, 0, lo], out[2, 0, u], \
            out[2, 0, lo] = one
        return None
    if d.size <= SCALAR_BALANCES:
        rows = [_one(curve, limit_m, a, b) for a, b in zip(d.ravel().tolist(),
                                                           s.ravel().tolist(), strict=True)]
        values = np.array([r or (0.0,) * 6 for r in rows]).T.reshape((6, *d.shape))
        solved = None if None not in rows else \
            np.array([r is not None for r in rows]).reshape(d.shape)
    else:
        values = _newton_arrays(curve, limit_m, d, s)
        solved = values.pop()
        for index in zip(*np.nonzero(~solved), strict=True):
            one = _one(curve, limit_m, float(d[index]), float(s[index]))
            if one is not None:
                for column, value in zip(values, one, strict=True):
                    column[index] = value
                solved[index] = True
        solved = None if solved.all() else solved
        values = np.array(values)
    out[:3, :, upper], out[:3, :, lower] = values[0::2], values[1::2]
    return solved


def band(curve: MechanismCurve, limit_m: float, d: float) -> tuple[float, float] | None:
    """(least, greatest) S [N/m] two cables holding the tension difference `d` [N] can
    give: the other cable just taut, or the loaded one at the limit (None: `d` needs more
    than the limit's tension)."""
    loaded = _deflection_at(curve, limit_m, abs(d))
    if loaded is None:
        return None
    top = curve.values(limit_m)
    other = _deflection_at(curve, limit_m, top[0] - abs(d)) or 0.0
    return curve.values(loaded)[1] + curve.values(0.0)[1], top[1] + curve.values(other)[1]


def _one(curve: MechanismCurve, limit_m: float, d: float, s: float):
    """One balance as floats: (δ_u, δ_l, T_u, T_l, T'_u, T'_l), or None where there is
    none (non-finite, or outside the band)."""
    if not (math.isfinite(d) and math.isfinite(s)):
        return None
    return _newton(curve, limit_m, d, s) or _bracketed(curve, limit_m, d, s)


def ideal_balance(curve: MechanismCurve, d, s):
    """(δ_u, δ_l) [m] of the ideal cables T = K δ² (K of the design) in closed form, the
    thesis' Eq. 4; a negative one is a slack cable (the ideal joint cannot do it)."""
    k = curve.ideal_coefficient_n_per_m2
    total = s / (2.0 * k)
    return 0.5 * (total + d / (k * total)), 0.5 * (total - d / (k * total))


def _start(curve: MechanismCurve, d: np.ndarray, s: np.ndarray, limit_m: float):
    """Newton's start as `_newton` has it, kept inside (0, limit]."""
    slopes, deflections = curve.slope_inverse
    half = 0.5 * s
    mean = np.interp(half, slopes, deflections)
    split = 0.5 * d / np.maximum(half, 1e-9)
    return np.clip(mean + split, 1e-9, limit_m), np.clip(mean - split, 1e-9, limit_m)


def _newton(curve: MechanismCurve, limit_m: float, d: float, s: float):
    # The hot path of every setpoint, as plain floats: the spline from its table
    # (`_spline`, not MechanismCurve.values), clipping without min/max calls (half the time).
    knots, coeffs, last = curve.spline_table
    # Start: both cables at the deflection whose T' is S/2, split by D over that T'
    # (two Newton steps from there; five from the ideal model's answer).
    slopes, deflections = curve.slope_inverse
    half = 0.5 * s
    i = bisect_right(slopes, half) - 1
    i = len(slopes) - 2 if i > len(slopes) - 2 else (i if i > 0 else 0)
    rise = slopes[i + 1] - slopes[i]
    mean = deflections[i] + ((half - slopes[i]) * (deflections[i + 1] - deflections[i]) / rise
                             if rise > 0.0 else 0.0)
    split = 0.5 * d / (half if half > 1e-9 else 1e-9)
    d_u, d_l = mean + split, mean - split
    d_u = limit_m if d_u > limit_m else (d_u if d_u > 1e-9 else 1e-9)
    d_l = limit_m if d_l > limit_m else (d_l if d_l > 1e-9 else 1e-9)
    tol_t = _TOL * (d if d > 1.0 else (-d if d < -1.0 else 1.0))   # 1 N: D = 0 converges
    tol_s = _TOL * (s if s > 1.0 else 1.0)
    for _ in range(_NEWTON_ITERATIONS):
        t_u, k_u, c_u = _spline(knots, coeffs, last, d_u)
        t_l, k_l, c_l = _spline(knots, coeffs, last, d_l)
        f1, f2 = t_u - t_l - d, k_u + k_l - s
        if -tol_t <= f1 <= tol_t and -tol_s <= f2 <= tol_s:
            return d_u, d_l, t_u, t_l, k_u, k_l
        det = k_u * c_l + k_l * c_u
        if det == 0.0:
            return None
        d_u -= (f1 * c_l + k_l * f2) / det
        d_l -= (k_u * f2 - c_u * f1) / det
        d_u = limit_m if d_u > limit_m else (d_u if d_u > 1e-12 else 1e-12)
        d_l = limit_m if d_l > limit_m else (d_l if d_l > 1e-12 else 1e-12)
    return None


def _spline(knots, coeffs, last: int, x: float) -> tuple[float, float, float]:
    """(T, T', T'') at `x` from the curve's `spline_table`, as floats."""
    i = bisect_right(knots, x) - 1
    i = last if i > last else (i if i > 0 else 0)
    a3, a2, a1, a0 = coeffs[i]
    h = x - knots[i]
    return ((a3 * h + a2) * h + a1) * h + a0, (3 * a3 * h + 2 * a2) * h + a1, 6 * a3 * h + 2 * a2


def _newton_arrays(curve: MechanismCurve, limit_m: float, d: np.ndarray, s: np.ndarray):
    """`_newton` on arrays: [δ_u, δ_l, T_u, T_l, T'_u, T'_l, converged] (entries not
    converged are left for `_one`)."""
    d_u, d_l = _start(curve, d, s, limit_m)
    tol_t, tol_s = _TOL * np.maximum(np.abs(d), 1.0), _TOL * np.maximum(s, 1.0)
    shape, n = d.shape, d.size
    done = np.zeros(shape, bool)
    for _ in range(_NEWTON_ITERATIONS):
        t, k, c = curve.values_array(np.concatenate([d_u.ravel(), d_l.ravel()]))
        t_u, t_l = t[:n].reshape(shape), t[n:].reshape(shape)
        k_u, k_l = k[:n].reshape(shape), k[n:].reshape(shape)
        c_u, c_l = c[:n].reshape(shape), c[n:].reshape(shape)
        f1, f2 = t_u - t_l - d, k_u + k_l - s
        done = (np.abs(f1) <= tol_t) & (np.abs(f2) <= tol_s)
        if done.all():
            break
        det = k_u * c_l + k_l * c_u
        safe = np.where(det == 0.0, 1.0, det)
        d_u = np.where(done, d_u, np.clip(d_u - (f1 * c_l + k_l * f2) / safe, 1e-12, limit_m))
        d_l = np.where(done, d_l, np.clip(d_l - (k_u * f2 - c_u * f1) / safe, 1e-12, limit_m))
    keep = [np.where(done, x, 0.0) for x in (d_u, d_l, t_u, t_l, k_u, k_l)]
    return [*keep, done]


def _deflection_at(curve: MechanismCurve, limit_m: float, tension_n: float) -> float | None:
    """δ in [0, limit] with T(δ) = tension (safeguarded Newton), None above T(limit)."""
    if tension_n <= 0.0:
        return 0.0
    top = curve.values(limit_m)[0]
    if tension_n > top * (1 + _TOL):
        return None
    lo, hi = 0.0, limit_m
    x = min(math.sqrt(tension_n / curve.ideal_coefficient_n_per_m2), hi)
    for _ in range(60):
        t, k, _ = curve.values(x)
        err = t - tension_n
        if abs(err) <= 1e-12 * tension_n:
            break
        lo, hi = (x, hi) if err < 0 else (lo, x)
        step = x - err / k if k > 0 else -1.0
        x = step if lo < step < hi else 0.5 * (lo + hi)
    return x


def _bracketed(curve: MechanismCurve, limit_m: float, d: float, s: float):
    """The loaded cable's deflection by a bracketed root of S(δ_loaded) − s; at an edge,
    the edge."""
    values = curve.values
    low = _deflection_at(curve, limit_m, abs(d))
    if low is None:
        return None

    def pair(loaded: float) -> tuple:
        # At the lower edge a cable is just taut: δ = 0⁺, where T' is the curve's (at 0
        # it would read as slack, T' = 0); with D = 0 both are.
        loaded = max(loaded, _TAUT_M)
        t_a, k_a, _ = values(loaded)
        other = max(_deflection_at(curve, limit_m, max(t_a - abs(d), 0.0)) or 0.0, _TAUT_M)
        t_b, k_b, _ = values(other)
        a, b = (loaded, t_a, k_a), (other, t_b, k_b)
        (du, tu, ku), (dl, tl, kl) = (a, b) if d >= 0 else (b, a)
        return du, dl, tu, tl, ku, kl

    def residual(loaded: float) -> float:
        p = pair(loaded)
        return p[4] + p[5] - s

    tol = _EDGE_TOL * max(abs(s), 1.0)
    r_low, r_high = residual(low), residual(limit_m)
    if abs(r_low) <= tol:
        return pair(low)
    if abs(r_high) <= tol:
        return pair(limit_m)
    if r_low > 0 or r_high < 0:
        return None
    return pair(brentq(residual, low, limit_m, xtol=1e-15, rtol=1e-13))
