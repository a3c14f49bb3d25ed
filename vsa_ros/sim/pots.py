"""The simulated potentiometers and their ADC, for every plant: each channel's volts =
offset + gain · angle, Gaussian input noise (seeded), quantised to the ADC's bits and
clipped to its range; a frozen channel repeats its last reading (a fault). What the pots
node then reads, in simulation as on hardware. No ROS.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ['PotAdc']


class PotAdc:
    """Args: the channels (names, in order), each one's gain [V/rad] and offset at 0 rad
    [V]; noise (1 σ) [V], resolution [bit], full scale [V]; the noise seed."""

    def __init__(self, channels: Sequence[str], volts_per_rad: Sequence[float],
                 offset_v: Sequence[float], *, noise_std_v: float = 0.001, adc_bits: int = 12,
                 adc_range_v: float = 5.0, seed: int = 0) -> None:
        self.channels = list(channels)
        self.volts_per_rad = np.asarray(volts_per_rad, float)
        self.offset_v = np.asarray(offset_v, float)
        self.noise_std_v = float(noise_std_v)
        self.range_v = float(adc_range_v)
        self.lsb_v = adc_range_v / (2 ** adc_bits - 1)
        self._rng = np.random.default_rng(seed)
        self._last: np.ndarray | None = None

    def sample(self, angles_rad: np.ndarray, frozen: np.ndarray | None = None) -> np.ndarray:
        """Volts per channel for true angles [rad]; a `frozen` channel repeats its last
        reading."""
        volts = self.offset_v + self.volts_per_rad * np.asarray(angles_rad, float)
        if self.noise_std_v > 0:
            volts = volts + self._rng.normal(0.0, self.noise_std_v, volts.size)
        volts = np.round(np.clip(volts, 0.0, self.range_v) / self.lsb_v) * self.lsb_v
        if frozen is not None and frozen.any() and self._last is not None:
            volts = np.where(frozen, self._last, volts)
        self._last = volts
        return volts

    def reading(self, volts: np.ndarray) -> np.ndarray:
        """The angles [rad] the nominal calibration reads from volts."""
        return (np.asarray(volts, float) - self.offset_v) / self.volts_per_rad
