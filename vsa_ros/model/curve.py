"""Smooth, SI evaluation of one mechanism for control: T(δ), T'(δ) and lever angle <-> δ.

Built once from a dense sweep (`vsa_ros.model.lever.sweep_lever`). T(δ) is a C² cubic
spline through the sweep so that T' (the stiffness the commander asks for) is the exact
derivative of the T the simulator applies. Lever angle <-> δ use monotone (PCHIP)
interpolants. Valid deflections are 0 ... `max_deflection_m`; below 0 the cable is slack
(T = T' = 0), above it the functions raise unless asked to extrapolate.
"""

from __future__ import annotations

import bisect
import functools

import numpy as np

from vsa_ros.model.errors import ModelError
from vsa_ros.model.geometry import LeverGeometry
from vsa_ros.model.lever import LeverSweep, sweep_lever
from vsa_ros.model.scaling import PhysicalScale, PROTOTYPE_SCALE
from vsa_ros.model.splines import cubic_spline, pchip

__all__ = ['MechanismCurve']

#: Sweep density used for control curves (the thesis uses 1000 for design).
CONTROL_SWEEP_POINTS = 2000
#: Points of the slope table of `slope_inverse`.
SLOPE_POINTS = 256
#: Points of the tension table of `tension_unchecked`.
TABLE_POINTS = 20001
#: Lever angles down to this much below 0 [rad] are read as 0 (sensor noise at the stop).
NEGATIVE_ANGLE_TOLERANCE_RAD = 0.05


class MechanismCurve:
    """Force-deflection curve of one lever mechanism in SI units.

    Args:
        sweep: a dimensionless sweep of the mechanism.
        geometry: the geometry the sweep came from (for the force unit).
        scale: model units -> SI.
    """

    def __init__(self, sweep: LeverSweep, geometry: LeverGeometry,
                 scale: PhysicalScale = PROTOTYPE_SCALE) -> None:
        unit_m = scale.unit_length_m
        force_n = scale.force_unit_n(geometry)
        deflection = sweep.deflection * unit_m
        tension = sweep.tension * force_n
        if np.any(np.diff(tension) <= 0.0):
            raise ModelError('geometry', 'sweep', 'tension does not rise monotonically with '
                             'deflection; the curve cannot be inverted for control')
        lever_rad = np.radians(sweep.lever_angle_deg)
        self.geometry = geometry
        self.scale = scale
        self.max_deflection_m = float(deflection[-1])
        self.max_lever_angle_rad = float(lever_rad[-1])
        self.motor_radius_m = geometry.motor_radius * unit_m
        self.ideal_coefficient_n_per_m2 = force_n / unit_m ** 2
        self._spline = cubic_spline(deflection, tension)
        self._d1 = self._spline.derivative()
        self._angle_of_deflection = pchip(deflection, lever_rad)
        self._deflection_of_angle = pchip(lever_rad, deflection)
        # Scalar fast path (the commander's per-setpoint solve): plain Python lists.
        self._knots = deflection.tolist()
        self._coeffs = self._spline.c.T.tolist()
        self._last = len(self._coeffs) - 1
        self._knot_array = np.ascontiguousarray(self._spline.x)
        self._coeff_rows = np.ascontiguousarray(self._spline.c.T)
        #: T [N] and T' [N/m] at the end of travel (past it the cable alone stretches).
        self._end_tension_n, self._end_slope_n_per_m, _ = self.values(self.max_deflection_m)
        self._table: tuple[np.ndarray, np.ndarray] | None = None

    @classmethod
    def from_geometry(cls, geometry: LeverGeometry, scale: PhysicalScale = PROTOTYPE_SCALE,
                      n: int = CONTROL_SWEEP_POINTS) -> MechanismCurve:
        """Sweep `geometry` densely and build its curve."""
        return cls(sweep_lever(geometry, n), geometry, scale)

    def rescaled(self, scale: PhysicalScale) -> MechanismCurve:
        """This mechanism with other springs (`scale` of the same unit length): the
        tension and its slopes times the ratio of the force units, the lever-angle maps
        shared. A fit's Jacobian steps the spring rate at every evaluation, and a fresh
        sweep and its splines cost milliseconds; this costs a copy of the coefficients.

        Raises:
            ValueError: `scale` has another unit length (the deflections would change).
        """
        if scale.unit_length_mm != self.scale.unit_length_mm:
            raise ValueError(f'unit_length_mm={scale.unit_length_mm}: a rescaled curve keeps '
                             f'its unit length ({self.scale.unit_length_mm})')
        ratio = scale.force_unit_n(self.geometry) / self.scale.force_unit_n(self.geometry)
        new = object.__new__(MechanismCurve)
        new.__dict__.update({k: v for k, v in self.__dict__.items()
                             if k not in ('slope_inverse', '_table')})    # (derived, lazy)
        new.scale, new._table = scale, None
        new.ideal_coefficient_n_per_m2 = self.ideal_coefficient_n_per_m2 * ratio
        new._spline = self._spline.scaled(ratio)
        new._d1 = new._spline.derivative()
        new._coeff_rows = np.ascontiguousarray(new._spline.c.T)
        new._coeffs = new._coeff_rows.tolist()
        new._end_tension_n = self._end_tension_n * ratio
        new._end_slope_n_per_m = self._end_slope_n_per_m * ratio
        return new

    # -- vectorised -------------------------------------------------------------------
    def tension(self, deflection_m: np.ndarray, *, extrapolate: bool = False) -> np.ndarray:
        """Cable tension T(δ) [N]; 0 where slack (δ ≤ 0).

        Raises:
            ModelError: δ above `max_deflection_m` (unless `extrapolate`, which continues
                linearly with the end slope: the lever at its stop, only the cable stretching).
        """
        d = self._checked(deflection_m, extrapolate)
        inside = np.clip(d, 0.0, self.max_deflection_m)
        t = np.where(d > 0.0, self._spline(inside), 0.0)
        beyond = d > self.max_deflection_m
        if np.any(beyond):
            t = np.where(beyond, self._end_tension_n + self._end_slope_n_per_m
                         * (d - self.max_deflection_m), t)
        return t

    def stiffness(self, deflection_m: np.ndarray, *, extrapolate: bool = False) -> np.ndarray:
        """dT/dδ [N/m]; 0 where slack."""
        d = self._checked(deflection_m, extrapolate)
        inside = np.clip(d, 0.0, self.max_deflection_m)
        k = np.where(d > 0.0, self._d1(inside), 0.0)
        return np.where(d > self.max_deflection_m, self._end_slope_n_per_m, k)

    def lever_angle(self, deflection_m: np.ndarray, *, extrapolate: bool = False) -> np.ndarray:
        """Lever angle from the zero-stiffness configuration [rad]; 0 where slack."""
        d = self._checked(deflection_m, extrapolate)
        inside = np.clip(d, 0.0, self.max_deflection_m)
        return np.where(d > 0.0, self._angle_of_deflection(inside), 0.0)

    def deflection_from_lever_angle(self, lever_angle_rad: np.ndarray) -> np.ndarray:
        """Inverse of `lever_angle`: δ [m] for a measured lever angle.

        Raises:
            ModelError: an angle is not finite, below -`NEGATIVE_ANGLE_TOLERANCE_RAD`
                (smaller negative readings, noise or offset at the zero-stiffness stop, read
                as 0) or past the cable-taut angle.
        """
        a = np.asarray(lever_angle_rad, dtype=float)
        if not np.all(np.isfinite(a)):
            raise ModelError('lever_angle', _first(a, ~np.isfinite(a)), 'not a finite number')
        top = self.max_lever_angle_rad + 1e-9
        low = -NEGATIVE_ANGLE_TOLERANCE_RAD
        if np.any(a < low) or np.any(a > top):
            bad = (a < low) | (a > top)
            raise ModelError('lever_angle', _first(a, bad), f'outside 0 ... '
                             f"{self.max_lever_angle_rad:.4g} rad (the mechanism's travel)")
        return self._deflection_of_angle(np.clip(a, 0.0, self.max_lever_angle_rad))

    # -- scalar fast path -------------------------------------------------------------
    @functools.cached_property
    def slope_inverse(self) -> tuple[list[float], list[float]]:
        """(T' [N/m], δ [m]) at `SLOPE_POINTS` deflections over the travel, T' made
        non-decreasing (a pretensioned spring's dips a little near 0): δ(T') by
        interpolation, a solver's start."""
        grid = np.linspace(0.0, self.max_deflection_m, SLOPE_POINTS)
        return np.maximum.accumulate(self._d1(grid)).tolist(), grid.tolist()

    @property
    def spline_table(self) -> tuple[list[float], list[list[float]], int]:
        """(knots, each interval's cubic coefficients (highest first), the last interval):
        for code that evaluates the spline inline in a hot loop, as `values` does."""
        return self._knots, self._coeffs, self._last

    def values(self, deflection_m: float) -> tuple[float, float, float]:
        """(T, T', T'') at one deflection in [0, max_deflection_m]; no checks (hot path)."""
        i = min(max(bisect.bisect_right(self._knots, deflection_m) - 1, 0), self._last)
        c3, c2, c1, c0 = self._coeffs[i]
        h = deflection_m - self._knots[i]
        return (((c3 * h + c2) * h + c1) * h + c0, (3 * c3 * h + 2 * c2) * h + c1,
                6 * c3 * h + 2 * c2)

    def values_array(self, deflection_m: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                              np.ndarray]:
        """`values` for an array of deflections in [0, max_deflection_m]; no checks."""
        d = np.asarray(deflection_m, float)
        knots = self._knot_array
        i = np.searchsorted(knots, d, side='right') - 1
        np.minimum(np.maximum(i, 0, out=i), self._last, out=i)
        c3, c2, c1, c0 = self._coeff_rows[i].T          # one gather of (m, 4) rows
        h = d - knots[i]
        return ((c3 * h + c2) * h + c1) * h + c0, (3 * c3 * h + 2 * c2) * h + c1, \
            6 * c3 * h + 2 * c2

    def tension_unchecked(self, deflection_m: np.ndarray) -> np.ndarray:
        """T(δ) [N] for finite δ in a handful of numpy calls (the hand simulator's per-step
        path): linear in a table of `TABLE_POINTS` spline values over the travel (within
        1e-6 of the spline's tension at the end of travel), slack below 0, past the travel
        the cable alone stretching with the end slope."""
        if self._table is None:
            grid = np.linspace(0.0, self.max_deflection_m, TABLE_POINTS)
            self._table = (grid, self._spline(grid))
        d = np.asarray(deflection_m, float)
        t = np.interp(d, *self._table, left=0.0)
        return t + self._end_slope_n_per_m * np.maximum(d - self.max_deflection_m, 0.0)

    def deflection_at_tension(self, tension_n: float) -> float:
        """Inverse of T on the valid range (scalar) [m].

        Raises:
            ModelError: tension negative or above the tension at the end of travel.
        """
        if not 0.0 <= tension_n <= self._end_tension_n:
            raise ModelError('tension', tension_n,
                             f'outside 0 ... {self._end_tension_n:.6g} N')
        return self._spline.inverse_rising(tension_n)

    def deflection_at_lever_angle(self, lever_angle_rad: float) -> float:
        """Scalar δ [m] at a lever angle (see `deflection_from_lever_angle`)."""
        return float(self.deflection_from_lever_angle(np.array(lever_angle_rad)))

    def _checked(self, deflection_m: np.ndarray, extrapolate: bool) -> np.ndarray:
        d = np.asarray(deflection_m, dtype=float)
        if not np.all(np.isfinite(d)):
            raise ModelError('deflection', _first(d, ~np.isfinite(d)), 'not a finite number')
        if not extrapolate and np.any(d > self.max_deflection_m):
            raise ModelError('deflection', _first(d, d > self.max_deflection_m),
                             f'beyond the mechanism travel {self.max_deflection_m:.6g} m')
        return d


def _first(values: np.ndarray, mask: np.ndarray) -> float:
    return float(np.ravel(values)[np.flatnonzero(np.ravel(mask))[0]])


