"""The hand as config/hand.yaml describes it: fingers, joints, links and cable routing.

One description feeds the coupled model (`vsa_ros.hand.finger`), the MuJoCo model
(`vsa_ros.hand.mjcf`) and the nodes. Every error names the YAML key and the value.
"""

from __future__ import annotations

from collections.abc import Mapping
import dataclasses
import math
from pathlib import Path

import numpy as np

from vsa_ros.model.errors import ModelError

__all__ = ['HandDescription', 'FingerDescription', 'JointDescription', 'Crossing',
           'CableRoute', 'SimDescription', 'ObjectDescription', 'load_hand', 'lever_name',
           'SIDES', 'PLANES']

#: Signed moment-arm factor of a cable passing a joint on this side (DESIGN §3: the
#: upper cable pulls q positive, δ_u = R_M φ_u − r q).
SIDES = {'upper': 1.0, 'lower': -1.0, 'axis': 0.0}
#: How a finger's plane of motion lies; the factor on g in that plane.
PLANES = {'vertical': 1.0, 'horizontal': 0.0}


@dataclasses.dataclass(frozen=True)
class JointDescription:
    """One joint and the link it drives (SI)."""

    name: str
    length_m: float
    mass_kg: float
    com_m: float
    radius_m: float
    limit_rad: float
    mechanism: str
    #: Link (and pulley) inertia about the joint axis [kg·m²]; None: a uniform rod's.
    inertia_kg_m2: float | None = None

    @property
    def axis_inertia_kg_m2(self) -> float:
        if self.inertia_kg_m2 is not None:
            return self.inertia_kg_m2
        return self.mass_kg * (self.length_m ** 2 / 12.0 + self.com_m ** 2)


@dataclasses.dataclass(frozen=True)
class Crossing:
    """Where a cable passes a joint: its side and the pulley radius there [m]."""

    joint: str
    side: str
    radius_m: float

    @property
    def moment_arm_m(self) -> float:
        """R[c, i]: signed, positive where tension pulls q positive."""
        return SIDES[self.side] * self.radius_m


@dataclasses.dataclass(frozen=True)
class CableRoute:
    """One cable: the joint its mechanism drives, its side there, every joint it crosses
    (proximal first, its own joint last)."""

    name: str
    joint: str
    side: str
    crossings: tuple[Crossing, ...]


@dataclasses.dataclass(frozen=True)
class FingerDescription:
    """A planar chain of joints with two cables per joint.

    Attributes:
        base_xyz_m, base_yaw_rad: where the first joint axis sits in the hand frame.
        plane: 'vertical' (joint axes horizontal: the links' weight loads the joints, as
            the single joint's) or 'horizontal' (joint axes vertical: no gravity torque).
        routing: R (2N × N) [m], rows in `cables` order (per joint: upper, lower).
    """

    name: str
    base_xyz_m: tuple[float, float, float]
    base_yaw_rad: float
    joints: tuple[JointDescription, ...]
    cables: tuple[CableRoute, ...]
    routing: np.ndarray
    plane: str = 'vertical'

    @property
    def joint_names(self) -> list[str]:
        return [f'{self.name}_{j.name}' for j in self.joints]

    @property
    def cable_names(self) -> list[str]:
        return [f'{self.name}_{c.name}' for c in self.cables]


@dataclasses.dataclass(frozen=True)
class ObjectDescription:
    """The cylinder to grasp, standing upright (axis z) on a stand from the floor (z = 0)
    up to its bottom; `xyz_m` its centre."""

    radius_m: float = 0.03
    length_m: float = 0.09
    mass_kg: float = 0.1
    xyz_m: tuple[float, float, float] = (0.0, 0.0, 0.06)
    friction: float = 1.0


@dataclasses.dataclass(frozen=True)
class SimDescription:
    """MuJoCo settings: step, joint damping and dry friction, link width, the object."""

    timestep_s: float = 0.001
    damping_nm_s_per_rad: float = 0.001
    frictionloss_nm: float = 0.0001
    armature_kg_m2: float = 0.0
    hard_limit_rad: float = 1.45
    link_width_m: float = 0.016
    object: ObjectDescription | None = ObjectDescription()


@dataclasses.dataclass(frozen=True)
class HandDescription:
    """Fingers in order, the routing they use, the mechanism files by name, the sim."""

    fingers: tuple[FingerDescription, ...]
    routing_name: str
    mechanisms: Mapping[str, str]
    sim: SimDescription
    source: str = ''

    @property
    def joint_names(self) -> list[str]:
        return [n for f in self.fingers for n in f.joint_names]

    @property
    def cable_names(self) -> list[str]:
        return [n for f in self.fingers for n in f.cable_names]

    @property
    def lever_names(self) -> list[str]:
        """The lever pots, in cable_names order: `<joint>_lever_<side>`."""
        return [lever_name(c) for c in self.cable_names]

    @property
    def pot_channels(self) -> list[str]:
        """Every potentiometer of the hand: each joint's, then each lever's (joint_states)."""
        return [*self.joint_names, *self.lever_names]

    def finger(self, name: str) -> FingerDescription:
        for finger in self.fingers:
            if finger.name == name:
                return finger
        raise ModelError('finger', name, f'not one of {[f.name for f in self.fingers]}')


def lever_name(cable: str) -> str:
    """The pot on a cable's lever: index_mcp_upper -> index_mcp_lever_upper."""
    joint, side = cable.rsplit('_', 1)
    return f'{joint}_lever_{side}'


def load_hand(path: str | Path, routing: str = '', *, fingers: list[str] | None = None
              ) -> HandDescription:
    """Read a hand description (config/hand.yaml).

    Args:
        routing: a routing name to use instead of the file's ``routing``.
        fingers: keep only these fingers (in the file's order); None for all.

    Raises:
        ModelError: a missing or invalid entry (the field is its YAML path).
        OSError: the file cannot be read.
    """
    import yaml
    data = yaml.safe_load(Path(path).read_text(encoding='utf-8')) or {}
    return hand_from_mapping(data, routing, fingers=fingers, source=str(path))


def hand_from_mapping(data: Mapping, routing: str = '', *, fingers: list[str] | None = None,
                      source: str = '') -> HandDescription:
    """`load_hand` for an already parsed mapping."""
    routing_name = routing or str(data.get('routing', ''))
    routings = _mapping(data, 'routings')
    if routing_name not in routings:
        raise ModelError('routing', routing_name, f'not one of {sorted(routings)}')
    mechanisms = {str(k): str(v) for k, v in _mapping(data, 'mechanisms').items()}
    finger_data = _mapping(data, 'fingers')
    if fingers is not None:
        unknown = [f for f in fingers if f not in finger_data]
        if unknown:
            raise ModelError('fingers', unknown, f'not in {sorted(finger_data)}')
    built = tuple(_finger(str(name), spec, routings[routing_name], routing_name, mechanisms)
                  for name, spec in finger_data.items()
                  if fingers is None or name in fingers)
    if not built:
        raise ModelError('fingers', list(finger_data), 'no finger to build')
    return HandDescription(built, routing_name, mechanisms, _sim(data.get('sim') or {}),
                           source)


def _mapping(data: Mapping, key: str) -> Mapping:
    value = data.get(key)
    if not isinstance(value, Mapping) or not value:
        raise ModelError(key, value, 'missing or not a mapping')
    return value


def _number(spec: Mapping, key: str, field: str, low: float = 0.0, *,
            strict: bool = True) -> float:
    try:
        value = float(spec[key])
    except (KeyError, TypeError, ValueError) as exc:
        raise ModelError(field, spec.get(key) if isinstance(spec, Mapping) else spec,
                         'missing or not a number') from exc
    if not math.isfinite(value) or value < low or (strict and value == low):
        raise ModelError(field, value, f'must be a finite number {">" if strict else ">="} '
                         f'{low:g}')
    return value


def _joint(spec: Mapping, field: str, mechanisms: Mapping[str, str]) -> JointDescription:
    name = str(spec.get('name', ''))
    if not name.isidentifier():
        raise ModelError(f'{field}.name', name, 'must be a plain name')
    mechanism = str(spec.get('mechanism', ''))
    if mechanism not in mechanisms:
        raise ModelError(f'{field}.mechanism', mechanism, f'not one of {sorted(mechanisms)}')
    limit = _number(spec, 'limit_rad', f'{field}.limit_rad')
    if limit >= math.pi / 2:
        raise ModelError(f'{field}.limit_rad', limit, 'must lie in (0, pi/2)')
    length = _number(spec, 'length_m', f'{field}.length_m')
    com = _number(spec, 'com_m', f'{field}.com_m', strict=False)
    if com > length:
        raise ModelError(f'{field}.com_m', com, f'beyond the link length {length:g} m')
    mass = _number(spec, 'mass_kg', f'{field}.mass_kg')
    inertia = None
    if spec.get('inertia_kg_m2') is not None:
        inertia = _number(spec, 'inertia_kg_m2', f'{field}.inertia_kg_m2')
        if inertia < mass * com ** 2:
            raise ModelError(f'{field}.inertia_kg_m2', inertia, f'below m*com^2 = '
                             f'{mass * com ** 2:.3g}: no body has that')
    return JointDescription(name, length, mass, com,
                            _number(spec, 'radius_m', f'{field}.radius_m'), limit, mechanism,
                            inertia)


def _finger(name: str, spec: Mapping, routing: Mapping, routing_name: str,
            mechanisms: Mapping[str, str]) -> FingerDescription:
    field = f'fingers.{name}'
    joint_specs = spec.get('joints') if isinstance(spec, Mapping) else None
    if not isinstance(joint_specs, list) or not joint_specs:
        raise ModelError(f'{field}.joints', joint_specs, 'missing or not a list')
    joints = tuple(_joint(j, f'{field}.joints[{i}]', mechanisms)
                   for i, j in enumerate(joint_specs))
    names = [j.name for j in joints]
    if len(set(names)) != len(names):
        raise ModelError(f'{field}.joints', names, 'joint names repeat')
    base = spec.get('base') or {}
    xyz = base.get('xyz', [0.0, 0.0, 0.0])
    if not (isinstance(xyz, list) and len(xyz) == 3
            and all(isinstance(v, (int, float)) and math.isfinite(v) for v in xyz)):
        raise ModelError(f'{field}.base.xyz', xyz, 'must be three finite numbers [m]')
    yaw = float(base.get('yaw', 0.0))
    plane = str(base.get('plane', 'vertical'))
    if plane not in PLANES:
        raise ModelError(f'{field}.base.plane', plane, f'not one of {list(PLANES)}')
    cables = _cables(joints, routing, f'routings.{routing_name}')
    index = {j: i for i, j in enumerate(names)}
    matrix = np.zeros((len(cables), len(joints)))
    for row, cable in enumerate(cables):
        for crossing in cable.crossings:
            matrix[row, index[crossing.joint]] = crossing.moment_arm_m
    return FingerDescription(name, tuple(float(v) for v in xyz), yaw, joints, cables, matrix,
                             plane)


def _cables(joints: tuple[JointDescription, ...], routing: Mapping,
            field: str) -> tuple[CableRoute, ...]:
    names = [j.name for j in joints]
    unknown = [k for k in routing if k not in names]
    if unknown:
        raise ModelError(field, unknown, f'no such joints (the finger has {names})')
    cables = []
    for i, joint in enumerate(joints):
        for side in ('upper', 'lower'):
            entries = (routing.get(joint.name) or {}).get(side) or []
            crossings = [_crossing(e, f'{field}.{joint.name}.{side}[{k}]', names[:i])
                         for k, e in enumerate(entries)]
            crossed = [c.joint for c in crossings]
            if len(set(crossed)) != len(crossed):
                raise ModelError(f'{field}.{joint.name}.{side}', crossed, 'a joint repeats')
            crossings.sort(key=lambda c: names.index(c.joint))
            own = Crossing(joint.name, side, joint.radius_m)
            cables.append(CableRoute(f'{joint.name}_{side}', joint.name, side,
                                     (*crossings, own)))
    return tuple(cables)


def _crossing(entry: Mapping, field: str, proximal: list[str]) -> Crossing:
    if not isinstance(entry, Mapping):
        raise ModelError(field, entry, 'must be a mapping {joint, side, radius_m}')
    joint, side = str(entry.get('joint', '')), str(entry.get('side', ''))
    if joint not in proximal:
        raise ModelError(f'{field}.joint', joint, f'not a joint proximal to this one '
                         f'({proximal}): a cable crosses only the joints before its own')
    if side not in SIDES:
        raise ModelError(f'{field}.side', side, f'not one of {sorted(SIDES)}')
    radius = _number(entry, 'radius_m', f'{field}.radius_m', strict=False)
    if (side == 'axis') != (radius == 0.0):
        raise ModelError(f'{field}.radius_m', radius,
                         "0 exactly when the side is 'axis' (through the joint's axis)")
    return Crossing(joint, side, radius)


def _sim(spec: Mapping) -> SimDescription:
    default = SimDescription()
    values = {}
    for f in dataclasses.fields(SimDescription):
        if f.name == 'object' or f.name not in spec:
            continue
        strict = f.name in ('timestep_s', 'link_width_m', 'hard_limit_rad')
        values[f.name] = _number(spec, f.name, f'sim.{f.name}', strict=strict)
    obj = spec.get('object', {}) if 'object' in spec else {}
    if obj is None:
        return dataclasses.replace(default, object=None, **values)
    o = ObjectDescription()
    fields = {}
    for key in ('radius_m', 'length_m', 'mass_kg', 'friction'):
        if key in obj:
            fields[key] = _number(obj, key, f'sim.object.{key}')
    if 'xyz' in obj:
        fields['xyz_m'] = tuple(float(v) for v in obj['xyz'])
    return dataclasses.replace(default, object=dataclasses.replace(o, **fields), **values)
