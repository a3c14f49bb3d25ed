"""Node parameters as data: name, default, range, unit, description.

Each family of parameters is declared beside the module that builds from it
(`model.params`, `sim.params`, `control.params`, `sensing.params`, `epos4.params`,
`hand.params`, `recording.params`, `live.params`). `nodes/_ros.py` turns each `ParamSpec`
into a ROS parameter declaration with a descriptor (rclpy then rejects an out-of-range
override at declare time, naming it); the builders check the rules no single range can
express, raising `ParameterError` naming the parameter.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
import dataclasses
import math
from pathlib import Path

__all__ = ['check_known', 'closest_name', 'did_you_mean', 'misspelt_names', 'ParamSpec',
           'ParameterError', 'Value', 'float_spec', 'node_file_values', 'node_name']

Value = float | int | str | bool | list[str]


class ParameterError(ValueError):
    """A parameter value breaks a rule; names the parameter and the value."""

    def __init__(self, name: str, value: object, reason: str) -> None:
        self.name, self.value = name, value
        super().__init__(f'parameter {name}={value!r}: {reason}')


@dataclasses.dataclass(frozen=True)
class ParamSpec:
    """One parameter. `low`/`high` bound numbers; `choices` bound strings."""

    name: str
    default: Value
    description: str
    unit: str = ''
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] = ()

    def check(self, value: Value) -> None:
        """Raise `ParameterError` when `value` is outside the spec."""
        if isinstance(self.default, list):
            if not (isinstance(value, list) and all(isinstance(v, str) for v in value)):
                raise ParameterError(self.name, value, 'must be a list of strings')
            return
        if isinstance(self.default, bool) or isinstance(self.default, str):
            if type(value) is not type(self.default):
                raise ParameterError(self.name, value, f'must be a {type(self.default).__name__}')
            if self.choices and value not in self.choices:
                raise ParameterError(self.name, value, f'must be one of {list(self.choices)}')
            return
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParameterError(self.name, value, 'must be a number')
        if isinstance(value, float) and not math.isfinite(value):
            raise ParameterError(self.name, value, 'must be finite')
        if (self.low is not None and value < self.low) or \
                (self.high is not None and value > self.high):
            raise ParameterError(self.name, value, f'must lie in [{self.low}, {self.high}]'
                                 + (f' {self.unit}' if self.unit else ''))


def float_spec(name: str, default: float, description: str, unit: str, low: float,
               high: float) -> ParamSpec:
    """A float parameter with its range (integers in the arguments become floats)."""
    return ParamSpec(name, float(default), description, unit, float(low), float(high))

def closest_name(name: str, known: Iterable[str], cutoff: float = 0.5) -> str:
    """The name of `known` closest to `name` ('' when none is close)."""
    import difflib
    close = difflib.get_close_matches(name, list(known), n=1, cutoff=cutoff)
    return close[0] if close else ''


def did_you_mean(name: str, known: Iterable[str]) -> str:
    """'; did you mean <closest>?' for an error message ('' when nothing is close)."""
    close = closest_name(name, known)
    return f'; did you mean {close}?' if close else ''


def check_known(path, flat: Mapping[str, Value], known: Sequence[str],
                groups: Sequence[str], lines: Mapping[str, int] | None = None) -> None:
    """Refuse a key of a file's `groups` (e.g. `scale`) that is none of `known`, naming
    the file (and the line: `lines` of `node_file_values`), the key and the closest known
    one: a misspelt parameter would be ignored.

    Raises:
        ParameterError: the first unknown key.
    """
    for key, value in flat.items():
        if key.split('.')[0] in groups and key not in known:
            where = f'{path}:{lines[key]}' if lines and lines.get(key) else path
            raise ParameterError(key, value,
                                 f'{where}: no such parameter{did_you_mean(key, known)}')


def misspelt_names(given: Iterable[str], declared: Sequence[str]) -> list[tuple[str, str]]:
    """The names of `given` (a node's parameter overrides: its file blocks, the wildcard
    block, -p) that look like a parameter of `declared` and are none: a dotted name in a
    group (`motor.`, `scale.` ...) the node declares, or a plain name close to a declared
    one. With the closest declared name ('' if none). Other names may be meant for other
    nodes of the same wildcard block, and pass."""
    groups = {d.split('.', 1)[0] for d in declared if '.' in d}
    plain = [d for d in declared if '.' not in d]
    known = set(declared)
    out = []
    for name in given:
        if name in known:
            continue
        if '.' in name:
            if name.split('.', 1)[0] in groups:
                out.append((name, closest_name(name, declared)))
        elif close := closest_name(name, plain, cutoff=0.85):
            out.append((name, close))
    return out


def node_name(parameter_file: str, config_dir: Path | None = None) -> str:
    """The node a parameter file is for (its one ``/**/<node>`` block).

    Raises:
        ValueError: no such block, or several.
    """
    import yaml

    from vsa_ros.paths import config_file
    path = config_dir / parameter_file if config_dir else config_file(parameter_file)
    names = [key.rsplit('/', 1)[-1] for key in yaml.safe_load(path.read_text(encoding='utf-8'))
             if key.startswith('/**/')]
    if len(names) != 1:
        raise ValueError(f'{path}: names {names or "no"} node(s); one /**/<node> block expected')
    return names[0]


def node_file_values(path, nodes: Sequence[str], lines: dict[str, int] | None = None
                     ) -> dict[str, Value]:
    """The parameters a ROS parameter file gives nodes of these names (`**` for every
    node; none named: every block), flattened to dotted names as they are declared;
    `lines` (when given) gets the line of each."""
    from vsa_ros.yaml_files import read_lined
    data = read_lined(Path(path).read_text(encoding='utf-8')) or {}
    flat: dict[str, Value] = {}
    if not isinstance(data, Mapping):
        raise ParameterError('file', str(path), 'not a ROS parameter file (node: '
                             '{ros__parameters: ...})')
    for key, block in data.items():
        if not isinstance(block or {}, Mapping) or \
                not isinstance((block or {}).get('ros__parameters') or {}, Mapping):
            raise ParameterError('file', str(path), f'not a ROS parameter file ({key!r} is no '
                                 'node: {ros__parameters: ...})')
        if not nodes or key.split('/')[-1] in nodes:
            _flatten((block or {}).get('ros__parameters') or {}, '', flat,
                     {} if lines is None else lines)
    return flat


def _flatten(tree: Mapping, prefix: str, out: dict[str, Value], lines: dict[str, int]
             ) -> None:
    for key, value in tree.items():
        if isinstance(value, Mapping):
            _flatten(value, f'{prefix}{key}.', out, lines)
        else:
            out[f'{prefix}{key}'] = value
            lines[f'{prefix}{key}'] = getattr(tree, 'key_lines', {}).get(key)
