"""Read and write lever geometries as YAML (flat design files or ROS parameter files)."""

from __future__ import annotations

from pathlib import Path

import yaml

from vsa_ros.model.errors import ModelError
from vsa_ros.model.geometry import GEOMETRY_KEYS, LeverGeometry
from vsa_ros.model.params import mechanism_values

__all__ = ['load_geometry', 'dump_geometry']


def load_geometry(path: str | Path) -> LeverGeometry:
    """Load a geometry from `path`.

    Accepts a flat mapping of `GEOMETRY_KEYS`, or a ROS parameter file
    (``<node or /**>: ros__parameters: mechanism: {...}``) such as config/mechanism.yaml.

    Raises:
        FileNotFoundError: no such file.
        ModelError: the file holds no geometry, or an invalid one (names the key).
    """
    with open(path, encoding='utf-8') as stream:
        data = yaml.safe_load(stream)
    if not isinstance(data, dict):
        raise ModelError('params', str(path), 'is not a YAML mapping')
    if not set(data) & set(GEOMETRY_KEYS):
        mechanism_values(path)        # refuses a misspelt mechanism key, naming the closest
        for block in data.values():
            if isinstance(block, dict) and isinstance(block.get('ros__parameters'), dict):
                mechanism = block['ros__parameters'].get('mechanism')
                if isinstance(mechanism, dict):
                    data = {k: v for k, v in mechanism.items() if k in GEOMETRY_KEYS}
                    break
        else:
            raise ModelError('params', str(path), 'holds no lever geometry keys')
    return LeverGeometry.from_mapping(data)


def dump_geometry(geometry: LeverGeometry, header: str = '') -> str:
    """YAML text of a geometry (loadable by `load_geometry`), with an optional comment."""
    lines = [f'# {line}' for line in header.splitlines()]
    body = yaml.safe_dump(geometry.as_dict(), sort_keys=False, default_flow_style=False)
    return '\n'.join(lines + [body.rstrip()]) + '\n'
