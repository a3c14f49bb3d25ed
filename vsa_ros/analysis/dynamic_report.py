"""Dynamic experiments from their bags: Bode plots with the identified natural frequency
and damping, step-load metrics, tracking errors; Markdown, CSV-like tables and figures."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from vsa_ros.analysis.bags import AnalysisError, DynamicRun  # noqa: E402
from vsa_ros.analysis.dynamics import (  # noqa: E402
    fit_second_order,
    frequency_point,
    SecondOrderFit,
    step_metrics,
    StepMetrics,
    tracking_error,
    TrackingError,
)

__all__ = ['FrequencyResult', 'analyse_frequency', 'analyse_step', 'TrackResult',
           'analyse_track', 'write_dynamic_report']


@dataclasses.dataclass(frozen=True)
class FrequencyResult:
    run: DynamicRun
    stiffness_cmd_nm_per_rad: float
    frequencies_hz: np.ndarray
    response: np.ndarray            # q/τ [rad/(N·m)] (torque) or q/q_d (position)
    fit: SecondOrderFit
    expected_hz: float              # √(k_cmd / I)/2π with I from the metadata

    @property
    def error_pct(self) -> float:
        return 100.0 * (self.fit.natural_frequency_hz / self.expected_hz - 1.0)


def _window(series, record) -> np.ndarray:
    t0, t1 = record['window_start_ns'] * 1e-9, record['window_end_ns'] * 1e-9
    return (series.t_s >= t0) & (series.t_s <= t1)


def analyse_frequency(run: DynamicRun) -> FrequencyResult:
    """Y/U per sine, then the second-order fit.

    Raises:
        AnalysisError: too few samples in a window (the rate must be well above the sine).
    """
    torque = run.settings.get('excitation', 'torque') == 'torque'
    freqs, response = [], []
    for record in (r for r in run.steps if r.get('kind') == 'sine'):
        f = record['frequency_hz']
        if torque:
            y_series, u_series = run.signal('q_truth'), run.signal('torque_applied')
            mask = _window(y_series, record)
            t, u, y = y_series.t_s[mask], u_series.values[mask], y_series.values[mask]
        else:
            u_series, y_series = run.signal('q_desired'), run.signal('q_measured')
            mask = _window(u_series, record)
            t, u = u_series.t_s[mask], u_series.values[mask]
            y = np.interp(t, y_series.t_s, y_series.values)
        if t.size < 8 or (t[-1] - t[0]) * f < 2:
            raise AnalysisError(f'{run.bag}: {t.size} samples over the {f:g} Hz sine: too '
                                'few to measure it')
        freqs.append(f)
        response.append(frequency_point(t, u, y, f))
    k = run.setting('stiffness_cmd_nm_per_rad')
    inertia = run.setting('inertia_kg_m2')
    f_arr, h = np.array(freqs), np.array(response)
    try:
        fit = fit_second_order(f_arr, h)
    except ValueError as exc:
        raise AnalysisError(f'{run.bag}: {exc}') from exc
    return FrequencyResult(run, k, f_arr, h, fit, math.sqrt(k / inertia) / (2 * math.pi))


def _joint_angle(run: DynamicRun):
    """The sim's true joint angle where there is one, else the measured one (hardware)."""
    truth = run.signals['q_truth']
    return truth if truth.t_s.size else run.signal('q_measured')


def _stiffness(run: DynamicRun):
    """The sim's true stiffness where there is one, else the commander's estimate."""
    truth = run.signals['k_truth']
    return truth if truth.t_s.size else run.signals['k_estimate']


def analyse_step(run: DynamicRun) -> StepMetrics:
    record = next((r for r in run.steps if r.get('kind') == 'step'), None)
    if record is None:
        raise AnalysisError(f'{run.bag}: no step record')
    q = _joint_angle(run)
    torque = run.signals['torque_applied']
    on = np.flatnonzero(torque.values != 0.0) if torque.t_s.size else np.array([], int)
    if on.size:
        # The sim records the torque it applied: the step's own start and end, whatever
        # the mapping between its clock and the experiment's.
        # (The last 20 ms are left out: the removal of the load and the change back to
        # 100 Hz ground truth happen there.)
        t_on, t_off = torque.t_s[on[0]], torque.t_s[on[-1]]
        mask = (q.t_s >= t_on - 0.2) & (q.t_s <= t_off - 0.02)
    else:
        t_on, mask = record['step_ns'] * 1e-9, _window(q, record)
    return step_metrics(q.t_s[mask], q.values[mask], t_on, record['torque_nm'])


@dataclasses.dataclass(frozen=True)
class TrackResult:
    run: DynamicRun
    motion: str
    position: TrackingError
    stiffness: TrackingError | None
    position_deviation_rad: float      # ramp: largest |q − q0|
    window_s: tuple[float, float]      # the trajectory's run (stamps)


def analyse_track(run: DynamicRun) -> TrackResult:
    record = next((r for r in run.steps if r.get('kind') in ('sine', 'ramp')), None)
    if record is None:
        raise AnalysisError(f'{run.bag}: no track record')
    q = _joint_angle(run)
    qd = run.signal('q_desired')
    t0, t1 = record['window_start_ns'] * 1e-9, record['window_end_ns'] * 1e-9
    position = tracking_error(qd.t_s, qd.values, q.t_s, q.values, t0, t1)
    k = _stiffness(run)
    # Stiffness (Float64, no header: timed by receipt) against the desired stiffness as the
    # recorder got it (`k_desired_received`): one time base for both, as the window's marks.
    kr = run.signal('k_desired_received')
    stiffness = tracking_error(kr.t_s, kr.values, k.t_s, k.values, t0, t1) \
        if k.t_s.size else None
    mask = (q.t_s >= t0) & (q.t_s <= t1)
    deviation = float(np.abs(q.values[mask] - run.setting('position_start_rad')).max())
    return TrackResult(run, record['kind'], position, stiffness, deviation, (t0, t1))


def _bode(results: list[FrequencyResult], path: Path) -> None:
    fig, (mag, phase) = plt.subplots(2, 1, figsize=(7, 6.5), sharex=True)
    for r in results:
        f = np.geomspace(r.frequencies_hz.min(), r.frequencies_hz.max(), 300)
        w = 2 * np.pi * f
        model = 1.0 / (r.fit.stiffness_nm_per_rad - r.fit.inertia_kg_m2 * w ** 2 +
                       1j * r.fit.damping_nm_s_per_rad * w)
        line, = mag.semilogx(r.frequencies_hz, 20 * np.log10(np.abs(r.response)), 'o',
                             label=f'k = {r.stiffness_cmd_nm_per_rad:g} N·m/rad: '
                             f'fn {r.fit.natural_frequency_hz:.1f} Hz, '
                             f'ζ {r.fit.damping_ratio:.3f}')
        mag.semilogx(f, 20 * np.log10(np.abs(model)), '-', color=line.get_color())
        phase.semilogx(r.frequencies_hz, np.degrees(np.unwrap(np.angle(r.response))), 'o',
                       color=line.get_color())
        phase.semilogx(f, np.degrees(np.unwrap(np.angle(model))), '-', color=line.get_color())
        mag.axvline(r.expected_hz, color=line.get_color(), ls=':', lw=0.8)
    unit = 'rad/(N·m)' if results and results[0].run.settings.get('excitation', 'torque') == \
        'torque' else 'rad/rad'
    mag.set(ylabel=f'|q/u| [dB re 1 {unit}]', title='Frequency response (dotted: √(k/I))')
    phase.set(xlabel='frequency [Hz]', ylabel='phase [deg]')
    mag.legend(fontsize=8)
    for ax in (mag, phase):
        ax.grid(True, which='both', alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _track_figure(results: list[TrackResult], path: Path) -> None:
    fig, axes = plt.subplots(2, len(results), figsize=(5.5 * len(results), 6), squeeze=False)
    for col, r in enumerate(results):
        q, k = _joint_angle(r.run), _stiffness(r.run)
        qd, kd = r.run.signals['q_desired'], r.run.signals['k_desired']
        t0, t1 = r.window_s

        def shown(series, t0=t0, t1=t1):
            mask = (series.t_s >= t0) & (series.t_s <= t1)
            return series.t_s[mask] - t0, series.values[mask]
        q, k, qd, kd = (shown(s) for s in (q, k, qd, kd))
        axes[0, col].plot(*qd, label='desired')
        axes[0, col].plot(*q, label='actual', alpha=0.8)
        axes[0, col].set(title=f'{r.motion}: position RMS error {r.position.rms * 1e3:.2f} '
                         'mrad', ylabel='q [rad]')
        axes[1, col].plot(*kd, label='desired')
        axes[1, col].plot(*k, label='actual', alpha=0.8)
        axes[1, col].set(xlabel='time [s]', ylabel='stiffness [N·m/rad]')
        for ax in axes[:, col]:
            ax.legend(fontsize=8)
            ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_dynamic_report(frequency: list[FrequencyResult], steps: list[tuple[DynamicRun,
                                                                             StepMetrics]],
                         tracks: list[TrackResult], out: Path) -> Path:
    """report_dynamic.md (+ bode.png, track.png) in `out`; returns the report's path."""
    out.mkdir(parents=True, exist_ok=True)
    lines = ['# Dynamic experiments', '']
    if frequency:
        _bode(frequency, out / 'bode.png')
        lines += ['## Frequency response', '', '![Bode](bode.png)', '',
                  '| k cmd [N·m/rad] | √(k/I) [Hz] | fn identified [Hz] | error % | ζ | '
                  'k fit | I fit [kg·m²] | misfit |', '|---|---|---|---|---|---|---|---|']
        for r in frequency:
            lines.append(f'| {r.stiffness_cmd_nm_per_rad:.3f} | {r.expected_hz:.2f} | '
                         f'{r.fit.natural_frequency_hz:.2f} | {r.error_pct:+.1f} | '
                         f'{r.fit.damping_ratio:.3f} | {r.fit.stiffness_nm_per_rad:.3f} | '
                         f'{r.fit.inertia_kg_m2:.3g} | {r.fit.residual:.3f} |')
        lines.append('')
    if steps:
        lines += ['## Step load', '', '| k cmd [N·m/rad] | k expected | torque [mN·m] | final '
                  'deflection [mrad] | k from deflection | overshoot % | settling (2 %) [s] |',
                  '|---|---|---|---|---|---|---|']
        for run, m in steps:       # expected: what the load meets (on a coupled finger,
            k = run.setting('stiffness_cmd_nm_per_rad')     # less: the others give)
            expected = float(run.settings.get('stiffness_expected_nm_per_rad', k))
            lines.append(f'| {k:.3f} | {expected:.3f} | '
                         f'{m.torque_nm * 1e3:.2f} | {m.final_deflection_rad * 1e3:.2f} | '
                         f'{m.stiffness_nm_per_rad:.3f} | {m.overshoot_pct:.1f} | '
                         f'{m.settling_time_s:.3f} |')
        lines.append('')
    if tracks:
        _track_figure(tracks, out / 'track.png')
        lines += ['## Tracking', '', '![desired vs actual](track.png)', '',
                  '| motion | position RMS [mrad] | position max [mrad] | largest |q − q0| '
                  '[mrad] | stiffness RMS [N·m/rad] |', '|---|---|---|---|---|']
        for r in tracks:
            k_rms = f'{r.stiffness.rms:.4f}' if r.stiffness else 'n/a'
            deviation = f'{r.position_deviation_rad * 1e3:.2f}' if r.motion == 'ramp' else '—'
            lines.append(f'| {r.motion} | {r.position.rms * 1e3:.2f} | '
                         f'{r.position.max_abs * 1e3:.2f} | {deviation} | {k_rms} |')
        lines.append('')
    path = out / 'report_dynamic.md'
    path.write_text('\n'.join(lines), encoding='utf-8')
    return path
