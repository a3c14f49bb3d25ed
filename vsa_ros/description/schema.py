"""The description format as data: which keys each level of a description may have and
what kind of value each takes. `check_shape` refuses an unknown key (naming the known ones)
or a value of the wrong kind before anything is built from it: a misspelt key would
otherwise fall back to its default without a word. The rules of the values themselves
(ranges, names, cross references) are the builders' (`description.description`).
"""

from __future__ import annotations

from collections.abc import Mapping
import dataclasses

from vsa_ros.model.errors import ModelError

__all__ = ['Shape', 'DESCRIPTION', 'check_shape']


@dataclasses.dataclass(frozen=True)
class Shape:
    """What one value may be.

    kind: 'map' (the keys of `fields`), 'names' (any plain keys, each value an `item`),
    'list' (of `item`), 'number', 'text', 'xyz' (three numbers). `nullable`: null too.
    """

    kind: str
    fields: Mapping[str, Shape] = dataclasses.field(default_factory=dict)
    item: Shape | None = None
    nullable: bool = False


NUMBER, TEXT = Shape('number'), Shape('text')
_XYZ = Shape('xyz')
_CROSSING = Shape('map', {'joint': TEXT, 'side': TEXT, 'radius_m': NUMBER})
_CABLES = Shape('map', {'upper': Shape('list', item=_CROSSING, nullable=True),
                        'lower': Shape('list', item=_CROSSING, nullable=True)}, nullable=True)
_JOINT = Shape('map', {'name': TEXT, 'length_m': NUMBER, 'mass_kg': NUMBER, 'com_m': NUMBER,
                       'radius_m': NUMBER, 'limit_rad': NUMBER, 'mechanism': TEXT,
                       'inertia_kg_m2': Shape('number', nullable=True)})
_FINGER = Shape('map', {
    'base': Shape('map', {'xyz': _XYZ, 'yaw': NUMBER, 'plane': TEXT}, nullable=True),
    'joints': Shape('list', item=_JOINT)})
_OBJECT = Shape('map', {'radius_m': NUMBER, 'length_m': NUMBER, 'mass_kg': NUMBER,
                        'xyz': _XYZ, 'friction': NUMBER}, nullable=True)
_SIM = Shape('map', {**{k: NUMBER for k in ('timestep_s', 'damping_nm_s_per_rad',
                                             'frictionloss_nm', 'armature_kg_m2',
                                             'hard_limit_rad', 'link_width_m')},
                     'object': _OBJECT}, nullable=True)
#: A whole description file (config/joint.yaml, finger.yaml, hand.yaml).
DESCRIPTION = Shape('map', {
    'namespace': TEXT, 'plant': TEXT, 'drives': Shape('text', nullable=True),
    'routing': TEXT,
    'names': Shape('map', {k: TEXT for k in ('joint', 'motor', 'lever', 'topics')},
                   nullable=True),
    'nodes': Shape('map', {k: Shape('list', item=TEXT) for k in ('plant', 'pots', 'commander')},
                   nullable=True),
    'mechanisms': Shape('names', item=TEXT),
    'fingers': Shape('names', item=_FINGER),
    'routings': Shape('names', item=Shape('names', item=_CABLES), nullable=True),
    'sim': _SIM})

_KINDS = {'map': 'a mapping', 'names': 'a mapping', 'list': 'a list', 'number': 'a number',
          'text': 'a string', 'xyz': 'three numbers [x, y, z]'}


def check_shape(value: object, shape: Shape = DESCRIPTION, field: str = '') -> None:
    """Refuse the first unknown key or wrong kind of value below `field`.

    Raises:
        ModelError: its field is the key path (``fingers.finger.joints[0].lenght_m``).
    """
    if value is None and shape.nullable:
        return
    if not _is(value, shape.kind):
        raise ModelError(field or '(top level)', value, f'must be {_KINDS[shape.kind]}')
    if shape.kind == 'list':
        for i, item in enumerate(value):
            check_shape(item, shape.item, f'{field}[{i}]')
    elif shape.kind == 'names':
        for key, item in value.items():
            check_shape(item, shape.item, _join(field, key))
    elif shape.kind == 'map':
        for key, item in value.items():
            if key not in shape.fields:
                raise UnknownKey(_join(field, key), item, list(shape.fields))
            check_shape(item, shape.fields[key], _join(field, key))


class UnknownKey(ModelError):
    """A key a level of the format does not have; names the ones it has."""

    def __init__(self, field: str, value: object, known: list[str]) -> None:
        from vsa_ros.params import did_you_mean
        super().__init__(field, value, f'unknown key (known: {", ".join(known)})'
                         + did_you_mean(field.rsplit('.', 1)[-1], known))
        self.args = (f'{field}: {self.reason}',)


def _join(field: str, key: object) -> str:
    return f'{field}.{key}' if field else str(key)


def _is(value: object, kind: str) -> bool:
    if kind in ('map', 'names'):
        return isinstance(value, Mapping)
    if kind == 'list':
        return isinstance(value, list)
    if kind == 'text':
        return isinstance(value, str)
    if kind == 'number':
        return _number(value)
    return isinstance(value, list) and len(value) == 3 and all(_number(v) for v in value)


def _number(value: object) -> bool:
    """An int or float (YAML's true/false are no numbers here; the builders check that it
    is finite and in range)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool)
