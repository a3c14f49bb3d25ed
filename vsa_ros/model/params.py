"""The mechanism's parameters (config/mechanism.yaml) and the joint model built from them."""

from __future__ import annotations

from collections.abc import Mapping
import dataclasses
import functools
import math

from vsa_ros.model.antagonistic import AntagonisticJoint, LinkParams
from vsa_ros.model.curve import CONTROL_SWEEP_POINTS, MechanismCurve
from vsa_ros.model.errors import ModelError
from vsa_ros.model.friction import Friction
from vsa_ros.model.geometry import BUILT_LEVER, GEOMETRY_KEYS, LeverGeometry
from vsa_ros.model.scaling import PhysicalScale, PROTOTYPE_SCALE
from vsa_ros.params import float_spec as _f
from vsa_ros.params import ParameterError, ParamSpec, Value

__all__ = ['MECHANISM_PARAMS', 'mechanism_values', 'build_joint', 'joint_from_yaml']


_GEOMETRY_DOC = {
    'motor_radius': ('R_M, motor pulley radius', 0.01, 2.0),
    'spring_radius': ('R_S, spring (lever) pulley radius', 0.01, 2.0),
    'guide_radius': ('R_G, guide pulley radius', 0.01, 2.0),
    'lever_length': ('R_i, motor pulley centre to spring pulley centre', 0.01, 5.0),
    'spring_length': ('L_0, spring free length', 0.01, 5.0),
    'theta_i_deg': ('theta_i, lever angle from the x axis at zero stiffness [deg]', 0.1, 179.9),
    'spring_constant': ('K_s, spring rate (dimensionless)', 1e-3, 1e3),
    'pretension': ('L_i, spring pre-extension at zero stiffness', 0.0, 1.0),
    'cable_constant': ('K_c, cable stiffness (dimensionless)', 1.0, 1e7),
}

MECHANISM_PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec('mechanism.kind', 'lever', 'lever (constant radius) or slot (variable-radius '
              'path)', choices=('lever', 'slot')),
    ParamSpec('mechanism.path_file', '', 'slot: path CSV (vsa-design plot --mechanism slot); '
              "'' = generate it from the geometry at start"),
) + tuple(
    _f(f'mechanism.{key}', getattr(BUILT_LEVER, key), text + ' (model units)', 'unit', lo, hi)
    for key, (text, lo, hi) in _GEOMETRY_DOC.items()) + (
    _f('scale.unit_length_mm', 50.0, 'length of one model unit', 'mm', 1.0, 1000.0),
    _f('scale.spring_rate_n_per_mm', 1.892, 'rate of the real spring (all in parallel)', 'N/mm',
       1e-3, 1e3),
    _f('joint.radius_m', 0.02, 'cable radius at the joint', 'm', 1e-3, 0.2),
    _f('joint.limit_rad', 1.309, 'largest |position| a setpoint may ask', 'rad', 0.01, 1.5),
    _f('joint.max_lever_angle_deg', 80.0, 'largest lever angle the commander asks', 'deg',
       1.0, 120.0),
    _f('link.mass_kg', 0.02, 'finger link mass', 'kg', 0.0, 10.0),
    _f('link.com_m', 0.025, 'joint axis to the link centre of mass', 'm', 0.0, 1.0),
    _f('link.gravity_m_per_s2', 9.81, 'gravity (0 for a horizontal joint)', 'm/s^2', 0.0, 20.0),
    _f('friction.coulomb_nm', 0.0, 'dry friction at the joint (static torque band)', 'N*m',
       0.0, 1.0),
    _f('friction.tension_ratio', 0.0, 'dry friction of the lever pivots / slot rollers per N '
       'of cable tension, reflected to the joint', '', 0.0, 0.5),
    _f('friction.viscous_nm_s_per_rad', 0.0, 'viscous friction at the joint', 'N*m*s/rad',
       0.0, 1.0),
)

#: The groups MECHANISM_PARAMS own: a key of these that is none of them is a mistake.
MECHANISM_GROUPS = ('mechanism', 'scale', 'joint', 'link', 'friction')


def mechanism_values(path, *overlays) -> dict[str, Value]:
    """MECHANISM_PARAMS values from a ROS parameter file like config/mechanism.yaml, then
    each overlay (e.g. a calibrated.yaml) in turn, as ``--params-file`` would apply them
    (every node's block: the mechanism is everyone's).

    Raises:
        ParameterError: a key of the mechanism's groups that is no parameter (misspelt,
            with the closest one) or a value outside its range (a pretension that would
            compress the spring, a negative mass), naming the file and its line.
    """
    from vsa_ros.params import check_known, node_file_values
    specs = {s.name: s for s in MECHANISM_PARAMS}
    values = {s.name: s.default for s in MECHANISM_PARAMS}
    for file in (path, *overlays):
        lines: dict[str, int] = {}
        flat = node_file_values(file, (), lines)
        check_known(file, flat, list(values), MECHANISM_GROUPS, lines)
        for key, value in flat.items():
            if key not in specs:
                continue
            try:
                specs[key].check(value)
            except ParameterError as exc:
                raise ParameterError(key, value, f'{file}:{lines.get(key)}: '
                                     f'{str(exc).split(": ", 1)[1]} '
                                     f'({specs[key].description})') from exc
            values[key] = value
    return values


def _slot_sweep(geometry: LeverGeometry, path_file: str):
    """The slot's sweep from its path file or a freshly generated path, thinned so that
    the control spline's knots are at least 1e-4 units of deflection apart."""
    import numpy as np

    from vsa_ros.model.slot import as_sweep, generate_path, load_path_csv
    if path_file:
        try:
            radius, theta = load_path_csv(path_file)
        except OSError as exc:
            raise ModelError('path_file', path_file, f'cannot read ({exc})') from exc
    else:
        path = generate_path(geometry)
        radius, theta = path.radius, path.theta_deg
    sweep = as_sweep(geometry, radius, theta)
    keep, last = [0], 0.0
    for i, d in enumerate(sweep.deflection[1:], 1):
        if d - last >= 1e-4:
            keep.append(i)
            last = d
    keep = np.array(keep)
    return as_sweep(geometry, radius[keep], theta[keep])


@functools.lru_cache(maxsize=16)
def _lever_curve(geometry: LeverGeometry, scale: PhysicalScale, n: int) -> MechanismCurve:
    """A lever's curve, kept for the next joint of the same lever and springs (a fit's
    Jacobian steps friction, radius and pot offsets too, and the curve is most of the
    joint's cost); other springs rescale the swept one (`MechanismCurve.rescaled`).
    Curves are not changed after they are built."""
    swept = _swept_curve(geometry, scale.unit_length_mm, n)
    return swept if swept.scale == scale else swept.rescaled(scale)


@functools.lru_cache(maxsize=16)
def _swept_curve(geometry: LeverGeometry, unit_length_mm: float, n: int) -> MechanismCurve:
    """The lever swept once per geometry and unit length, at the prototype's springs."""
    return MechanismCurve.from_geometry(
        geometry, dataclasses.replace(PROTOTYPE_SCALE, unit_length_mm=unit_length_mm), n=n)


def build_joint(values: Mapping[str, Value],
                sweep_points: int = CONTROL_SWEEP_POINTS) -> AntagonisticJoint:
    """The joint model from MECHANISM_PARAMS values (a lever curve from a sweep of
    `sweep_points`; the calibration uses fewer, rebuilding it at every evaluation).

    Raises:
        ParameterError: the geometry or joint is inconsistent (names the parameter).
    """
    try:
        geometry = LeverGeometry(**{k: float(values[f'mechanism.{k}']) for k in GEOMETRY_KEYS})
        scale = PhysicalScale(float(values['scale.unit_length_mm']),
                              float(values['scale.spring_rate_n_per_mm']))
        if values.get('mechanism.kind', 'lever') == 'slot':
            curve = MechanismCurve(_slot_sweep(geometry, str(values['mechanism.path_file'])),
                                   geometry, scale)
        else:
            curve = _lever_curve(geometry, scale, sweep_points)
    except ModelError as exc:
        prefix = 'scale.' if exc.field in ('unit_length_mm', 'spring_rate_n_per_mm') \
            else 'mechanism.'
        raise ParameterError(prefix + exc.field, exc.value, exc.reason) from exc
    link = LinkParams(float(values['link.mass_kg']), float(values['link.com_m']),
                      float(values['link.gravity_m_per_s2']))
    friction = Friction(float(values['friction.coulomb_nm']),
                        float(values['friction.tension_ratio']),
                        float(values['friction.viscous_nm_s_per_rad']))
    max_lever = math.radians(float(values['joint.max_lever_angle_deg']))
    if max_lever > curve.max_lever_angle_rad:
        raise ParameterError('joint.max_lever_angle_deg', values['joint.max_lever_angle_deg'],
                             f'beyond the lever travel of this geometry '
                             f'({math.degrees(curve.max_lever_angle_rad):.1f} deg)')
    try:
        return AntagonisticJoint(curve, joint_radius_m=float(values['joint.radius_m']),
                                 link=link, joint_limit_rad=float(values['joint.limit_rad']),
                                 max_lever_angle_rad=max_lever, friction=friction)
    except ModelError as exc:
        raise ParameterError(f'joint.{exc.field}', exc.value, exc.reason) from exc


def joint_from_yaml(path=None) -> AntagonisticJoint:
    """The joint model of a mechanism parameter file (default: the installed one)."""
    from vsa_ros.paths import config_file
    return build_joint(mechanism_values(path or config_file('mechanism.yaml')))
