"""The dynamic experiments as data (the thesis has none, §5.3): frequency response, step
load, tracking. Frequencies, amplitudes and durations per stiffness. No ROS, no time.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

__all__ = ['FrequencyProtocol', 'SHORT_FREQUENCY', 'sine_frequencies', 'natural_frequency_hz',
           'StepProtocol', 'SHORT_STEP', 'TrackProtocol', 'SHORT_TRACK']


def natural_frequency_hz(stiffness_nm_per_rad: float, inertia_kg_m2: float) -> float:
    """√(k/I) / 2π."""
    return math.sqrt(stiffness_nm_per_rad / inertia_kg_m2) / (2 * math.pi)


def sine_frequencies(natural_hz: float, count: int) -> np.ndarray:
    """`count` frequencies from 0.3 to 2.5 × the expected resonance, denser near it (the
    peak decides the fit)."""
    u = np.linspace(-1.0, 1.0, count)
    ratio = np.exp(np.sign(u) * np.abs(u) ** 1.5 * np.where(u < 0, math.log(1 / 0.3),
                                                              math.log(2.5)))
    return np.round(natural_hz * ratio, 3)


@dataclasses.dataclass(frozen=True)
class FrequencyProtocol:
    """Stepped sines of external torque (sim) or of the equilibrium position (hardware).

    Attributes:
        stiffnesses_nm_per_rad: a run (one bag) per stiffness, at q = position_rad.
        frequencies: per run, this many sines around √(k/I).
        deflection_rad: amplitude of each sine as the static deflection it would cause
            (torque amplitude = k · deflection; position amplitude = deflection).
        cycles: periods measured per sine, after `settle_cycles` periods let settle.
    """

    stiffnesses_nm_per_rad: tuple[float, ...] = (0.3, 1.0, 2.0)
    frequencies: int = 11
    deflection_rad: float = 0.01
    cycles: int = 20
    settle_cycles: int = 10
    position_rad: float = 0.0


SHORT_FREQUENCY = FrequencyProtocol(stiffnesses_nm_per_rad=(1.0,), frequencies=7, cycles=10,
                                    settle_cycles=6)


@dataclasses.dataclass(frozen=True)
class StepProtocol:
    """A step of external torque at each stiffness, held `hold_s`, then removed.

    Attributes:
        deflection_rad: the step's torque as the deflection it should cause (τ = k · d).
    """

    stiffnesses_nm_per_rad: tuple[float, ...] = (0.3, 1.0, 2.0)
    deflection_rad: float = 0.05
    hold_s: float = 1.5
    position_rad: float = 0.0


SHORT_STEP = StepProtocol(stiffnesses_nm_per_rad=(0.5, 1.5), hold_s=0.8)


@dataclasses.dataclass(frozen=True)
class TrackProtocol:
    """A position sine at a fixed stiffness, then a stiffness ramp at a fixed position.

    Attributes:
        sine_amplitude_rad, sine_frequency_hz, sine_periods, sine_stiffness_nm_per_rad
        ramp_from_nm_per_rad, ramp_to_nm_per_rad, ramp_s, ramp_position_rad
    """

    sine_amplitude_rad: float = 0.3
    sine_frequency_hz: float = 0.5
    sine_periods: int = 5
    sine_stiffness_nm_per_rad: float = 1.0
    ramp_from_nm_per_rad: float = 0.3
    ramp_to_nm_per_rad: float = 1.5
    ramp_s: float = 4.0
    ramp_position_rad: float = 0.2
    sample_s: float = 0.05

    def sine(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(times, positions, velocities) of the sine's waypoints (from its start)."""
        w = 2 * math.pi * self.sine_frequency_hz
        t = np.arange(1, round(self.sine_periods / self.sine_frequency_hz / self.sample_s)
                      + 1) * self.sample_s
        return t, self.sine_amplitude_rad * np.sin(w * t), \
            self.sine_amplitude_rad * w * np.cos(w * t)

    def ramp(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(times, stiffnesses, rates) of a linear ramp, then 1 s held at its end."""
        rate = (self.ramp_to_nm_per_rad - self.ramp_from_nm_per_rad) / self.ramp_s
        t = np.arange(1, round(self.ramp_s / self.sample_s) + 1) * self.sample_s
        k = self.ramp_from_nm_per_rad + rate * t
        rates = np.full_like(t, rate)
        rates[-1] = 0.0
        return np.append(t, t[-1] + 1.0), np.append(k, k[-1]), np.append(rates, 0.0)


SHORT_TRACK = TrackProtocol(sine_amplitude_rad=0.2, sine_periods=2, ramp_from_nm_per_rad=0.4,
                            ramp_to_nm_per_rad=1.0, ramp_s=2.5)
