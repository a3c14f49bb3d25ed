"""Trajectory files for ``vsa-ctl trajectory``: CSV with a header row.

Columns: ``time_s`` (time from the start, strictly increasing, first > 0) and one or both
of ``position_rad`` and ``stiffness_nm_per_rad``; optional ``velocity_rad_s`` and
``stiffness_rate_nm_per_rad_s`` (both given or neither for a joint). Blank lines and lines
starting with ``#`` are skipped. Errors name the line and the column.
"""

from __future__ import annotations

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


def read_trajectory_csv(path: str | Path) -> TrajectoryFile:
    """Raises TrajectoryFileError naming the file, line and column of the first problem."""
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
    unknown = [h for h in header if h != 'time_s' and h not in COLUMNS]
    if 'time_s' not in header or unknown:
        raise TrajectoryFileError(f'{path}:{rows[0][0]}: header {header}: needs time_s and '
                                  f'columns of {sorted(COLUMNS)}' +
                                  (f'; unknown {unknown}' if unknown else ''))
    if not {'position_rad', 'stiffness_nm_per_rad'} & set(header):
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
    positions = {COLUMNS[c][0]: data[c] for c in ('position_rad', 'stiffness_nm_per_rad')
                 if c in data}
    rates = {COLUMNS[c][0]: data[c] for c in ('velocity_rad_s', 'stiffness_rate_nm_per_rad_s')
             if c in data}
    if rates and set(rates) != set(positions):
        raise TrajectoryFileError(f'{path}: give a velocity column for every joint or none')
    return TrajectoryFile(data['time_s'], positions, rates or None)
