"""The inverse problem the commander solves: (k, q_0) -> motor angles (φ_u, φ_l).

Unknowns are the cable deflections at q_0. Torque balance and stiffness give

    T(δ_u) − T(δ_l) = D = −(τ_g(q_0) + τ_ext) / r_j
    T'(δ_u) + T'(δ_l) = S = (k − k_g(q_0)) / r_j²

For the ideal T = K δ² this is closed form (thesis Eq. 4: δ_u + δ_l = S / 2K,
δ_u − δ_l = D / (K (δ_u + δ_l))). For the lever curve a 2-D Newton iteration starts from
the ideal answer. Both cables must stay taut (δ > 0) and within the lever-angle limit.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.optimize import brentq

from vsa_ros.model.antagonistic import AntagonisticJoint
from vsa_ros.model.errors import InfeasibleRequest, ModelError

__all__ = ['MotorSetpoint', 'StiffnessRange', 'stiffness_range', 'solve_setpoint',
           'solve_ideal', 'linear_range', 'newton_arrays', 'solve_balance',
           'cable_stiffness_range']

_NEWTON_ITERATIONS = 30
_NEWTON_TOL = 1e-12   # relative, on the residuals


@dataclasses.dataclass(frozen=True)
class MotorSetpoint:
    """A solved setpoint.

    Attributes:
        motor_upper_rad, motor_lower_rad: motor angles at the gearhead output [rad].
        deflection_upper_m, deflection_lower_m: cable deflections at q_0 [m].
        stiffness_nm_per_rad: the joint stiffness it gives [N·m/rad].
        position_rad: q_0 [rad].
        external_torque_nm: the known external torque it was solved for [N·m].
    """

    motor_upper_rad: float
    motor_lower_rad: float
    deflection_upper_m: float
    deflection_lower_m: float
    stiffness_nm_per_rad: float
    position_rad: float
    external_torque_nm: float = 0.0


@dataclasses.dataclass(frozen=True)
class StiffnessRange:
    """Reachable joint stiffness at one q_0 [N·m/rad] (both cables taut, levers in limit)."""

    minimum_nm_per_rad: float
    maximum_nm_per_rad: float

    def contains(self, stiffness_nm_per_rad: float) -> bool:
        return self.minimum_nm_per_rad <= stiffness_nm_per_rad <= self.maximum_nm_per_rad


def _balance(joint: AntagonisticJoint, position_rad: float, external_torque_nm: float,
             stiffness_nm_per_rad: float = 0.0) -> tuple[float, float]:
    """(D [N], S [N/m]) of the module docstring."""
    r, link = joint.joint_radius_m, joint.link
    weight = link.mass_kg * link.gravity_m_per_s2 * link.com_m
    d = (weight * math.cos(position_rad) - external_torque_nm) / r       # τ_g = -w cos q
    s = (stiffness_nm_per_rad + weight * math.sin(position_rad)) / r ** 2  # k_g = -w sin q
    return d, s


def _check_position(joint: AntagonisticJoint, position_rad: float) -> None:
    if not math.isfinite(position_rad):
        raise InfeasibleRequest('position', position_rad, 'not a finite number')
    if abs(position_rad) > joint.joint_limit_rad:
        raise InfeasibleRequest('position', position_rad, f'beyond the joint range '
                                f'+-{joint.joint_limit_rad:.4g} rad')


def _inverse_tension(joint: AntagonisticJoint, tension_n: float) -> float:
    """δ with T(δ) = tension on [0, max_deflection] (safeguarded Newton, scalar)."""
    curve, hi = joint.curve, joint.max_deflection_m
    if tension_n <= 0.0:
        return 0.0
    if tension_n > curve.point(hi).tension_n:
        raise ModelError('tension', tension_n, 'above the tension at the lever-angle limit')
    lo = 0.0
    x = min(math.sqrt(tension_n / curve.ideal_coefficient_n_per_m2), hi)
    for _ in range(60):
        p = curve.point(x)
        err = p.tension_n - tension_n
        if abs(err) <= 1e-12 * tension_n:
            return x
        lo, hi = (x, hi) if err < 0 else (lo, x)
        step = x - err / p.stiffness_n_per_m if p.stiffness_n_per_m > 0 else -1.0
        x = step if lo < step < hi else 0.5 * (lo + hi)
    return x


def stiffness_range(joint: AntagonisticJoint, position_rad: float,
                    external_torque_nm: float = 0.0) -> StiffnessRange:
    """Least and greatest joint stiffness that hold q_0 against gravity and the load.

    The least has the unloaded cable just taut (δ = 0); the greatest has the loaded cable at
    the lever-angle limit.

    Raises:
        InfeasibleRequest: q_0 not finite or beyond the joint range, or the torque needed is
            more than one cable can give within the lever limit.
    """
    _check_position(joint, position_rad)
    d, _ = _balance(joint, position_rad, external_torque_nm)
    curve = joint.curve
    k_g = float(joint.link.stiffness(position_rad))
    t_max = curve.point(joint.max_deflection_m).tension_n
    if abs(d) > t_max:
        raise InfeasibleRequest('external_torque', external_torque_nm,
                                f'needs {abs(d):.4g} N of cable tension, more than the '
                                f'{t_max:.4g} N at the lever-angle limit')
    low, high = cable_stiffness_range(joint, d)
    return StiffnessRange(low + k_g, high + k_g)


def cable_stiffness_range(joint: AntagonisticJoint, d: float) -> tuple[float, float]:
    """Least and greatest r_j² (T'_u + T'_l) [N·m/rad] of the joint's two cables holding
    the tension difference `d` = T_u − T_l [N] (|d| within the lever-limit tension)."""
    curve, r = joint.curve, joint.joint_radius_m
    t_max = curve.point(joint.max_deflection_m).tension_n
    loaded_min = _inverse_tension(joint, abs(d))
    loaded_max, unloaded_max = joint.max_deflection_m, _inverse_tension(joint, t_max - abs(d))
    return (r ** 2 * curve.point(loaded_min).stiffness_n_per_m,
            r ** 2 * (curve.point(loaded_max).stiffness_n_per_m
                      + curve.point(unloaded_max).stiffness_n_per_m))


def solve_balance(joint: AntagonisticJoint, d: float, s: float) -> tuple[float, float] | None:
    """(δ_u, δ_l) [m] of the two cables with T_u − T_l = d [N] and T'_u + T'_l = s [N/m]
    (module docstring), both in (0, limit]; None where there is none."""
    return _newton(joint, d, s) or _bracketed(joint, d, s)


def _check_stiffness(stiffness_nm_per_rad: float) -> None:
    if not math.isfinite(stiffness_nm_per_rad):
        raise InfeasibleRequest('stiffness', stiffness_nm_per_rad, 'not a finite number')
    if stiffness_nm_per_rad <= 0.0:
        raise InfeasibleRequest('stiffness', stiffness_nm_per_rad, 'must be > 0 N*m/rad')


def _setpoint(joint: AntagonisticJoint, d_u: float, d_l: float, k: float, q0: float,
              tau: float) -> MotorSetpoint:
    phi_u, phi_l = joint.motor_angles(d_u, d_l, q0)
    return MotorSetpoint(float(phi_u), float(phi_l), d_u, d_l, k, q0, tau)


def solve_ideal(joint: AntagonisticJoint, stiffness_nm_per_rad: float, position_rad: float,
                *, external_torque_nm: float = 0.0) -> MotorSetpoint:
    """Closed-form solve for the ideal quadratic cables T = K δ² (K of the design).

    Raises:
        InfeasibleRequest: stiffness not finite or ≤ 0; position out of range; a cable
            would go slack or past the lever-angle limit.
    """
    _check_stiffness(stiffness_nm_per_rad)
    _check_position(joint, position_rad)
    d, s = _balance(joint, position_rad, external_torque_nm, stiffness_nm_per_rad)
    k_ideal = joint.curve.ideal_coefficient_n_per_m2
    total = s / (2.0 * k_ideal)
    if total <= 0.0:
        raise InfeasibleRequest('stiffness', stiffness_nm_per_rad,
                                'too low to be made by taut cables at this position')
    diff = d / (k_ideal * total)
    d_u, d_l = 0.5 * (total + diff), 0.5 * (total - diff)
    if min(d_u, d_l) <= 0.0:
        raise InfeasibleRequest('stiffness', stiffness_nm_per_rad,
                                'too low: a cable would go slack holding this torque')
    if max(d_u, d_l) > joint.max_deflection_m:
        raise InfeasibleRequest('stiffness', stiffness_nm_per_rad,
                                'too high: a lever would pass its angle limit')
    return _setpoint(joint, d_u, d_l, stiffness_nm_per_rad, position_rad, external_torque_nm)


def solve_setpoint(joint: AntagonisticJoint, stiffness_nm_per_rad: float, position_rad: float,
                   *, external_torque_nm: float = 0.0) -> MotorSetpoint:
    """Motor angles giving stiffness k at q_0 with the real lever curve.

    Raises:
        InfeasibleRequest: stiffness not finite, ≤ 0 or outside `stiffness_range` (the
            message gives the range); position not finite or out of range.
    """
    _check_stiffness(stiffness_nm_per_rad)
    _check_position(joint, position_rad)
    d, s = _balance(joint, position_rad, external_torque_nm, stiffness_nm_per_rad)
    solved = solve_balance(joint, d, s)
    if solved is None:
        # No solution with both cables in 0 ... limit: say which bound was crossed.
        span = stiffness_range(joint, position_rad, external_torque_nm)
        if not span.contains(stiffness_nm_per_rad):
            raise InfeasibleRequest(
                'stiffness', stiffness_nm_per_rad,
                f'outside the reachable {span.minimum_nm_per_rad:.4g} ... '
                f'{span.maximum_nm_per_rad:.4g} N*m/rad at position {position_rad:.4g} rad')
        raise ModelError('stiffness', stiffness_nm_per_rad,
                         'the lever-curve solve did not converge')
    d_u, d_l = solved
    return _setpoint(joint, d_u, d_l, stiffness_nm_per_rad, position_rad, external_torque_nm)


def _newton(joint: AntagonisticJoint, d: float, s: float) -> tuple[float, float] | None:
    """Solve the two balance equations for (δ_u, δ_l) in (0, limit]; None if no solution."""
    values, hi = joint.curve.values, joint.max_deflection_m
    k_ideal = joint.curve.ideal_coefficient_n_per_m2
    total = max(s / (2.0 * k_ideal), 1e-9)
    d_u = min(max(0.5 * (total + d / (k_ideal * total)), 1e-9), hi)
    d_l = min(max(0.5 * (total - d / (k_ideal * total)), 1e-9), hi)
    tol_t = _NEWTON_TOL * max(abs(d), 1.0)     # 1 N: a balance of D = 0 still converges
    tol_s = _NEWTON_TOL * max(s, 1.0)
    for _ in range(_NEWTON_ITERATIONS):
        t_u, k_u, c_u = values(d_u)
        t_l, k_l, c_l = values(d_l)
        f1 = t_u - t_l - d
        f2 = k_u + k_l - s
        if abs(f1) <= tol_t and abs(f2) <= tol_s:
            return d_u, d_l
        det = k_u * c_l + k_l * c_u
        if det == 0.0:
            return None
        d_u = min(max(d_u - (f1 * c_l + k_l * f2) / det, 1e-12), hi)
        d_l = min(max(d_l - (k_u * f2 - c_u * f1) / det, 1e-12), hi)
    return None


def _bracketed(joint: AntagonisticJoint, d: float, s: float) -> tuple[float, float] | None:
    """Slower, sure fallback: 1-D root in the loaded cable's deflection.

    The torque balance fixes the unloaded cable from the loaded one; the stiffness
    residual is then monotone (T' rises with δ) and bracketed by the reachable range.
    """
    values, hi = joint.curve.values, joint.max_deflection_m
    t_max = values(hi)[0]
    if abs(d) > t_max:
        return None

    def split(loaded: float) -> tuple[float, float]:
        unloaded = _inverse_tension(joint, max(values(loaded)[0] - abs(d), 0.0))
        return (loaded, unloaded) if d >= 0 else (unloaded, loaded)

    def residual(loaded: float) -> float:
        d_u, d_l = split(loaded)
        return values(d_u)[1] + values(d_l)[1] - s

    low = _inverse_tension(joint, abs(d))
    if residual(low) > 0 or residual(hi) < 0:
        return None
    return split(brentq(residual, low, hi, xtol=1e-15, rtol=1e-13))


def newton_arrays(joint: AntagonisticJoint, d: np.ndarray, s: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`_newton` on arrays of balances (D [N], S [N/m], module docstring) at once:
    (δ_u, δ_l, converged) — entries not converged are left for the scalar solve."""
    values, hi = joint.curve.values_array, joint.max_deflection_m
    k_ideal = joint.curve.ideal_coefficient_n_per_m2
    total = np.maximum(s / (2.0 * k_ideal), 1e-9)
    d_u = np.clip(0.5 * (total + d / (k_ideal * total)), 1e-9, hi)
    d_l = np.clip(0.5 * (total - d / (k_ideal * total)), 1e-9, hi)
    tol_t = _NEWTON_TOL * np.maximum(np.abs(d), 1.0)
    tol_s = _NEWTON_TOL * np.maximum(s, 1.0)
    done = np.zeros(np.shape(d), bool)
    n = done.size
    for _ in range(_NEWTON_ITERATIONS):
        t, k, c = values(np.concatenate([np.ravel(d_u), np.ravel(d_l)]))   # one call for both
        t_u, t_l = t[:n].reshape(done.shape), t[n:].reshape(done.shape)
        k_u, k_l = k[:n].reshape(done.shape), k[n:].reshape(done.shape)
        c_u, c_l = c[:n].reshape(done.shape), c[n:].reshape(done.shape)
        f1, f2 = t_u - t_l - d, k_u + k_l - s
        done = (np.abs(f1) <= tol_t) & (np.abs(f2) <= tol_s)
        if done.all():
            break
        det = k_u * c_l + k_l * c_u
        safe = np.where(det == 0.0, 1.0, det)
        d_u = np.where(done, d_u, np.clip(d_u - (f1 * c_l + k_l * f2) / safe, 1e-12, hi))
        d_l = np.where(done, d_l, np.clip(d_l - (k_u * f2 - c_u * f1) / safe, 1e-12, hi))
    return d_u, d_l, done


def linear_range(joint: AntagonisticJoint, setpoint: MotorSetpoint) -> tuple[float, float]:
    """Joint angles [rad] between which both cables stay taut and within the lever limit.

    Inside it the joint behaves as the antagonistic spring it was set to (thesis Eq. 4:
    |x − x_0| ≤ (x_R − x_L)/2 for the ideal model).
    """
    r, lim = joint.joint_radius_m, joint.max_deflection_m
    d_u, d_l = setpoint.deflection_upper_m, setpoint.deflection_lower_m
    up = min(d_u, lim - d_l) / r
    down = min(d_l, lim - d_u) / r
    return setpoint.position_rad - down, setpoint.position_rad + up
