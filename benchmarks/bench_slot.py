"""Slot path generation benchmark (Table 2 preset). Last line: {"slot_path_s": ...}."""

from __future__ import annotations

import json
import statistics
import time

from vsa_ros.design.params_io import load_geometry
from vsa_ros.model.slot import generate_path
from vsa_ros.paths import config_file


def main() -> None:
    geometry = load_geometry(config_file('presets/slot_table2.yaml'))
    times, path = [], None
    for _ in range(3):
        start = time.perf_counter()
        path = generate_path(geometry)
        times.append(time.perf_counter() - start)
    median = statistics.median(times)
    print(f'Table 2 slot path: L* = {path.objective:.4f} (thesis 1.1685), {path.steps} points, '
          f'{path.halvings} step halvings, median {median:.2f} s over {len(times)} runs')
    print(json.dumps({'slot_path_s': round(median, 3)}))


if __name__ == '__main__':
    main()
