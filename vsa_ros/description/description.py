"""A description of fingers of cable-coupled joints: config/joint.yaml (the single joint),
config/finger.yaml (one finger of three), config/hand.yaml (three of three).

One description feeds the coupled model (`vsa_ros.model.coupled`), the MuJoCo model
(`vsa_ros.description.mjcf`) and the nodes: which fingers, joints, links, routings and mechanism
files there are, how its joints, motors and lever pots are named (`names`), the namespace
its nodes run in, the plant a simulation uses and its drive plan. Every error names the
file, the YAML key and the value; a key given twice is refused, not silently dropped.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
import dataclasses
import functools
import math
from pathlib import Path

import numpy as np

from vsa_ros.description.schema import check_shape
from vsa_ros.model.errors import ModelError

__all__ = ['Description', 'FingerDescription', 'JointDescription', 'Crossing',
           'CableRoute', 'SimDescription', 'ObjectDescription', 'Naming', 'DescriptionError',
           'JointChannels', 'SINGLE_JOINT',
           'load_description', 'description_path', 'check_drive_plan', 'mechanism_file',
           'DESCRIPTIONS', 'PLANTS', 'SIDES', 'PLANES']

#: Signed moment-arm factor of a cable passing a joint on this side (DESIGN §3: the
#: upper cable pulls q positive, δ_u = R_M φ_u − r q).
SIDES = {'upper': 1.0, 'lower': -1.0, 'axis': 0.0}
#: How a finger's plane of motion lies; the factor on g in that plane.
PLANES = {'vertical': 1.0, 'horizontal': 0.0}
#: Each part's node by default, by its parameter files under config/ (the last one's
#: ``/**/<node>`` block names it): the hand's nodes.
NODE_FILES = {'plant': ('hand_sim.yaml',), 'pots': ('hand_pots.yaml',),
              'commander': ('hand_commander.yaml',)}
#: The descriptions shipped in config/ (`description_path` takes these names).
DESCRIPTIONS = ('joint', 'finger', 'hand')
#: The simulations a description may ask for, with the most joints each simulates: the
#: single joint's own physics (one) or MuJoCo (any: None).
PLANTS = {'analytic': 1, 'mujoco': None}


class DescriptionError(ModelError):
    """A description entry is wrong: names the file and its line as well as the key and
    the value (``finger.yaml:14: fingers.finger.joints[0].lenght_m: unknown key ...``)."""

    def __init__(self, source: str, field: str, value: object, reason: str,
                 line: int | None = None, *, message: str = '') -> None:
        super().__init__(field, value, reason)
        self.source, self.line = source, line
        where = f'{source}:{line}' if line else source
        self.args = (f'{where}: {message or self.args[0]}',)

    def __str__(self) -> str:
        return self.args[0]


@dataclasses.dataclass(frozen=True)
class Naming:
    """How a description names its parts: templates over {finger}, {joint} and {side}
    (upper or lower). The defaults give the hand's names (index_mcp, index_mcp_upper,
    index_mcp_lever_upper); config/joint.yaml's give the single joint's (finger_joint,
    motor_upper, lever_upper)."""

    joint: str = '{finger}_{joint}'
    motor: str = '{finger}_{joint}_{side}'
    lever: str = '{finger}_{joint}_lever_{side}'
    #: The folder of a joint's own topics (stiffness_setpoint, ...): '{finger}_{joint}'
    #: gives index_mcp/stiffness_setpoint; '' (one joint only) puts them in the namespace.
    topics: str = '{finger}_{joint}'


@dataclasses.dataclass(frozen=True)
class JointChannels:
    """What one joint of a description is called on the topics: its angle and its lever
    pots in joint_states, its motors in motor_states, the folder of its own topics
    (stiffness_setpoint, ...; '' = the namespace). A bag of an experiment on it keeps
    them in its metadata (`settings`), so that the analysis needs no description."""

    joint: str
    lever_upper: str
    lever_lower: str
    motor_upper: str
    motor_lower: str
    folder: str = ''

    def topic(self, name: str) -> str:
        """One of the joint's own topics, relative to the namespace."""
        return f'{self.folder}/{name}' if self.folder else name

    def settings(self) -> dict[str, str]:
        return {f'channel.{f.name}': getattr(self, f.name) for f in dataclasses.fields(self)}

    @classmethod
    def from_settings(cls, settings: Mapping[str, str]) -> JointChannels:
        """The channels a bag's metadata names (a bag without them: the single joint's)."""
        return cls(**{f.name: settings.get(f'channel.{f.name}', getattr(SINGLE_JOINT, f.name))
                      for f in dataclasses.fields(cls)})


#: The single joint's names (config/joint.yaml gives the same).
SINGLE_JOINT = JointChannels('finger_joint', 'lever_upper', 'lever_lower', 'motor_upper',
                             'motor_lower')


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
    naming: Naming = Naming()

    @property
    def joint_names(self) -> list[str]:
        return [self.naming.joint.format(finger=self.name, joint=j.name) for j in self.joints]

    @property
    def cable_names(self) -> list[str]:
        """The motors, one per cable, in `cables` order."""
        return [self.naming.motor.format(finger=self.name, joint=c.joint, side=c.side)
                for c in self.cables]

    @property
    def lever_names(self) -> list[str]:
        """The lever pots, in `cables` order."""
        return [self.naming.lever.format(finger=self.name, joint=c.joint, side=c.side)
                for c in self.cables]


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
class Description:
    """Fingers in order, the routing they use, the mechanism files by name, the sim."""

    fingers: tuple[FingerDescription, ...]
    routing_name: str
    mechanisms: Mapping[str, str]
    sim: SimDescription
    source: str = ''
    #: The namespace its nodes run in unless told otherwise.
    namespace: str = 'hand'
    #: The simulation `vsa-bringup DESCRIPTION sim` starts (PLANTS).
    plant: str = 'mujoco'
    #: Its drive plan (an epos4_driver parameter file under config/); '' for none.
    drives: str = ''
    #: The parameter files (under config/, in order) of each of its nodes: part -> files;
    #: the node is the one the last file's ``/**/<node>`` block names.
    nodes: Mapping[str, tuple[str, ...]] = dataclasses.field(
        default_factory=lambda: dict(NODE_FILES))

    @property
    def joint_names(self) -> list[str]:
        return [n for f in self.fingers for n in f.joint_names]

    @property
    def cable_names(self) -> list[str]:
        return [n for f in self.fingers for n in f.cable_names]

    @property
    def lever_names(self) -> list[str]:
        """The lever pots, in cable_names order."""
        return [n for f in self.fingers for n in f.lever_names]

    @property
    def pot_channels(self) -> list[str]:
        """Every potentiometer: each lever's, then each joint's (the order of joint_states;
        the single joint's lever_upper, lever_lower, finger_joint)."""
        return [*self.lever_names, *self.joint_names]

    @property
    def labelled(self) -> bool:
        """Whether its joints' topics (and what the nodes say of a joint or finger) carry
        their names: not where the joints have the namespace's own topics (the single
        joint's `names.topics: ''`)."""
        return any(self._topic_folders.values())

    def finger(self, name: str) -> FingerDescription:
        for finger in self.fingers:
            if finger.name == name:
                return finger
        raise ModelError('finger', name, f'not one of {[f.name for f in self.fingers]}')

    def channels(self, joint: str) -> JointChannels:
        """The names of one joint's signals.

        Raises:
            ModelError: no such joint (naming the joints there are).
        """
        for finger in self.fingers:
            for j, name in zip(finger.joints, finger.joint_names, strict=True):
                if name != joint:
                    continue
                side = {c.side: i for i, c in enumerate(finger.cables) if c.joint == j.name}
                return JointChannels(name, finger.lever_names[side['upper']],
                                     finger.lever_names[side['lower']],
                                     finger.cable_names[side['upper']],
                                     finger.cable_names[side['lower']],
                                     self._topic_folders[name])
        raise ModelError('joint', joint, f'not one of {self.joint_names}')

    def joint_topic(self, joint: str, topic: str) -> str:
        """A joint's own topic, relative to the namespace (`Naming.topics`)."""
        folder = self._topic_folders[joint]
        return f'{folder}/{topic}' if folder else topic

    @functools.cached_property
    def _topic_folders(self) -> dict[str, str]:
        return {name: f.naming.topics.format(finger=f.name, joint=j.name)
                for f in self.fingers for j, name in zip(f.joints, f.joint_names, strict=True)}

    def finger_of(self, name: str) -> str:
        """The finger a joint, motor or lever pot belongs to ('' for none)."""
        return self._owners.get(name, '')

    @functools.cached_property
    def _owners(self) -> dict[str, str]:
        return {n: f.name for f in self.fingers
                for n in (*f.joint_names, *f.cable_names, *f.lever_names)}


def check_drive_plan(description: Description, drives: Sequence[str],
                     analog_channels: Sequence[str] | None, plan_file: str) -> None:
    """A drive plan covers a description: a drive for every motor, and (when
    `analog_channels` is given: the pots read on the drives' inputs) every pot wired.

    Raises:
        DescriptionError: naming the plan file, the key and what it lacks.
    """
    missing = [m for m in description.cable_names if m not in drives]
    if missing:
        raise DescriptionError(plan_file, 'buses', list(drives), f'no drive for the motors '
                               f'{missing} of {description.source or "the description"}')
    if analog_channels is not None:
        unwired = [ch for ch in description.pot_channels if ch not in analog_channels]
        if unwired:
            raise DescriptionError(plan_file, 'analog_channels', list(analog_channels),
                                   f'the pots {unwired} of '
                                   f'{description.source or "the description"} are on no '
                                   'analog input')


def description_path(name: str | Path) -> Path:
    """A description file: an existing path, or the name of one in config/ (`joint`,
    `finger`, `hand` or any `<name>.yaml` there).

    Raises:
        FileNotFoundError: neither.
    """
    from vsa_ros.paths import config_file
    path = Path(name)
    if path.is_file():
        return path
    if path.suffix or '/' in str(name):
        raise FileNotFoundError(f'{name}: no such description file')
    try:
        return config_file(f'{name}.yaml')
    except FileNotFoundError:
        raise FileNotFoundError(f'{name}: neither a description file nor one of '
                                f'{list(DESCRIPTIONS)} in config/') from None


def load_description(path: str | Path, routing: str = '', *,
                     fingers: list[str] | None = None) -> Description:
    """Read a description file strictly: every level refuses an unknown key, a value of
    the wrong kind or a key given twice; every value is checked; every mechanism file it
    names must exist and hold valid mechanism parameters.

    Args:
        routing: a routing name to use instead of the file's ``routing``.
        fingers: keep only these fingers (in the file's order); None for all.

    Raises:
        DescriptionError: what is wrong, with the file, the line and the key path.
        OSError: the file cannot be read.
    """
    from vsa_ros.yaml_files import DuplicateKey, line_of, read_lined
    source = str(path)
    try:
        data = read_lined(Path(path).read_text(encoding='utf-8')) or {}
    except DuplicateKey as exc:
        raise DescriptionError(source, str(exc.key), exc.key, str(exc).split(': ', 1)[1],
                               exc.line) from exc
    try:
        check_shape(data)
        description = description_from_mapping(data, routing, fingers=fingers, source=source)
        for name in sorted({j.mechanism for f in description.fingers for j in f.joints}):
            _check_mechanism(description, name)
        return description
    except ModelError as exc:
        raise DescriptionError(source, exc.field, exc.value, exc.reason,
                               line_of(data, exc.field), message=str(exc)) from exc


def _check_mechanism(description: Description, name: str) -> None:
    """A mechanism file exists and its values are mechanism parameters in their ranges
    (the file's own line named)."""
    from vsa_ros.model.params import mechanism_values
    from vsa_ros.params import ParameterError
    path = mechanism_file(description, name)
    try:
        mechanism_values(path)
    except (ParameterError, OSError) as exc:
        raise ModelError(f'mechanisms.{name}', str(description.mechanisms[name]),
                         str(exc)) from exc


def mechanism_file(description: Description, mechanism: str) -> Path:
    """The parameter file of a named mechanism: absolute, beside the description, or under
    the installed config/.

    Raises:
        ModelError: no such file (field ``mechanisms.<name>``).
    """
    from vsa_ros.paths import share_dir
    name = Path(description.mechanisms[mechanism])
    places = [name] if name.is_absolute() else \
        [*([Path(description.source).parent / name] if description.source else []),
         share_dir() / 'config' / name]
    for place in places:
        if place.is_file():
            return place
    raise ModelError(f'mechanisms.{mechanism}', str(name),
                     f'no such file (looked at {", ".join(map(str, places))})')


def description_from_mapping(data: Mapping, routing: str = '', *,
                             fingers: list[str] | None = None, source: str = ''
                             ) -> Description:
    """`load_description` for an already parsed mapping (its mechanism files unread).

    Raises:
        ModelError: the first key, kind or value that is wrong (its field the key path).
    """
    check_shape(data)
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
    naming = _naming(data.get('names') or {})
    built = tuple(_finger(str(name), spec, routings[routing_name], routing_name, mechanisms,
                          naming)
                  for name, spec in finger_data.items()
                  if fingers is None or name in fingers)
    if not built:
        raise ModelError('fingers', list(finger_data), 'no finger to build')
    _check_unique_names(built)
    return Description(built, routing_name, mechanisms, _sim(data.get('sim') or {}), source,
                       *_node_settings(data, built, naming))


def _node_settings(data: Mapping, fingers: tuple[FingerDescription, ...],
                   naming: Naming) -> tuple[str, str, str, dict[str, tuple[str, ...]]]:
    """(namespace, plant, drive plan, node files) of a description, checked against its
    joints."""
    folders = [naming.topics.format(finger=f.name, joint=j.name)
               for f in fingers for j in f.joints]
    if len(set(folders)) != len(folders):
        raise ModelError('names.topics', naming.topics, f'gives the joints the topic folders '
                         f"{folders}: each joint needs its own ('' only with one joint)")
    plant = data.get('plant', 'mujoco')
    if plant not in PLANTS:
        raise ModelError('plant', plant, f'not one of {list(PLANTS)}')
    if len(folders) > (PLANTS[plant] or len(folders)):
        raise ModelError('plant', plant, f'simulates {PLANTS[plant]} joint(s) at most, not '
                         f'{len(folders)} (mujoco simulates any)')
    namespace = str(data.get('namespace', 'hand')).strip('/')
    if not all(part.isidentifier() for part in namespace.split('/')):
        raise ModelError('namespace', namespace, 'must be a ROS namespace (names of letters, '
                         'digits and _ separated by /)')
    return namespace, plant, str(data.get('drives') or ''), \
        {**NODE_FILES, **{k: tuple(v) for k, v in (data.get('nodes') or {}).items()}}


def _naming(spec: Mapping) -> Naming:
    known = [f.name for f in dataclasses.fields(Naming)]
    naming = Naming(**spec)
    for key in known:
        template = getattr(naming, key)
        try:
            name = template.format(finger='f', joint='j', side='upper')
        except (KeyError, IndexError, ValueError) as exc:
            raise ModelError(f'names.{key}', template, 'a template may use {finger}, {joint} '
                             f'and {{side}} only ({exc})') from exc
        if key == 'topics' and name == '':
            continue
        if not name.isidentifier():
            raise ModelError(f'names.{key}', template, 'must give plain names (letters, '
                             'digits, _)')
    return naming


def _check_unique_names(fingers: tuple[FingerDescription, ...]) -> None:
    """Joints, motors and lever pots each have a name of their own across the description
    (a pot's name is its joint_states name, a motor's its motor_commands name)."""
    for kind, names in (('names.motor', [n for f in fingers for n in f.cable_names]),
                        ('names', [n for f in fingers
                                   for n in (*f.joint_names, *f.lever_names)])):
        repeated = sorted({n for n in names if names.count(n) > 1})
        if repeated:
            raise ModelError(kind, repeated, 'these names repeat: every joint, lever pot and '
                             'motor needs a name of its own')


def _mapping(data: Mapping, key: str) -> Mapping:
    value = data.get(key)
    if not isinstance(value, Mapping) or not value:
        raise ModelError(key, value, 'missing or not a mapping')
    return value


def _number(spec: Mapping, key: str, field: str, low: float = 0.0, *,
            strict: bool = True) -> float:
    if key not in spec:
        raise ModelError(field, None, 'missing (a number)')
    value = float(spec[key])
    if not math.isfinite(value) or value < low or (strict and value == low):
        raise ModelError(field, value, f'must be a finite number {">" if strict else ">="} '
                         f'{low:g}')
    return value


def _joint(spec: Mapping, field: str, mechanisms: Mapping[str, str]) -> JointDescription:
    name = spec.get('name', '')
    if not name.isidentifier():
        raise ModelError(f'{field}.name', name, 'must be a plain name')
    mechanism = spec.get('mechanism', '')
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
            mechanisms: Mapping[str, str], naming: Naming = Naming()) -> FingerDescription:
    field = f'fingers.{name}'
    joint_specs = spec.get('joints')
    if not joint_specs:
        raise ModelError(f'{field}.joints', joint_specs, 'missing or empty (a list of joints)')
    joints = tuple(_joint(j, f'{field}.joints[{i}]', mechanisms)
                   for i, j in enumerate(joint_specs))
    names = [j.name for j in joints]
    if len(set(names)) != len(names):
        raise ModelError(f'{field}.joints', names, 'joint names repeat')
    base = spec.get('base') or {}
    xyz = base.get('xyz', [0.0, 0.0, 0.0])
    if not all(math.isfinite(v) for v in xyz):
        raise ModelError(f'{field}.base.xyz', xyz, 'must be three finite numbers [m]')
    yaw = _number(base, 'yaw', f'{field}.base.yaw', -math.inf) if 'yaw' in base else 0.0
    plane = base.get('plane', 'vertical')
    if plane not in PLANES:
        raise ModelError(f'{field}.base.plane', plane, f'not one of {list(PLANES)}')
    cables = _cables(joints, routing, f'routings.{routing_name}')
    index = {j: i for i, j in enumerate(names)}
    matrix = np.zeros((len(cables), len(joints)))
    for row, cable in enumerate(cables):
        for crossing in cable.crossings:
            matrix[row, index[crossing.joint]] = crossing.moment_arm_m
    return FingerDescription(name, tuple(float(v) for v in xyz), yaw, joints, cables, matrix,
                             plane, naming)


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
    joint, side = entry.get('joint', ''), entry.get('side', '')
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
