"""Slot benchmark: path generation (Table 2 preset), the sensitivity of L* to K_c with and
without the collision constraints, and the default optimisation from the Appendix A start.

Last line: one JSON object (slot_path_s, slot_optimize_s, slot_optimize_objective,
slot_optimize_ended_by).
"""

from __future__ import annotations

import json
import statistics
import time

from vsa_ros.design.optimize import optimize_slot, SLOT_START
from vsa_ros.design.params_io import load_geometry
from vsa_ros.model.slot import generate_path
from vsa_ros.paths import config_file


def main() -> None:
    geometry = load_geometry(config_file('presets/slot_table2.yaml'))
    times, path = [], None
    for _ in range(5):
        start = time.perf_counter()
        path = generate_path(geometry)
        times.append(time.perf_counter() - start)
    median = statistics.median(times)
    print(f'Table 2 slot path: L* = {path.objective:.4f} (thesis 1.1685), {path.steps} points, '
          f'{path.halvings} step halvings, ended by {path.ended_by}, median {median * 1e3:.1f} '
          f'ms over {len(times)} runs')
    print('K_c       constrained (ended by)               unconstrained')
    for kc in (10 * geometry.spring_constant, 50, 100, 500, 1000, 45000, 1e9):
        g = geometry.replace(cable_constant=kc)
        on, off = generate_path(g), generate_path(g, constraints=False)
        print(f'{kc:9.6g} {on.objective:.4f} {"(" + on.ended_by + ")":26s} {off.objective:.4f}')
    literal = generate_path(geometry, anchor_offset_deg=-3.0)
    literal_free = generate_path(geometry, anchor_offset_deg=-3.0, constraints=False)
    print(f'listing read literally (anchor at theta_i - 3 deg): {literal.objective:.4f} '
          f'({literal.ended_by}); without the collision constraints {literal_free.objective:.4f}')
    start = time.perf_counter()
    best, objective, evaluations = optimize_slot(SLOT_START)
    optimize_s = time.perf_counter() - start
    ended_by = generate_path(best).ended_by
    print(f'optimisation from the Appendix A start (L* {generate_path(SLOT_START).objective:.4f}),'
          f' population 15 x 8, 40 generations, constraints on, K_c 45000: L* {objective:.4f} '
          f'(ended by {ended_by}) in {optimize_s:.1f} s, {evaluations} path generations')
    print(best)
    print(json.dumps({'slot_path_s': round(median, 4), 'slot_optimize_s': round(optimize_s, 1),
                      'slot_optimize_objective': round(objective, 4),
                      'slot_optimize_ended_by': ended_by}))


if __name__ == '__main__':
    main()
