"""Dry and viscous friction of one joint and its two mechanisms, as the static model sees it.

At rest friction can hold any torque up to its break-away value, so a static joint has no
single equilibrium but a band: the external torque that balances a measured state lies in
``estimate ± band``, and a load put on (loading branch) leaves the joint short of where the
same load taken off (unloading branch) leaves it. The thesis saw this as "more linear than
expected behaviour" (§4.1.2).

    band = τ_c + μ · r_j · (T_u + T_l)

τ_c is the joint's own dry friction [N·m]; μ (``tension_ratio``) is the dry friction of
the lever pivots / slot rollers per newton of cable tension, reflected to the joint
through r_j (the sim's ``dynamics.slot_friction`` is the same quantity). Viscous friction
b [N·m·s/rad] does not act at rest; it matters to the dynamic experiments only.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from vsa_ros.model.errors import ModelError

__all__ = ['Friction', 'NO_FRICTION']


@dataclasses.dataclass(frozen=True)
class Friction:
    """Friction of the joint and its mechanisms.

    Attributes:
        coulomb_nm: dry friction at the joint [N·m].
        tension_ratio: dry friction of each mechanism per N of its cable tension,
            reflected to the joint (dimensionless).
        viscous_nm_s_per_rad: viscous friction at the joint [N·m·s/rad].
    """

    coulomb_nm: float = 0.0
    tension_ratio: float = 0.0
    viscous_nm_s_per_rad: float = 0.0

    def __post_init__(self) -> None:
        for key in ('coulomb_nm', 'tension_ratio', 'viscous_nm_s_per_rad'):
            value = getattr(self, key)
            if not (math.isfinite(value) and value >= 0.0):
                raise ModelError(key, value, 'must be a finite number >= 0')

    def band_nm(self, joint_radius_m: float, tension_upper_n, tension_lower_n) -> np.ndarray:
        """Half-width of the static torque band [N·m] at these cable tensions."""
        return self.coulomb_nm + self.tension_ratio * joint_radius_m * (
            np.asarray(tension_upper_n, dtype=float) + np.asarray(tension_lower_n, dtype=float))


NO_FRICTION = Friction()
