"""Lever mechanism design parameters (dimensionless, thesis Table 1) and their presets.

All lengths are in units of the motor-to-guide pulley centre distance (1 unit = 50 mm on
the prototype). Angles are in degrees where the name says so, as in the thesis tables.
"""

from __future__ import annotations

from collections.abc import Mapping
import dataclasses
import math

from vsa_ros.model.errors import ModelError

__all__ = [
    'LeverGeometry', 'BUILT_LEVER', 'UNCONSTRAINED_LEVER', 'GEOMETRY_KEYS',
    'UNCONSTRAINED_CABLE_CONSTANT',
]

#: YAML keys of a geometry, in the thesis' parameter-vector order.
GEOMETRY_KEYS = (
    'motor_radius', 'spring_radius', 'guide_radius', 'lever_length', 'spring_length',
    'theta_i_deg', 'spring_constant', 'pretension', 'cable_constant',
)


@dataclasses.dataclass(frozen=True)
class LeverGeometry:
    """One lever mechanism, dimensionless (thesis §2.2.1 names in snake case).

    Attributes:
        motor_radius: R_M, motor pulley radius.
        spring_radius: R_S, spring (lever) pulley radius.
        guide_radius: R_G, guide pulley radius.
        lever_length: R_i, motor-pulley centre to spring-pulley centre.
        spring_length: L_0, spring free length.
        theta_i_deg: θ_i, lever angle from the x axis at the zero-stiffness configuration.
        spring_constant: K_s, linear spring rate (dimensionless; chosen so T ≈ δ²).
        pretension: L_i, initial extension of the spring beyond L_0.
        cable_constant: K_c, cable stiffness (dimensionless); its stretch T/K_c adds to δ.
    """

    motor_radius: float
    spring_radius: float
    guide_radius: float
    lever_length: float
    spring_length: float
    theta_i_deg: float
    spring_constant: float
    pretension: float = 0.0
    cable_constant: float = math.inf

    def __post_init__(self) -> None:
        for key in GEOMETRY_KEYS:
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ModelError(key, value, 'must be a number')
            if math.isnan(value) or (math.isinf(value) and key != 'cable_constant'):
                raise ModelError(key, value, 'must be finite')
        for key in ('motor_radius', 'spring_radius', 'guide_radius', 'lever_length',
                    'spring_length', 'spring_constant', 'cable_constant'):
            if getattr(self, key) <= 0.0:
                raise ModelError(key, getattr(self, key), 'must be > 0')
        if self.pretension < 0.0:
            raise ModelError('pretension', self.pretension, 'must be >= 0 (spring extension)')
        if not 0.0 < self.theta_i_deg < 180.0:
            raise ModelError('theta_i_deg', self.theta_i_deg, 'must lie in (0, 180) degrees')
        if self.motor_radius + self.spring_radius >= self.lever_length:
            raise ModelError(
                'lever_length', self.lever_length,
                f'motor and spring pulleys overlap: motor_radius + spring_radius = '
                f'{self.motor_radius + self.spring_radius:.6g} must be < lever_length')

    @classmethod
    def from_mapping(cls, values: Mapping[str, object]) -> LeverGeometry:
        """Build from a YAML-style mapping with the keys of `GEOMETRY_KEYS`.

        Raises:
            ModelError: a key is missing or unknown, or a value is invalid.
        """
        unknown = sorted(set(values) - set(GEOMETRY_KEYS))
        if unknown:
            from vsa_ros.params import did_you_mean
            raise ModelError(unknown[0], values[unknown[0]], 'unknown geometry key' +
                             did_you_mean(unknown[0], GEOMETRY_KEYS))
        missing = [k for k in GEOMETRY_KEYS[:7] if k not in values]
        if missing:
            raise ModelError(missing[0], None, 'missing geometry key')
        kwargs = {k: _as_float(k, v) for k, v in values.items()}
        return cls(**kwargs)

    def as_dict(self) -> dict[str, float]:
        """The geometry as a YAML-ready mapping (keys of `GEOMETRY_KEYS`)."""
        return {k: float(getattr(self, k)) for k in GEOMETRY_KEYS}

    def replace(self, **changes: float) -> LeverGeometry:
        """A copy with some parameters changed (validated again)."""
        return dataclasses.replace(self, **changes)


def _as_float(key: str, value: object) -> float:
    if isinstance(value, str) and value.strip().lower() in ('inf', '.inf', 'infinity'):
        return math.inf
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ModelError(key, value, 'must be a number')
    return float(value)


#: The prototype as built: Table 1 constrained optimum, with the thesis script's R_M
#: (0.23944) and cable constant (485.67) from Appendix B.
BUILT_LEVER = LeverGeometry(
    motor_radius=0.23944, spring_radius=0.1498, guide_radius=0.232, lever_length=0.4958,
    spring_length=0.57977, theta_i_deg=64.663, spring_constant=3.7411, pretension=0.0,
    cable_constant=485.67,
)

#: Cable constant for the unconstrained set. The thesis does not give one; see
#: msg_docs/design_presets.md for how this value was found (objective 0.7942).
UNCONSTRAINED_CABLE_CONSTANT = 790.0

#: Table 1 unconstrained optimum.
UNCONSTRAINED_LEVER = LeverGeometry(
    motor_radius=0.3997, spring_radius=0.1612, guide_radius=0.0660, lever_length=0.6609,
    spring_length=1.4881, theta_i_deg=60.703, spring_constant=6.5383, pretension=0.0,
    cable_constant=UNCONSTRAINED_CABLE_CONSTANT,
)
