"""The joint's dynamics from recorded signals: frequency response, second-order fit, step
metrics, tracking error. Plain numpy, no ROS (the bags are read in `bags.py`).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

__all__ = ['frequency_point', 'SecondOrderFit', 'fit_second_order', 'StepMetrics',
           'step_metrics', 'TrackingError', 'tracking_error']


def frequency_point(t_s: np.ndarray, u: np.ndarray, y: np.ndarray, frequency_hz: float
                    ) -> complex:
    """Y/U at `frequency_hz` from samples of input u and output y taken together.

    Both are projected on e^{-jωt} over the whole window (use whole periods); the time
    base errors of the samples then affect u and y alike.
    """
    t, u, y = (np.asarray(a, float) for a in (t_s, u, y))
    basis = np.exp(-2j * math.pi * frequency_hz * (t - t[0]))
    u_f = np.sum((u - u.mean()) * basis)
    y_f = np.sum((y - y.mean()) * basis)
    if abs(u_f) == 0.0:
        raise ValueError(f'no input at {frequency_hz} Hz')
    return complex(y_f / u_f)


@dataclasses.dataclass(frozen=True)
class SecondOrderFit:
    """q/τ = 1/(I s² + b s + k), fitted from a frequency response.

    Attributes:
        stiffness_nm_per_rad, inertia_kg_m2, damping_nm_s_per_rad: k, I, b.
        natural_frequency_hz: √(k/I)/2π.
        damping_ratio: b / (2 √(k I)).
        residual: RMS relative misfit of the response.
    """

    stiffness_nm_per_rad: float
    inertia_kg_m2: float
    damping_nm_s_per_rad: float
    natural_frequency_hz: float
    damping_ratio: float
    residual: float


def fit_second_order(frequencies_hz: np.ndarray, response: np.ndarray) -> SecondOrderFit:
    """Least squares on 1/H = k − I ω² + j b ω (linear in k, I, b), each point weighted
    by |H| so that the resonance, where the signal is, counts most.

    Raises:
        ValueError: fewer than 3 frequencies, or a fit with no positive k and I.
    """
    f = np.asarray(frequencies_hz, float)
    h = np.asarray(response, complex)
    if f.size < 3:
        raise ValueError(f'{f.size} frequencies: need at least 3 for k, I and b')
    w = 2 * math.pi * f
    inv = 1.0 / h
    weight = np.abs(h) / np.abs(h).max()
    a = np.zeros((2 * f.size, 3))
    a[:f.size, 0], a[:f.size, 1] = weight, -weight * w ** 2      # real part: k − I ω²
    a[f.size:, 2] = weight * w                                    # imaginary part: b ω
    rhs = np.concatenate([weight * inv.real, weight * inv.imag])
    (k, inertia, b), *_ = np.linalg.lstsq(a, rhs, rcond=None)
    if k <= 0 or inertia <= 0:
        raise ValueError(f'fit k={k:.4g}, I={inertia:.4g}: not a spring-mass response')
    model = 1.0 / (k - inertia * w ** 2 + 1j * b * w)
    residual = float(np.sqrt(np.mean(np.abs(model - h) ** 2 / np.abs(h) ** 2)))
    return SecondOrderFit(float(k), float(inertia), float(b),
                          math.sqrt(k / inertia) / (2 * math.pi),
                          float(b / (2 * math.sqrt(k * inertia))), residual)


@dataclasses.dataclass(frozen=True)
class StepMetrics:
    """The response to a torque step.

    Attributes:
        final_deflection_rad: settled deflection from before the step.
        stiffness_nm_per_rad: torque / final deflection.
        overshoot_pct: peak beyond the final deflection, % of it.
        settling_time_s: from the step until it stays within 2 % of the final deflection
            (of at least `floor_rad`).
    """

    torque_nm: float
    final_deflection_rad: float
    stiffness_nm_per_rad: float
    overshoot_pct: float
    settling_time_s: float


def step_metrics(t_s: np.ndarray, q_rad: np.ndarray, step_time_s: float, torque_nm: float,
                 *, final_window_s: float = 0.2, floor_rad: float = 1e-4) -> StepMetrics:
    """Metrics of a step applied at `step_time_s` (the samples must cover before it and
    long enough after it to settle)."""
    t, q = np.asarray(t_s, float), np.asarray(q_rad, float)
    before = q[t < step_time_s]
    if before.size == 0:
        raise ValueError('no samples before the step')
    base = float(before[-min(before.size, 20):].mean())
    after = t >= step_time_s
    final = float(q[t >= t[-1] - final_window_s].mean()) - base
    d = q[after] - base
    sign = math.copysign(1.0, final) if final else 1.0
    overshoot = max(0.0, float((sign * d).max() - abs(final))) / max(abs(final), 1e-12) * 100
    band = max(0.02 * abs(final), floor_rad)
    outside = np.flatnonzero(np.abs(d - final) > band)
    settle = float(t[after][outside[-1]] - step_time_s) if outside.size else 0.0
    return StepMetrics(torque_nm, final, torque_nm / final if final else math.inf,
                       overshoot, settle)


@dataclasses.dataclass(frozen=True)
class TrackingError:
    """actual − desired over a window, in the unit of the signal."""

    rms: float
    max_abs: float
    samples: int


def tracking_error(t_desired: np.ndarray, desired: np.ndarray, t_actual: np.ndarray,
                   actual: np.ndarray, t_from: float = -math.inf,
                   t_to: float = math.inf) -> TrackingError:
    """actual − desired at the desired samples in [t_from, t_to] (actual interpolated)."""
    td, yd = np.asarray(t_desired, float), np.asarray(desired, float)
    mask = (td >= max(t_from, float(np.min(t_actual)))) & (td <= min(t_to,
                                                                       float(np.max(t_actual))))
    if not mask.any():
        raise ValueError('no overlap between the desired and the actual samples')
    error = np.interp(td[mask], t_actual, actual) - yd[mask]
    return TrackingError(float(np.sqrt(np.mean(error ** 2))), float(np.abs(error).max()),
                         int(mask.sum()))
