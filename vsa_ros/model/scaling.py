"""Dimensionless model <-> SI: 1 unit of length and the force unit fixed by the real spring."""

from __future__ import annotations

import dataclasses
import math

from vsa_ros.model.errors import ModelError
from vsa_ros.model.geometry import LeverGeometry

__all__ = ['PhysicalScale', 'PROTOTYPE_SCALE']


@dataclasses.dataclass(frozen=True)
class PhysicalScale:
    """How the dimensionless lever model maps onto a built mechanism.

    The model's spring rate K_s (dimensionless) stands for the real spring's rate, so the
    force unit is ``spring_rate * unit_length / K_s``.

    Attributes:
        unit_length_mm: length of 1 model unit (motor-to-guide centre distance) [mm].
        spring_rate_n_per_mm: rate of the real spring (all parallel springs) [N/mm].
    """

    unit_length_mm: float = 50.0
    spring_rate_n_per_mm: float = 1.892

    def __post_init__(self) -> None:
        for key in ('unit_length_mm', 'spring_rate_n_per_mm'):
            value = getattr(self, key)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ModelError(key, value, 'must be a finite number > 0')

    @property
    def unit_length_m(self) -> float:
        """1 model unit [m]."""
        return self.unit_length_mm / 1000.0

    def force_unit_n(self, geometry: LeverGeometry) -> float:
        """Newtons per unit of dimensionless tension."""
        return self.spring_rate_n_per_mm * self.unit_length_mm / geometry.spring_constant

    def cable_stiffness_n_per_mm(self, geometry: LeverGeometry) -> float:
        """The cable constant K_c expressed in N/mm."""
        return geometry.cable_constant * self.force_unit_n(geometry) / self.unit_length_mm


#: The thesis prototype: 50 mm per unit, four 0.473 N/mm springs in parallel.
PROTOTYPE_SCALE = PhysicalScale()
