"""Trajectory files for ``vsa-ctl trajectory``: CSV with a header row.

Columns: ``time_s`` (time from the start, strictly increasing, first > 0) and one or both
of ``position_rad`` and ``stiffness_nm_per_rad``; optional ``velocity_rad_s`` and
``stiffness_rate_nm_per_rad_s`` (both given or neither for a joint). Those are the single
joint's (finger_joint); a description of several joints has them per joint, the joint's
name first: ``index_mcp.position_rad``, ``index_mcp.stiffness_nm_per_rad``, ... (joints
without a column are held where they are). Blank lines and lines starting with ``#`` are
skipped. Errors name the line and the column.
"""

from __future__ import annotations

from collections.abc import Sequence
import csv
import dataclasses
import math
from pathlib import Path

__all__ = ['TrajectoryFile', 'TrajectoryFileError', 'read_trajectory_csv', 'COLUMNS']

#: CSV column -> (joint name, field)
COLUMNS = {
    'position_rad': ('finger_joint', 'positions'),
    'stiffness_nm_per_rad': ('finger_joint_stiffness', 'positions'),
    'velocity_rad_s': ('finger_joint', 'velocities'),
    'stiffness_rate_nm_per_rad_s': ('finger_joint_stiffness', 'velocities'),
}


class TrajectoryFileError(ValueError):
    pass


@dataclasses.dataclass(frozen=True)
class TrajectoryFile:
    """What `make_trajectory` takes: times, positions per joint, velocities per joint."""

    times_s: list[float]
    positions: dict[str, list[float]]
    velocities: dict[str, list[float]] | None


def _column(header: str, joints: Sequence[str] | None, default: str) -> tuple[str, str] | None:
    """(trajectory joint name, field) of a header cell; None: not a column we know."""
    joint, _, quantity = header.rpartition('.')
    if quantity not in COLUMNS or (joint and joints is not None and joint not in joints):
        return None
    name, field = COLUMNS[quantity]
    return name.replace('finger_joint', joint or default, 1), field


def read_trajectory_csv(path: str | Path, joints: Sequence[str] | None = None,
                        default_joint: str = 'finger_joint') -> TrajectoryFile:
    """Raises TrajectoryFileError naming the file, line and column of the first problem.

    Args:
        joints: the joints ``<joint>.<column>`` may name (None: any).
        default_joint: the joint of the bare columns (``position_rad`` ...).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding='utf-8')
    except OSError as exc:
        raise TrajectoryFileError(f'{path}: cannot read ({exc})') from exc
    rows = [(n, line) for n, line in enumerate(text.splitlines(), 1)
            if line.strip() and not line.lstrip().startswith('#')]
    if not rows:
        raise TrajectoryFileError(f'{path}: empty')
    header = [h.strip() for h in next(csv.reader([rows[0][1]]))]
    columns = {h: _column(h, joints, default_joint) for h in header if h != 'time_s'}
    unknown = [h for h, c in columns.items() if c is None]
    if 'time_s' not in header or unknown:
        raise TrajectoryFileError(f'{path}:{rows[0][0]}: header {header}: needs time_s and '
                                  f'columns of {sorted(COLUMNS)}, bare or as '
                                  f'<joint>.<column>' + (f' with a joint of {list(joints)}'
                                                         if joints is not None else '') +
                                  (f'; unknown {unknown}' if unknown else ''))
    if not any(c[1] == 'positions' for c in columns.values()):
        raise TrajectoryFileError(f'{path}:{rows[0][0]}: needs position_rad and/or '
                                  'stiffness_nm_per_rad')
    data: dict[str, list[float]] = {h: [] for h in header}
    for number, line in rows[1:]:
        cells = [c.strip() for c in next(csv.reader([line]))]
        if len(cells) != len(header):
            raise TrajectoryFileError(f'{path}:{number}: {len(cells)} values for '
                                      f'{len(header)} columns')
        for name, cell in zip(header, cells, strict=True):
            try:
                value = float(cell)
            except ValueError:
                raise TrajectoryFileError(f'{path}:{number}: {name}={cell!r}: not a number'
                                          ) from None
            if not math.isfinite(value):
                raise TrajectoryFileError(f'{path}:{number}: {name}={cell!r}: not finite')
            data[name].append(value)
    if not data['time_s']:
        raise TrajectoryFileError(f'{path}: no points')
    positions = {c[0]: data[h] for h, c in columns.items() if c[1] == 'positions'}
    rates = {c[0]: data[h] for h, c in columns.items() if c[1] == 'velocities'}
    if rates and set(rates) != set(positions):
        raise TrajectoryFileError(f'{path}: give a velocity column for every joint or none')
    return TrajectoryFile(data['time_s'], positions, rates or None)
