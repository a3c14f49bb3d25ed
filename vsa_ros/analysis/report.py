"""Reports from analysed runs: Markdown, CSV and figures like the thesis' 29, 36 and 37."""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from vsa_ros.analysis.stiffness import (  # noqa: E402
    LEVER_ARM_M,
    nm_per_rad_to_n_per_mm,
    Repeatability,
    RunResult,
)

__all__ = ['write_report', 'plot_single_sided']


def _csv(results: list[RunResult], path: Path) -> None:
    with open(path, 'w', newline='') as stream:
        w = csv.writer(stream)
        w.writerow(['bag', 'lever_angle_deg', 'joint_angle_deg', 'repeat',
                    'stiffness_cmd_nm_per_rad', 'stiffness_fit_nm_per_rad', 'error_pct',
                    'r_squared', 'points', f'stiffness_fit_n_per_mm_at_{LEVER_ARM_M * 1000:g}mm',
                    'stiffness_expected_nm_per_rad', 'joint'])
        for r in results:
            w.writerow([r.run.bag.name, *r.key, r.run.settings.get('repeat', ''),
                        f'{r.stiffness_cmd_nm_per_rad:.6g}', f'{r.stiffness_nm_per_rad:.6g}',
                        f'{r.error_pct:.3f}', f'{r.fit.r_squared:.6f}', r.fit.points,
                        f'{nm_per_rad_to_n_per_mm(r.stiffness_nm_per_rad):.6g}',
                        f'{r.expected_nm_per_rad:.6g}',
                        r.run.settings.get('channel.joint', 'finger_joint')])


def _figure_settings(results: list[RunResult], path: Path) -> None:
    """Figure 36 style: torque vs deflection, one line per lever angle, per joint angle."""
    joints = sorted({r.key[1] for r in results})
    fig, axes = plt.subplots(1, len(joints), figsize=(5.5 * len(joints), 4.5), squeeze=False)
    for ax, joint in zip(axes[0], joints, strict=True):
        for r in sorted((r for r in results if r.key[1] == joint), key=lambda r: r.key):
            d, t = np.degrees(r.run.deflections_rad), r.run.torques_nm * 1000
            line, = ax.plot(d, t, 'o', ms=4)
            fit_d = np.linspace(min(d.min(), 0), max(d.max(), 0), 2)
            ax.plot(fit_d, (r.fit.slope * np.radians(fit_d) + r.fit.intercept) * 1000, '-',
                    color=line.get_color(),
                    label=f'lever {r.key[0]:g}°: {r.stiffness_nm_per_rad:.3f} N·m/rad '
                    f'(R² {r.fit.r_squared:.4f})')
        ax.set(xlabel='joint deflection [deg]', ylabel='external torque [mN·m]',
               title=f'initial joint angle {joint:+g}°')
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _figure_duplicates(results: list[RunResult], path: Path) -> None:
    """Figure 37 style: duplicates of each setting overlaid."""
    keys = sorted({r.key for r in results})
    cols = min(len(keys), 4)
    rows = -(-len(keys) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 3.2 * rows), squeeze=False)
    for ax, key in zip(axes.flat, keys, strict=False):
        for r in (r for r in results if r.key == key):
            ax.plot(np.degrees(r.run.deflections_rad), r.run.torques_nm * 1000, 'o-', ms=3,
                    label=f'run {r.run.settings.get("repeat", "?")}')
        ax.set(title=f'lever {key[0]:g}°, joint {key[1]:+g}°', xlabel='deflection [deg]',
               ylabel='torque [mN·m]')
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(keys):]:
        ax.axis('off')
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def write_report(results: list[RunResult], groups: list[Repeatability], out_dir: Path) -> Path:
    """``stiffness_report.md``, ``stiffness_results.csv`` and two PNGs in `out_dir`."""
    out_dir.mkdir(parents=True, exist_ok=True)
    _csv(results, out_dir / 'stiffness_results.csv')
    _figure_settings(results, out_dir / 'stiffness_vs_lever_angle.png')
    _figure_duplicates(results, out_dir / 'stiffness_duplicates.png')
    arm_mm = LEVER_ARM_M * 1000
    coupled = any(not np.isnan(r.stiffness_expected_nm_per_rad) for r in results)
    lines = ['# Stiffness experiment report', '',
             f'{len(results)} runs. Stiffness by a least-squares line through (joint deflection,'
             " external torque) over the load steps inside the run's linear range (both "
             f'cables taut). N/mm: force at {arm_mm:g} mm from the axis per mm of travel there.',
             '']
    expected_head = expected_rule = ''
    if coupled:
        joints = sorted({r.run.settings.get('channel.joint', '') for r in results})
        lines += [f'Joint {", ".join(joints)} of a coupled description: the other joints, '
                  'held by their motors, give with the load, so the error is against k '
                  "expected, 1/C_ii of the commander's model (C = K⁻¹ at the setpoint).", '']
        expected_head, expected_rule = ' k expected [N·m/rad] |', '---|'
    lines += ['| lever [deg] | joint [deg] | run | k cmd [N·m/rad] |' + expected_head +
              f' k fit [N·m/rad] | error % | R² | points | k fit [N/mm @ {arm_mm:g} mm] |',
              '|---|---|---|---|' + expected_rule + '---|---|---|---|---|']
    for r in results:
        expected = f' {r.expected_nm_per_rad:.4f} |' if coupled else ''
        lines.append(f'| {r.key[0]:g} | {r.key[1]:+g} | {r.run.settings.get("repeat", "")} | '
                     f'{r.stiffness_cmd_nm_per_rad:.4f} |{expected} '
                     f'{r.stiffness_nm_per_rad:.4f} | {r.error_pct:+.2f} | '
                     f'{r.fit.r_squared:.5f} | {r.fit.points} | '
                     f'{nm_per_rad_to_n_per_mm(r.stiffness_nm_per_rad):.4f} |')
    lines += ['', '## Repeatability across duplicates', '',
              '| lever [deg] | joint [deg] | runs | mean k [N·m/rad] | std | CV % |',
              '|---|---|---|---|---|---|']
    for g in groups:
        lines.append(f'| {g.lever_angle_deg:g} | {g.joint_angle_deg:+g} | {g.runs} | '
                     f'{g.mean_nm_per_rad:.4f} | {g.std_nm_per_rad:.5f} | {g.cv_pct:.2f} |')
    lines += ['', '![torque vs deflection](stiffness_vs_lever_angle.png)', '',
              '![duplicates](stiffness_duplicates.png)', '']
    path = out_dir / 'stiffness_report.md'
    path.write_text('\n'.join(lines), encoding='utf-8')
    return path


def plot_single_sided(csv_path: Path) -> Path:
    """Figure 29 style: measured cable deflection vs force against the model curve."""
    data = np.genfromtxt(csv_path, delimiter=',', names=True)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(data['deflection_measured_mm'], data['force_n'], 'o', ms=4, label='measured')
    ax.plot(data['deflection_model_mm'], data['force_n'], '-', label='model')
    ax.set(xlabel='cable deflection [mm]', ylabel='cable force [N]',
           title='single-sided lever mechanism')
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    path = csv_path.with_suffix('.png')
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
