"""Design figures like thesis Figures 13-16 (PNG, matplotlib's headless Agg backend)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from vsa_ros.model.lever import LeverSweep  # noqa: E402
from vsa_ros.model.objective import BAND_TOLERANCE, BandObjective  # noqa: E402

__all__ = ['plot_design', 'plot_comparison']


def plot_design(sweep: LeverSweep, objective: BandObjective, out_dir: str | Path,
                title: str = 'lever') -> list[Path]:
    """Write ``<title>_tension.png`` and ``<title>_stiffness.png`` into `out_dir`."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    d, t = sweep.deflection, sweep.tension
    paths = [out / f'{title}_tension.png', out / f'{title}_stiffness.png']

    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(d, t, label='model T(δ)')
    ax.plot(d, d ** 2, '--', label='desired δ²')
    ax.set(xlabel='cable deflection δ [units]', ylabel='tension T [K_s·unit]',
           title=f'{title}: tension vs deflection', xlim=(0, 1), ylim=(0, 1))
    ax.legend(loc='upper left')
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(paths[0], dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4.5))
    line = np.array([0.0, 2.0])
    ax.plot(d[:-1], sweep.forward_stiffness(), label='model dT/dδ')
    ax.plot(line, 2 * line, '--', color='k', label='desired 2δ')
    ax.fill_between(line, 2 * line - BAND_TOLERANCE, 2 * line + BAND_TOLERANCE, color='k',
                    alpha=0.12, label=f'±{BAND_TOLERANCE} band')
    if objective.objective > 0:
        ax.axvspan(objective.band_start, objective.band_end, color='tab:green', alpha=0.15,
                   label=f'L* = {objective.objective:.4f}')
    ax.set(xlabel='cable deflection δ [units]', ylabel='stiffness dT/dδ',
           title=f'{title}: stiffness vs deflection', xlim=(0, 1.4), ylim=(0, 2.8))
    ax.legend(loc='upper left')
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(paths[1], dpi=110)
    plt.close(fig)
    return paths


def plot_comparison(curves: dict[str, LeverSweep], out_dir: str | Path) -> Path:
    """Tension and stiffness vs deflection of several mechanisms against the ideal δ², 2δ."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    fig, (ax_t, ax_k) = plt.subplots(1, 2, figsize=(11, 4.5))
    line = np.linspace(0, 1.4, 50)
    for name, sweep in curves.items():
        ax_t.plot(sweep.deflection, sweep.tension, label=name)
        ax_k.plot(sweep.deflection[:-1], sweep.forward_stiffness(), label=name)
    ax_t.plot(line, line ** 2, 'k--', label='ideal δ²')
    ax_k.plot(line, 2 * line, 'k--', label='ideal 2δ')
    ax_t.set(xlabel='cable deflection δ [units]', ylabel='tension', xlim=(0, 1.4), ylim=(0, 2),
             title='tension vs deflection')
    ax_k.set(xlabel='cable deflection δ [units]', ylabel='stiffness dT/dδ', xlim=(0, 1.4),
             ylim=(0, 3), title='stiffness vs deflection')
    for ax in (ax_t, ax_k):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc='upper left')
    fig.tight_layout()
    path = out / 'lever_vs_slot.png'
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
