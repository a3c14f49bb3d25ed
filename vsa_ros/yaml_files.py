"""YAML as the project reads and writes it. Read: every mapping key once, and the line of
every key and item kept (`LinedDict`, `LinedList`), so that an error names the line a
person fixes. Written back by a program (a drive plan as found, a calibrated copy of a
description): a round trip through ruamel.yaml that keeps the person's comments and order.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
import re

__all__ = ['LinedDict', 'LinedList', 'DuplicateKey', 'read_lined', 'line_of',
           'round_trip_load', 'round_trip_write']


class DuplicateKey(ValueError):
    """A mapping key given twice (PyYAML would keep the last one silently)."""

    def __init__(self, key: object, first: int, second: int) -> None:
        self.key, self.line = key, second
        super().__init__(f'{key}: given twice (lines {first} and {second}): names must be '
                         'unique')


class LinedDict(dict):
    """A mapping with the line (1-based) of itself and of each of its keys."""

    line: int | None = None
    key_lines: dict

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.key_lines = {}


class LinedList(list):
    """A sequence with the line of itself and of each of its items."""

    line: int | None = None
    item_lines: list


def read_lined(text: str) -> object:
    """Parse YAML text (safe tags only) into dicts and lists that know their lines.

    Raises:
        DuplicateKey: a key repeats in one mapping.
        yaml.YAMLError: not YAML.
    """
    import yaml

    class Loader(getattr(yaml, 'CSafeLoader', yaml.SafeLoader)):    # (libyaml: 10x faster)
        pass

    def mapping(loader: yaml.SafeLoader, node: yaml.MappingNode):
        out = LinedDict()
        out.line = node.start_mark.line + 1
        yield out
        loader.flatten_mapping(node)          # merge keys (<<) as PyYAML has them
        for key_node, value_node in node.value:
            key = loader.construct_object(key_node, deep=True)
            line = key_node.start_mark.line + 1
            if key in out:
                raise DuplicateKey(key, out.key_lines[key], line)
            out[key] = loader.construct_object(value_node, deep=True)
            out.key_lines[key] = line

    def sequence(loader: yaml.SafeLoader, node: yaml.SequenceNode):
        out = LinedList()
        out.line = node.start_mark.line + 1
        out.item_lines = [item.start_mark.line + 1 for item in node.value]
        yield out
        out.extend(loader.construct_object(item, deep=True) for item in node.value)

    Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, mapping)
    Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, sequence)
    return yaml.load(text, Loader=Loader)  # noqa: S506 (a SafeLoader)


_STEP = re.compile(r'([^.\[\]]+)|\[(\d+)\]')


def line_of(data: object, field: str) -> int | None:
    """The line of the deepest part of a dotted key path (`fingers.f.joints[0].name`) that
    `data` (from `read_lined`) has: the key itself, or where it is missing, its parent."""
    line = getattr(data, 'line', None)
    node = data
    for name, index in _STEP.findall(field):
        if index and isinstance(node, LinedList) and int(index) < len(node):
            line, node = node.item_lines[int(index)], node[int(index)]
        elif name and isinstance(node, LinedDict) and name in node:
            line, node = node.key_lines[name], node[name]
        else:
            break
    return line


def round_trip_load(path: Path):
    """A YAML file as ruamel.yaml's round-trip data (comments, order and style kept)."""
    from ruamel.yaml import YAML
    return YAML().load(Path(path).read_text(encoding='utf-8'))


def round_trip_write(data: Mapping, path: Path, header: str = '') -> Path:
    """Write round-trip data back (`header`: a comment line put first)."""
    import io

    from ruamel.yaml import YAML
    yaml = YAML()
    yaml.width = 4096            # a flow mapping stays on one line, as long as it is
    stream = io.StringIO()
    yaml.dump(data, stream)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text((f'# {header}\n' if header else '') + stream.getvalue(), encoding='utf-8')
    return path
