"""Model benchmark: vectorised sweep vs the thesis loop, setpoint solve, optimiser.

Prints figures; the last line is one JSON object with keys sweep_ms_median, loop_ratio,
solve_us_median, optimize_s.
"""

from __future__ import annotations

import json
import statistics
import time

import numpy as np

from vsa_ros.design.optimize import BUILT_BOUNDS, optimize_lever
from vsa_ros.model import AntagonisticJoint, BUILT_LEVER, MechanismCurve, solve_setpoint
from vsa_ros.model.lever import sweep_lever
from vsa_ros.model.reference import thesis_lever_static_analysis


def _median_s(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    g = BUILT_LEVER
    vector = [g.motor_radius, g.spring_radius, g.guide_radius, g.lever_length, g.spring_length,
              g.theta_i_deg, g.spring_constant, g.pretension, g.cable_constant]
    sweep_lever(g, 1000)
    sweep_s = _median_s(lambda: sweep_lever(g, 1000), 400)
    loop_s = _median_s(lambda: thesis_lever_static_analysis(vector, 1000), 5)
    print(f'1000-point sweep, vectorised: median {sweep_s * 1e3:.3f} ms')
    print(f'1000-point sweep, thesis loop port: median {loop_s * 1e3:.1f} ms '
          f'(ratio {loop_s / sweep_s:.0f}x)')

    joint = AntagonisticJoint(MechanismCurve.from_geometry(g))
    rng = np.random.default_rng(7)
    requests = list(zip(rng.uniform(0.05, 3.0, 2000), rng.uniform(-1.2, 1.2, 2000),
                        strict=True))
    per_solve = []
    for k, q0 in requests:
        start = time.perf_counter()
        solve_setpoint(joint, float(k), float(q0))
        per_solve.append(time.perf_counter() - start)
    solve_us = statistics.median(per_solve) * 1e6
    print(f'lever-model inverse solve: median {solve_us:.1f} us, '
          f'p99 {np.percentile(per_solve, 99) * 1e6:.1f} us over {len(requests)} setpoints')

    bounds = {**BUILT_BOUNDS, 'motor_radius': (g.motor_radius, g.motor_radius),
              'guide_radius': (g.guide_radius, g.guide_radius)}
    start = time.perf_counter()
    result = optimize_lever(g, bounds, max_generations=40)
    optimize_s = time.perf_counter() - start
    print(f'optimiser (built variant, 40 generations): {optimize_s:.1f} s, '
          f'L* {result.start_objective:.4f} -> {result.objective.objective:.4f} '
          f'({result.evaluations} evaluations)')
    print(json.dumps({'sweep_ms_median': round(sweep_s * 1e3, 4),
                      'loop_ratio': round(loop_s / sweep_s, 1),
                      'solve_us_median': round(solve_us, 2),
                      'optimize_s': round(optimize_s, 2)}))


if __name__ == '__main__':
    main()
