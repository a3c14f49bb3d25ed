"""The calibration report: Markdown and PNGs (matplotlib, headless).

- calibration_curve.png, the thesis' Fig. 30 picture: one mechanism's tension vs
  deflection, the model before with the band of ±1 mm pretension and ±5 % spring rate the
  thesis names as its sensitivity, the fitted model with its ±2σ band, and the measured
  single-sided points where there are any;
- calibration_runs.png: per stiffness run, the external torque vs joint deflection as
  measured and as the model before and after explains it (after: with its friction band);
- calibration_residuals.png: RMS torque residual per run before and after.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from vsa_ros.calibration.fit import (  # noqa: E402
    Calibration,
    joint_for,
    residual_groups,
    step_balance,
)
from vsa_ros.calibration.observations import SingleSided, StepObservations  # noqa: E402

__all__ = ['write_report']


def _curve(values: dict, deflection_m: np.ndarray) -> np.ndarray:
    return joint_for(values).curve.tension(deflection_m, extrapolate=True)


def _figure_curve(cal: Calibration, single: Sequence[SingleSided], path: Path) -> None:
    prior, after = cal.prior, cal.values
    d = np.linspace(0.0, joint_for(prior).max_deflection_m, 200)   # up to the 80° limit
    fig, ax = plt.subplots(figsize=(7, 4.5))
    unit = float(prior['scale.unit_length_mm'])
    variants = [dict(prior, **{'mechanism.pretension': prior['mechanism.pretension'] + s / unit,
                               'scale.spring_rate_n_per_mm':
                                   prior['scale.spring_rate_n_per_mm'] * f})
                for s in (-1.0, 1.0) for f in (0.95, 1.05)
                if prior['mechanism.pretension'] + s / unit >= 0.0]
    band = np.array([_curve(v, d) for v in variants])
    ax.fill_between(d * 1e3, band.min(axis=0), band.max(axis=0), color='tab:gray', alpha=0.3,
                    label='before: ±1 mm pretension, ±5 % spring rate')
    ax.plot(d * 1e3, _curve(prior, d), color='tab:gray', label='model before')
    fitted = [dict(after, **{k: after[k] + sign * 2 * cal.sigma[k]})
              for k in ('mechanism.pretension', 'scale.spring_rate_n_per_mm')
              if k in cal.fitted for sign in (-1, 1)]
    if fitted:
        fband = np.array([_curve(v, d) for v in fitted])
        ax.fill_between(d * 1e3, fband.min(axis=0), fband.max(axis=0), color='tab:blue',
                        alpha=0.3, label='fitted: ±2σ')
    ax.plot(d * 1e3, _curve(after, d), color='tab:blue', label='model after')
    for i, s in enumerate(single):
        ax.plot(s.deflection_m * 1e3, s.force_n, 'k.', label='measured' if i == 0 else None)
    ax.set_xlabel('cable deflection [mm]')
    ax.set_ylabel('cable tension [N]')
    ax.set_title('One mechanism (thesis Fig. 30): before and after calibration')
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _explained_torque(values: dict, steps: StepObservations) -> tuple[np.ndarray, np.ndarray]:
    """External torque the model says holds each measured state, and its friction band."""
    f, band = step_balance(joint_for(values), values, steps)
    return -(f.cable_torque_nm + f.gravity_torque_nm), band


def _figure_runs(cal: Calibration, steps: StepObservations, path: Path) -> None:
    runs = steps.runs
    cols = min(3, len(runs))
    rows = int(np.ceil(len(runs) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.2 * rows), squeeze=False)
    before, _ = _explained_torque(cal.prior, steps)
    after, band = _explained_torque(cal.values, steps)
    for ax, r in zip(axes.flat, runs, strict=False):
        m = steps.run == r
        dq = (steps.position_rad[m] - steps.position_rad[m][0]) * 1e3
        ax.plot(dq, steps.torque_nm[m] * 1e3, 'ko', label='measured (load)')
        ax.plot(dq, before[m] * 1e3, 's--', color='tab:gray', label='model before')
        ax.errorbar(dq, after[m] * 1e3, yerr=band[m] * 1e3, fmt='^-', color='tab:blue',
                    capsize=3, label='model after ± band')
        ax.set_title(f'lever {steps.lever_angle_deg[m][0]:g}°, '
                     f'q0 {steps.joint_angle_deg[m][0]:g}°', fontsize=9)
        ax.set_xlabel('deflection [mrad]')
        ax.set_ylabel('torque [mN·m]')
    for ax in list(axes.flat)[len(runs):]:
        ax.axis('off')
    axes.flat[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _per_run_rms(values: dict, steps: StepObservations) -> np.ndarray:
    out = []
    for r in steps.runs:
        sub = steps.subset(steps.run == r)
        torque = residual_groups(values, sub, ()).get('torque', np.array([]))
        out.append(float(np.sqrt(np.mean(torque ** 2))) if torque.size else np.nan)
    return np.array(out)


def _figure_residuals(cal: Calibration, steps: StepObservations, path: Path) -> tuple:
    before, after = _per_run_rms(cal.prior, steps), _per_run_rms(cal.values, steps)
    x = np.arange(len(before))
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.bar(x - 0.2, before * 1e3, 0.4, color='tab:gray', label='before')
    ax.bar(x + 0.2, after * 1e3, 0.4, color='tab:blue', label='after')
    ax.set_xticks(x, [f'{steps.lever_angle_deg[steps.run == r][0]:g}°/'
                      f'{steps.joint_angle_deg[steps.run == r][0]:g}°' for r in steps.runs],
                  fontsize=8)
    ax.set_xlabel('run (lever angle / initial joint angle)')
    ax.set_ylabel('RMS torque residual [mN·m]')
    ax.set_yscale('log')
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return before, after


def write_report(cal: Calibration, steps: StepObservations, single: Sequence[SingleSided],
                 out_dir: Path, sources: str) -> Path:
    """calibration.md and its figures in `out_dir`; returns the Markdown path."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    _figure_curve(cal, single, out_dir / 'calibration_curve.png')
    lines = ['# Calibration', '', f'Fitted to {sources}.', '',
             '| parameter | before | after | σ | σ (Jacobian) | σ (bootstrap) |',
             '|---|---|---|---|---|---|']
    for key, (value, std) in cal.fitted.items():
        lines.append(f'| `{key}` | {cal.prior[key]:.6g} | {value:.6g} | {cal.sigma[key]:.3g} | '
                     f'{std:.3g} | {cal.bootstrap_std.get(key, float("nan")):.3g} |')
    lines += [f'| `{key}` | {cal.prior[key]:.6g} | {value:.6g} (at bound) | — | — | — |'
              for key, value in cal.at_bound.items()]
    lines += ['', 'Not identifiable from these runs (held at their prior values):', '']
    lines += [f'- `{k}`: {why}' for k, why in cal.unidentifiable.items()] or ['- none']
    lines += ['', f'Condition number of the scaled Jacobian: {cal.condition_number:.3g}.', '',
              '| residual | RMS before | RMS after | noise level used |', '|---|---|---|---|']
    for group in cal.rms_after:
        lines.append(f'| {group} | {cal.rms_before.get(group, float("nan")):.3g} | '
                     f'{cal.rms_after[group]:.3g} | {cal.noise.get(group, float("nan")):.3g} |')
    lines += ['', "The torque residuals' noise grows with the stiffness at their step: "
              f'{cal.noise.get("torque", float("nan")):.3g} N·m, plus '
              f'{cal.noise.get("torque_angle_rad", float("nan")):.3g} rad of joint angle '
              'times the stiffness there.', '',
              '![tension vs deflection](calibration_curve.png)', '']
    if len(steps):
        _figure_runs(cal, steps, out_dir / 'calibration_runs.png')
        before, after = _figure_residuals(cal, steps, out_dir / 'calibration_residuals.png')
        lines += ['![runs](calibration_runs.png)', '',
                  '![residuals per run](calibration_residuals.png)', '',
                  '| run | lever [deg] | q0 [deg] | RMS torque before [N·m] | after |',
                  '|---|---|---|---|---|']
        for i, r in enumerate(steps.runs):
            m = steps.run == r
            lines.append(f'| {r} | {steps.lever_angle_deg[m][0]:g} | '
                         f'{steps.joint_angle_deg[m][0]:g} | {before[i]:.3g} | {after[i]:.3g} |')
    path = out_dir / 'calibration.md'
    path.write_text('\n'.join(lines) + '\n', encoding='utf-8')
    return path

