"""Piecewise cubics in numpy: the C² spline through a sweep, monotone (PCHIP) interpolants,
their evaluation and inverse. No scipy.

The model needs three interpolants and nothing else of scipy.interpolate, whose import
(with scipy.optimize behind it) took most of a second of CPU at the start of every
process that builds a model: every stack, client and experiment. They are the textbook
constructions scipy's `CubicSpline` and `PchipInterpolator` use (de Boor's not-a-knot or
clamped end conditions; Fritsch and Carlson's slopes with Moler's ends), built as cubic
Hermite segments, so their values agree with scipy's to rounding (tested against it).
"""

from __future__ import annotations

import bisect
import functools

import numpy as np

__all__ = ['PiecewiseCubic', 'cubic_spline', 'cubic_spline_slopes', 'hermite_coefficients',
           'pchip']


class PiecewiseCubic:
    """p(x) on knots x₀ < … < xₙ: on [xᵢ, xᵢ₊₁] the polynomial Σ c[k, i] (x − xᵢ)^(d−k)
    (highest power first, as scipy's PPoly holds it). Beyond the knots the end pieces
    continue.

    Args:
        knots: strictly increasing, n + 1 of them.
        coefficients: (degree + 1, n), highest power first.
    """

    def __init__(self, knots: np.ndarray, coefficients: np.ndarray) -> None:
        self.x = np.ascontiguousarray(knots, float)
        self.c = np.asarray(coefficients, float)
        if self.c.ndim != 2 or self.c.shape[1] != len(self.x) - 1:
            raise ValueError(f'coefficients of shape {self.c.shape} for {len(self.x)} knots')
        # Evaluation (the hot path): the inner knots pick each point's piece directly, the
        # end pieces taking what lies beyond; one contiguous row per power.
        self._inner = self.x[1:-1].copy()
        self._powers = [np.ascontiguousarray(row) for row in self.c]

    def __call__(self, x: np.ndarray | float) -> np.ndarray:
        """p at `x` (any shape) by Horner's rule on each point's piece."""
        at = np.asarray(x, float)
        i = np.searchsorted(self._inner, at, side='right')
        h = at - self.x[i]
        out = self._powers[0][i]
        for row in self._powers[1:]:
            out = out * h + row[i]
        return out

    def derivative(self) -> PiecewiseCubic:
        """p' (one degree less)."""
        degree = self.c.shape[0] - 1
        powers = np.arange(degree, 0, -1, dtype=float)[:, None]
        return PiecewiseCubic(self.x, self.c[:-1] * powers)

    def scaled(self, factor: float) -> PiecewiseCubic:
        """factor · p."""
        return PiecewiseCubic(self.x, self.c * factor)

    def inverse_rising(self, value: float) -> float:
        """The x in [x₀, xₙ] where a rising p reaches `value` (p(x₀) ≤ value ≤ p(xₙ)):
        the piece by bisection over the knots' values, then the root of that cubic."""
        at_knots = self._knot_values
        i = min(max(bisect.bisect_right(at_knots, value) - 1, 0), len(at_knots) - 2)
        coefficients = self.c[:, i].copy()
        coefficients[-1] -= value
        width = self.x[i + 1] - self.x[i]
        roots = np.roots(coefficients) if np.any(coefficients[:-1]) else np.array([0.0])
        real = roots[np.abs(roots.imag) <= 1e-9 * max(width, 1.0)].real
        inside = real[(real >= -1e-12 * width) & (real <= width * (1 + 1e-12))]
        h = inside.min() if inside.size else (0.0 if value <= at_knots[i] else width)
        return float(np.clip(self.x[i] + h, self.x[0], self.x[-1]))

    @functools.cached_property
    def _knot_values(self) -> list[float]:
        values = self.c[-1].tolist()
        values.append(float(self([self.x[-1]])[0]))
        return values


def hermite_coefficients(x: np.ndarray, y: np.ndarray, slopes: np.ndarray) -> np.ndarray:
    """Cubic coefficients (4, n, …) of the Hermite segments through (x, y) with `slopes`."""
    dx = np.diff(x).reshape((-1,) + (1,) * (y.ndim - 1))
    secant = np.diff(y, axis=0) / dx
    t = (slopes[:-1] + slopes[1:] - 2.0 * secant) / dx
    return np.stack([t / dx, (secant - slopes[:-1]) / dx - t, slopes[:-1], y[:-1]])


def cubic_spline_slopes(x: np.ndarray, y: np.ndarray, start_slope=None, end_slope=None
                        ) -> np.ndarray:
    """The knot slopes of the C² cubic spline through (x, y) (y: knots × columns allowed):
    each end clamped to its given slope, or not-a-knot where None (needs 4 knots or more;
    2 or more when both ends are clamped). The tridiagonal system is solved by the Thomas
    algorithm (its pivots are positive here, no row exchange is needed)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    n = len(x)
    if n < (2 if start_slope is not None and end_slope is not None else 4):
        raise ValueError(f'{n} knots: too few for this spline')
    shape = (-1,) + (1,) * (y.ndim - 1)
    dx = np.diff(x).reshape(shape)
    secant = np.diff(y, axis=0) / dx
    lower = np.zeros((n,) + (1,) * (y.ndim - 1))     # (i, i-1)
    diag, upper = np.zeros_like(lower), np.zeros_like(lower)
    rhs = np.zeros_like(y)
    lower[1:-1], diag[1:-1], upper[1:-1] = dx[1:], 2.0 * (dx[:-1] + dx[1:]), dx[:-1]
    rhs[1:-1] = 3.0 * (dx[1:] * secant[:-1] + dx[:-1] * secant[1:])
    if start_slope is None:
        d = x[2] - x[0]
        diag[0], upper[0] = dx[1], d
        rhs[0] = ((dx[0] + 2.0 * d) * dx[1] * secant[0] + dx[0] ** 2 * secant[1]) / d
    else:
        diag[0], rhs[0] = 1.0, start_slope
    if end_slope is None:
        d = x[-1] - x[-3]
        diag[-1], lower[-1] = dx[-2], d
        rhs[-1] = (dx[-1] ** 2 * secant[-2] + (2.0 * d + dx[-1]) * dx[-2] * secant[-1]) / d
    else:
        diag[-1], rhs[-1] = 1.0, end_slope
    return _thomas(lower, diag, upper, rhs)


def _thomas(lower: np.ndarray, diag: np.ndarray, upper: np.ndarray, rhs: np.ndarray
            ) -> np.ndarray:
    """x of the tridiagonal system (rows: lower·xᵢ₋₁ + diag·xᵢ + upper·xᵢ₊₁ = rhs)."""
    n = len(diag)
    if rhs.ndim == 1:               # plain floats: a loop of list arithmetic is fastest
        a, b, c, r = (v.ravel().tolist() for v in (lower, diag, upper, rhs))
        for i in range(1, n):
            w = a[i] / b[i - 1]
            b[i] -= w * c[i - 1]
            r[i] -= w * r[i - 1]
        out = [0.0] * n
        out[-1] = r[-1] / b[-1]
        for i in range(n - 2, -1, -1):
            out[i] = (r[i] - c[i] * out[i + 1]) / b[i]
        return np.array(out)
    b, r = diag.astype(float), rhs.astype(float)
    for i in range(1, n):
        w = lower[i] / b[i - 1]
        b[i] = b[i] - w * upper[i - 1]
        r[i] = r[i] - w * r[i - 1]
    out = np.empty_like(r)
    out[-1] = r[-1] / b[-1]
    for i in range(n - 2, -1, -1):
        out[i] = (r[i] - upper[i] * out[i + 1]) / b[i]
    return out


def cubic_spline(x: np.ndarray, y: np.ndarray, start_slope: float | None = None,
                 end_slope: float | None = None) -> PiecewiseCubic:
    """The C² cubic spline through (x, y) (1-D y; ends as `cubic_spline_slopes`)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    slopes = cubic_spline_slopes(x, y, start_slope, end_slope)
    return PiecewiseCubic(x, hermite_coefficients(x, y, slopes))


def pchip(x: np.ndarray, y: np.ndarray) -> PiecewiseCubic:
    """The monotone piecewise cubic through (x, y) (1-D): slopes by Fritsch and Carlson's
    weighted harmonic mean, 0 at a local extremum, one-sided three-point ends kept in
    shape (Moler); two knots give the straight line."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    h = np.diff(x)
    m = np.diff(y) / h
    if len(x) == 2:
        return PiecewiseCubic(x, hermite_coefficients(x, y, np.array([m[0], m[0]])))
    slopes = np.zeros_like(y)
    w1, w2 = 2.0 * h[1:] + h[:-1], h[1:] + 2.0 * h[:-1]
    flat = (np.sign(m[1:]) != np.sign(m[:-1])) | (m[1:] == 0.0) | (m[:-1] == 0.0)
    with np.errstate(divide='ignore', invalid='ignore'):
        mean = (w1 / m[:-1] + w2 / m[1:]) / (w1 + w2)
    slopes[1:-1] = np.where(flat, 0.0, 1.0 / np.where(flat, 1.0, mean))
    slopes[0] = _pchip_end(h[0], h[1], m[0], m[1])
    slopes[-1] = _pchip_end(h[-1], h[-2], m[-1], m[-2])
    return PiecewiseCubic(x, hermite_coefficients(x, y, slopes))


def _pchip_end(h0: float, h1: float, m0: float, m1: float) -> float:
    d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    if np.sign(d) != np.sign(m0):
        return 0.0
    if np.sign(m0) != np.sign(m1) and abs(d) > 3.0 * abs(m0):
        return 3.0 * m0
    return float(d)
