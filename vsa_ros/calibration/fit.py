"""Fit the mechanism parameters to measurements: nonlinear least squares on the full lever
model, uncertainties from the Jacobian (checked by a bootstrap over runs), and the
parameters the data cannot identify named instead of estimated.

Residuals (each divided by its noise level, re-estimated from the fit's own residuals):

- torque balance of every load step but a run's first: cables + gravity + external
  torque + the known torque of whatever else acts there (`StepObservations.
  extra_torque_nm`). Where the joint moved into the step (by more than `MOVED_RAD`) under
  a load that crept on (`experiment.loading`), friction holds it at the edge of its band,
  so the balance is one band short in the direction the load moved; where it did not
  move (a load reversal smaller than the band's width) the balance only has to lie inside
  the band, and what lies outside is the residual (`vsa_ros.model.friction`). A mass hung
  by hand leaves the link ringing, to stop anywhere in its band: there the balance is
  taken at the band's middle, the band adding to its noise, and says nothing of friction.
  Each residual's noise is a floor plus the joint angle's noise times the stiffness there;
- both lever angles of every step: potentiometer (minus its offset) vs the lever angle the
  model gives for the cable deflection the encoders and the joint angle imply;
- single-sided runs: measured deflection vs the model's deflection at that force.

A parameter is not identifiable when the data do not move the residuals (a zero column of
the Jacobian: viscous friction from static runs), when its standard deviation exceeds its
natural scale, or when it is correlated above `MAX_CORRELATION` with another one (only
their combination is seen); such parameters are held at their prior values and the rest
refitted. Pure numpy/scipy; no ROS.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
import dataclasses
import math

import numpy as np
from scipy.optimize import least_squares, nnls

from vsa_ros.calibration.observations import (
    CalibrationError,
    coverage_problems,
    SingleSided,
    StepObservations,
)
from vsa_ros.model.antagonistic import AntagonisticJoint, JointForces
from vsa_ros.model.errors import ModelError
from vsa_ros.model.params import build_joint

__all__ = ['FitParameter', 'FIT_PARAMETERS', 'Calibration', 'calibrate', 'joint_for',
           'residual_groups', 'step_balance',
           'NOISE', 'MAX_CORRELATION']

#: Sweep density while fitting (the curve is rebuilt at every evaluation).
FIT_SWEEP_POINTS = 600
MAX_CORRELATION = 0.98
#: A joint angle change above this says the joint moved into the step [rad].
MOVED_RAD = 5e-4
#: Initial noise levels of the residual groups (re-estimated after a first fit).
#: 'torque_angle_rad' is the joint angle noise behind the torque residuals (`_torque_noise`).
NOISE = {'torque': 5e-4, 'torque_angle_rad': 0.0, 'lever': 2e-3,
         'single_sided': 0.5e-3 / math.sqrt(12.0)}


_DRY_FRICTION = ('friction.coulomb_nm', 'friction.tension_ratio')
_HUNG_BY_HAND = ('every load was hung by hand (load_application: hand): the link rings and '
                 'stops anywhere in its friction band, so where it stopped says nothing of '
                 'the band; creep the loads on (as the sim does) to measure it')


@dataclasses.dataclass(frozen=True)
class FitParameter:
    """A parameter the calibration may fit: its key, natural scale and bounds."""

    key: str
    scale: float
    low: float
    high: float
    unit: str


#: Everything the calibration can fit. `pot.*` are angle offsets of the potentiometers
#: (measured = true + offset), written into the pot_sensor section of the overlay.
FIT_PARAMETERS = (
    FitParameter('scale.spring_rate_n_per_mm', 0.1, 0.05, 50.0, 'N/mm'),
    FitParameter('mechanism.pretension', 0.02, 0.0, 0.5, 'model units (1 = unit_length_mm)'),
    FitParameter('mechanism.cable_constant', 50.0, 5.0, 1e5, ''),
    FitParameter('joint.radius_m', 1e-3, 1e-3, 0.2, 'm'),
    FitParameter('friction.coulomb_nm', 1e-3, 0.0, 1.0, 'N*m'),
    FitParameter('friction.tension_ratio', 1e-2, 0.0, 0.5, ''),
    FitParameter('friction.viscous_nm_s_per_rad', 1e-3, 0.0, 1.0, 'N*m*s/rad'),
    FitParameter('pot.lever_upper_offset_rad', 1e-2, -0.5, 0.5, 'rad'),
    FitParameter('pot.lever_lower_offset_rad', 1e-2, -0.5, 0.5, 'rad'),
    FitParameter('pot.finger_joint_offset_rad', 1e-2, -0.5, 0.5, 'rad'),
)
_BY_KEY = {p.key: p for p in FIT_PARAMETERS}


def joint_for(values: Mapping[str, float], n: int = FIT_SWEEP_POINTS) -> AntagonisticJoint:
    """The joint of mechanism values (MECHANISM_PARAMS keys; others ignored)."""
    return build_joint(values, sweep_points=n)


def _moved(steps: StepObservations) -> np.ndarray:
    """Per step: the joint angle changed from the run's previous step."""
    dq = np.abs(np.diff(steps.position_rad, prepend=np.nan))
    same_run = np.concatenate([[False], steps.run[1:] == steps.run[:-1]])
    return same_run & (dq > MOVED_RAD)


def _offsets(values: Mapping[str, float]) -> tuple[float, float, float]:
    return tuple(float(values.get(f'pot.{ch}_offset_rad', 0.0))
                 for ch in ('lever_upper', 'lever_lower', 'finger_joint'))


def step_balance(joint: AntagonisticJoint, values: Mapping[str, float],
                 steps: StepObservations) -> tuple[JointForces, np.ndarray]:
    """The model's forces at each measured step (joint angle corrected for its pot's
    offset) and the friction band there [N·m]."""
    q = steps.position_rad - _offsets(values)[2]
    f = joint.forces(steps.motor_upper_rad, steps.motor_lower_rad, q, extrapolate=True)
    return f, joint.friction.band_nm(joint.joint_radius_m, f.tension_upper_n,
                                     f.tension_lower_n)


def residual_groups(values: Mapping[str, float], steps: StepObservations,
                    single: Sequence[SingleSided]) -> dict[str, np.ndarray]:
    """Unscaled residuals by group: torque [N·m], lever [rad], single_sided [m]."""
    return _residuals(values, steps, single)[0]


def _residuals(values: Mapping[str, float], steps: StepObservations,
               single: Sequence[SingleSided]) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """`residual_groups`, and the joint stiffness at each torque residual's step
    [N·m/rad] (an error of the measured joint angle shows in the balance times it)."""
    joint = joint_for(values)
    off_u, off_l, _ = _offsets(values)
    out, stiffness = {}, np.array([])
    if len(steps):
        f, band = step_balance(joint, values, steps)
        net = f.cable_torque_nm + f.gravity_torque_nm + steps.torque_nm + steps.extra_torque_nm
        loaded = steps.direction != 0.0
        inside = net - np.clip(net, -band, band)
        residual = np.where(steps.creep, np.where(_moved(steps), net - steps.direction * band,
                                                  inside), net)
        out['torque'] = residual[loaded]
        stiffness = np.asarray(f.stiffness_nm_per_rad, dtype=float)[loaded]
        curve = joint.curve
        psi_u = curve.lever_angle(np.minimum(f.deflection_upper_m, curve.max_deflection_m))
        psi_l = curve.lever_angle(np.minimum(f.deflection_lower_m, curve.max_deflection_m))
        out['lever'] = np.concatenate([steps.lever_upper_rad - off_u - psi_u,
                                       steps.lever_lower_rad - off_l - psi_l])
    if single:
        grid = np.linspace(0.0, joint.curve.max_deflection_m, 400)
        tension = joint.curve.tension(grid)
        out['single_sided'] = np.concatenate([
            s.deflection_m - np.interp(s.force_n, tension, grid) for s in single])
    return out, stiffness


def _torque_noise(noise: Mapping[str, float], stiffness: np.ndarray) -> np.ndarray:
    """Each torque residual's noise level [N·m]: a floor, and the joint angle's noise
    times the stiffness there (stiff settings turn the same pot noise into more torque)."""
    return np.hypot(noise['torque'], stiffness * noise['torque_angle_rad'])


@dataclasses.dataclass
class Calibration:
    """The result of `calibrate`.

    Attributes:
        values: prior values with the identified parameters replaced by their estimates.
        fitted: key -> (estimate, standard deviation from the Jacobian).
        bootstrap_std: key -> standard deviation over bootstrap resamples of the runs
            (NaN where there were too few runs).
        unidentifiable: key -> why the data cannot identify it (held at the prior).
        at_bound: key -> its estimate, on a bound of its range (e.g. friction 0): the data
            depend on it and want it there (no σ: the fit cannot move past the bound).
        correlation: correlation matrix of `fitted` (keys in `fitted` order).
        condition_number: of the scaled Jacobian of the identified parameters.
        rms_before, rms_after: per residual group, RMS residual with the prior values and
            with the fit (torque in N·m, lever in rad, single_sided in m).
        noise: the noise level of each group the fit settled on.
    """

    values: dict[str, float]
    prior: dict[str, float]
    fitted: dict[str, tuple[float, float]]
    bootstrap_std: dict[str, float]
    unidentifiable: dict[str, str]
    correlation: np.ndarray
    condition_number: float
    rms_before: dict[str, float]
    rms_after: dict[str, float]
    noise: dict[str, float]
    at_bound: dict[str, float] = dataclasses.field(default_factory=dict)

    @property
    def sigma(self) -> dict[str, float]:
        """key -> the standard deviation to read: the larger of the Jacobian's and the
        bootstrap's (the Jacobian's alone misses errors shared by the residual groups,
        such as the joint pot's noise in the balance and in the lever angles)."""
        return {k: float(np.fmax(s, self.bootstrap_std.get(k, math.nan)))    # NaN: none
                for k, (_, s) in self.fitted.items()}

    @property
    def estimates(self) -> dict[str, float]:
        """Every key the data set: the fitted ones and those held at a bound."""
        return {**{k: v for k, (v, _) in self.fitted.items()}, **self.at_bound}


def calibrate(prior: Mapping[str, float], steps: StepObservations,
              single: Sequence[SingleSided] = (), keys: Sequence[str] | None = None,
              bootstrap: int = 20, seed: int = 0) -> Calibration:
    """Fit `keys` (default: every FIT_PARAMETERS key) to the observations.

    Args:
        prior: mechanism values (MECHANISM_PARAMS keys, plus optional pot.* offsets): the
            starting point and the values of whatever is not fitted.

    Raises:
        CalibrationError: the data cannot support a fit (says what is missing).
    """
    problems = coverage_problems(steps, single)
    if problems:
        raise CalibrationError('nothing to fit: ' + '; '.join(problems))
    base = {k: float(v) for k, v in prior.items() if isinstance(v, (int, float))}
    for p in FIT_PARAMETERS:
        base.setdefault(p.key, 0.0)
    keys = [k for k in (keys or [p.key for p in FIT_PARAMETERS])
            if not k.startswith('pot.') or len(steps)]       # offsets need the pots
    noise = dict(NOISE)
    rms_before = _rms(residual_groups(base, steps, single))
    prior_values = dict(base)
    free, unidentifiable, at_bound = list(keys), {}, {}
    x, jac, cond = _solve(base, free, steps, single, noise)
    noise = _settle_noise(_values(base, free, x), steps, single, noise)
    while True:
        x, jac, cond = _solve(base, free, steps, single, noise, x)
        drop = _unidentified(free, jac)
        if not drop:
            break
        key, why = drop
        i = free.index(key)
        bound = _depends_at_bound(base, free, x, i, steps, single, noise)
        if bound is not None:
            at_bound[key] = base[key] = bound       # held there for the rest
        else:
            unidentifiable[key] = _HUNG_BY_HAND if key in _DRY_FRICTION and \
                len(steps) and not steps.creep.any() else why
        x = np.delete(x, i)
        free.remove(key)
        if not free:
            break
    values = _values(base, free, x)
    cov = _covariance(jac) if free else np.zeros((0, 0))
    sd = np.sqrt(np.diag(cov))                       # in units of each natural scale
    std = sd * np.array([_BY_KEY[k].scale for k in free])
    corr = cov / np.outer(sd, sd) if free else cov
    fitted = {k: (values[k], float(s)) for k, s in zip(free, std, strict=True)}
    boot = _bootstrap(base, free, x, steps, single, noise, bootstrap, seed)
    return Calibration(values, prior_values, fitted, boot, unidentifiable, corr,
                       float(cond), rms_before,
                       _rms(residual_groups(values, steps, single)), noise, at_bound)


def _values(base: Mapping[str, float], free: Sequence[str], x: np.ndarray) -> dict[str, float]:
    values = dict(base)
    for key, xi in zip(free, x, strict=True):
        values[key] = base[key] + xi * _BY_KEY[key].scale
    return values


def _scaled_residuals(base, free, steps, single, noise) -> Callable[[np.ndarray], np.ndarray]:
    def fun(x: np.ndarray) -> np.ndarray:
        try:
            groups, stiffness = _residuals(_values(base, free, x), steps, single)
        except (ModelError, ValueError):
            return np.full(_count(steps, single), 1e3)    # outside the model's domain
        return np.concatenate([groups[g] / (_torque_noise(noise, stiffness) if g == 'torque'
                                            else noise[g]) for g in sorted(groups)])
    return fun


def _count(steps: StepObservations, single: Sequence[SingleSided]) -> int:
    n = int(np.count_nonzero(steps.direction)) + 2 * len(steps) if len(steps) else 0
    return n + sum(s.force_n.size for s in single)


def _solve(base, free, steps, single, noise, x0=None):
    lows = np.array([(_BY_KEY[k].low - base[k]) / _BY_KEY[k].scale for k in free])
    highs = np.array([(_BY_KEY[k].high - base[k]) / _BY_KEY[k].scale for k in free])
    if x0 is None:      # a prior on its bound (friction 0) starts inside: a gradient there
        x0 = np.array([0.5 if lo >= 0.0 else 0.0 for lo in lows])
    x0 = np.clip(x0, lows + 1e-9, highs - 1e-9)
    result = least_squares(_scaled_residuals(base, free, steps, single, noise), x0,
                           bounds=(lows, highs), x_scale='jac', diff_step=1e-4, method='trf')
    jac = result.jac
    s = np.linalg.svd(jac, compute_uv=False) if jac.size else np.array([1.0])
    cond = float(s[0] / s[-1]) if s[-1] > 0 else math.inf
    return result.x, jac, cond


def _settle_noise(values, steps, single, noise) -> dict[str, float]:
    """Each group's noise level from the residuals of a first fit (never below a floor);
    the torque's as a floor and an angle noise times the stiffness, from a regression of
    the squared residuals on the squared stiffness."""
    groups, stiffness = _residuals(values, steps, single)
    rms = _rms(groups)
    settled = {g: max(rms.get(g, noise[g]), noise[g] * 0.05) for g in noise
               if g != 'torque_angle_rad'}
    settled['torque_angle_rad'] = 0.0
    torque = groups.get('torque', np.array([]))
    if torque.size >= 3 and np.ptp(stiffness) > 0.0:
        (floor_sq, angle_sq), _ = nnls(np.column_stack([np.ones_like(stiffness),
                                                         stiffness ** 2]), torque ** 2)
        settled['torque'] = max(math.sqrt(floor_sq), noise['torque'] * 0.05)
        settled['torque_angle_rad'] = math.sqrt(angle_sq)
    return settled


def _covariance(jac: np.ndarray) -> np.ndarray:
    return np.linalg.pinv(jac.T @ jac)


def _depends_at_bound(base, free, x, i, steps, single, noise) -> float | None:
    """The bound parameter `i` sits on, if the residuals move when it is stepped off it
    into its range (trf gives a parameter held on a bound a zero Jacobian column, whether
    or not the data depend on it); else None."""
    p = _BY_KEY[free[i]]
    lo, hi = (p.low - base[free[i]]) / p.scale, (p.high - base[free[i]]) / p.scale
    on_low = abs(x[i] - lo) < 1e-6
    if not (on_low or abs(x[i] - hi) < 1e-6):
        return None
    fun = _scaled_residuals(base, free, steps, single, noise)
    step = np.zeros_like(x)
    step[i] = 1e-3 if on_low else -1e-3
    here = fun(x)
    moved = np.linalg.norm(fun(x + step) - here) > 1e-6 * max(np.linalg.norm(here), 1.0)
    return (p.low if on_low else p.high) if moved else None


def _unidentified(free: Sequence[str], jac: np.ndarray) -> tuple[str, str] | None:
    """The worst parameter the data do not pin down, with the reason, or None."""
    norms = np.linalg.norm(jac, axis=0)
    if norms.size and norms.min() < 1e-6 * max(norms.max(), 1e-12):
        i = int(norms.argmin())
        return free[i], 'the data do not depend on it (no run moves it)'
    cov = _covariance(jac)
    sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
    if sd.size and sd.max() > 1.0:
        i = int(sd.argmax())
        return free[i], (f'standard deviation {sd[i] * _BY_KEY[free[i]].scale:.3g} '
                         f'{_BY_KEY[free[i]].unit} is larger than its natural scale '
                         f'{_BY_KEY[free[i]].scale:g}')
    corr = cov / np.outer(sd, sd)
    np.fill_diagonal(corr, 0.0)
    if corr.size and np.abs(corr).max() > MAX_CORRELATION:
        i, j = np.unravel_index(np.abs(corr).argmax(), corr.shape)
        worse = i if sd[i] >= sd[j] else j
        other = j if worse == i else i
        return free[worse], (f'correlated {corr[i, j]:+.3f} with {free[other]}: the data '
                             'see only their combination')
    return None


def _bootstrap(base, free, x, steps, single, noise, count, seed) -> dict[str, float]:
    runs = steps.runs if len(steps) else np.array([])
    if count <= 0 or runs.size < 3 or not free:
        return {k: math.nan for k in free}
    rng = np.random.default_rng(seed)
    estimates = []
    for _ in range(count):
        pick = rng.choice(runs, size=runs.size, replace=True)
        index = np.concatenate([np.flatnonzero(steps.run == r) for r in pick])
        sample = steps.subset(index)
        xb, _, _ = _solve(base, free, sample, single, noise, x)
        estimates.append(xb)
    spread = np.std(np.array(estimates), axis=0, ddof=1)
    return {k: float(s * _BY_KEY[k].scale) for k, s in zip(free, spread, strict=True)}


def _rms(groups: Mapping[str, np.ndarray]) -> dict[str, float]:
    return {g: float(np.sqrt(np.mean(r ** 2))) if r.size else math.nan
            for g, r in groups.items()}
