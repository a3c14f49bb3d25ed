"""Model benchmark: vectorised sweep vs the thesis loop, the commander's solve, the
calibrated descriptions' start, the optimiser.

- sweep_ms_median, loop_ratio: a 1000-point lever sweep, and the thesis' per-point loop
  (test/thesis_reference.py) over it.
- solve_us_median: the protocol of earlier figures (2000 random requests, stiffness
  0.05-3 N*m/rad at -1.2...1.2 rad, one timing each) through the solve the commander runs
  (`CoupledModel.solve_within_reach` of the single joint: a request outside the band
  clamped into it, so a solve or three).
- solve_us_median_joint, solve_us_median_hand: one setpoint the band holds (random, 2000 for
  the joint, 300 for the nine-joint hand), each timed as the least of 5 repeats (the
  machine's other work left out), the median over them.
- calibrated_start_ok: of 20 descriptions (joint, finger, hand in turn) whose every joint
  was drawn as a built one may differ (the rehearsal's generator), rehearsed offline on the
  truth and calibrated (`calibration.rehearsal`, `fit.calibrate`) into a calibrated copy
  (`write_variant`, as vsa-calibrate writes it), how many start their commander with the
  default parameters and hold the initial setpoint on the true plant (analytic for the
  joint, MuJoCo else) in closed loop: running throughout, no error event, every joint
  within start_position_err_rad_max of it. start_stiffness_err_pct_max: the worst true K_ii
  there against the setpoint's.
- optimize_s: the optimiser on the built variant, 40 generations.
- numpy_op_us: one small numpy addition, the least of 5 x 20000: how fast the machine was
  (a busy 2-core machine runs every figure above about 1.7x slower at times, measured).

Prints figures; the last line is one JSON object with those keys.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
import statistics
import sys
import tempfile
import time

import numpy as np

from vsa_ros.design.optimize import BUILT_BOUNDS, optimize_lever
from vsa_ros.model import AntagonisticJoint, BUILT_LEVER, MechanismCurve
from vsa_ros.model.build import joint_model, model_from_file
from vsa_ros.model.coupled import JointInfeasible
from vsa_ros.model.lever import sweep_lever
from vsa_ros.paths import config_file

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'test'))
from thesis_reference import thesis_lever_static_analysis  # noqa: E402

#: A start holds its setpoint when every joint rests this close to it [rad].
HOLD_TOLERANCE_RAD = 0.01
#: The closed loop: the commander's period [s] and how long the start is watched [s].
CONTROL_PERIOD_S, WATCH_S = 0.01, 3.0


def _median_s(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _least_us(fn, repeats: int = 5) -> float:
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best * 1e6


def _reachable_requests(model, count: int, rng) -> list[tuple[np.ndarray, np.ndarray]]:
    """Random setpoints the bands hold: positions over 80 % of each range, each stiffness
    drawn inside its band there (distal first: a distal joint's moves its proximal's)."""
    requests = []
    while len(requests) < count:
        q = rng.uniform(-0.8, 0.8, model.size) * model.limit_rad
        k = np.full(model.size, 1.0)
        try:
            for j in np.argsort(-model.depth, kind='stable'):
                low, high = model.stiffness_band(q, k, model.joint_names[j])
                k[j] = rng.uniform(low + 0.02 * (high - low), high - 0.02 * (high - low))
            model.solve(q, k)
        except JointInfeasible:
            continue
        requests.append((q, k))
    return requests


def _numpy_op_us() -> float:
    one = np.array([0.5])
    return min(_least_us(lambda: [one + one for _ in range(1000)]) / 1000 for _ in range(20))


def _solve_figures() -> dict[str, float]:
    joint = joint_model(AntagonisticJoint(MechanismCurve.from_geometry(BUILT_LEVER)))
    rng = np.random.default_rng(7)
    requests = list(zip(rng.uniform(0.05, 3.0, 2000), rng.uniform(-1.2, 1.2, 2000),
                        strict=True))
    per_solve = []
    for k, q0 in requests:
        start = time.perf_counter()
        joint.solve_within_reach([q0], [k])
        per_solve.append(time.perf_counter() - start)
    old = statistics.median(per_solve) * 1e6
    print(f'commander solve (clamping), the earlier protocol: median {old:.1f} us, p99 '
          f'{np.percentile(per_solve, 99) * 1e6:.1f} us over {len(requests)} requests')
    figures = {'solve_us_median': round(old, 2)}
    hand = model_from_file(config_file('hand.yaml'))
    for name, model, count in (('joint', joint, 2000), ('hand', hand, 300)):
        times = [_least_us(lambda q=q, k=k, m=model: m.solve_within_reach(q, k))
                 for q, k in _reachable_requests(model, count, rng)]
        figures[f'solve_us_median_{name}'] = round(statistics.median(times), 2)
        print(f'commander solve, {name} ({model.size} joint(s)), one reachable setpoint: '
              f'median {statistics.median(times):.1f} us (least of 5 each), p99 '
              f'{np.percentile(times, 99):.1f} us over {count}')
    return figures


def _calibrated_copy(name: str, rng, case: int, folder: str):
    """(the true description, the calibrated model): every joint drawn, rehearsed on its
    truth and calibrated from the shipped description."""
    from vsa_ros.calibration.coupled import joint_prior
    from vsa_ros.calibration.fit import calibrate
    from vsa_ros.calibration.rehearsal import random_truth, rehearse
    from vsa_ros.description.description import load_description
    from vsa_ros.description.variant import write_variant
    from vsa_ros.experiment import SHORT_PROTOCOL
    from vsa_ros.model.params import MECHANISM_PARAMS
    keys = {s.name for s in MECHANISM_PARAMS}
    believed = model_from_file(config_file(f'{name}.yaml'))
    truths, fitted = {}, {}
    for joint in believed.joint_names:
        prior = joint_prior(believed, joint)
        truth = random_truth(prior, rng)
        steps = rehearse(truth, prior, SHORT_PROTOCOL, seed=case).steps
        estimates = calibrate(prior, steps, bootstrap=0, seed=case).estimates
        truths[joint] = {k: float(v) for k, v in truth.mechanism.items()
                         if k in keys and v != prior.get(k)}
        fitted[joint] = {k: float(v) for k, v in estimates.items() if k in keys}
    true = load_description(write_variant(Path(folder) / f'true_{name}.yaml', name, truths))
    calibrated = model_from_file(write_variant(Path(folder) / f'calibrated_{name}.yaml', name,
                                               fitted))
    return true, calibrated


def _start_on_truth(true, calibrated) -> tuple[bool, float, float, str]:
    """The calibrated commander (default parameters) started against the true plant in
    closed loop: (held, worst position error [rad], worst K_ii error [%], what went wrong)."""
    from vsa_ros.control.commander import Commander, CommanderConfig, Level, Mode
    from vsa_ros.sim.params import PLANT_PARAMS
    from vsa_ros.sim.plants import build_plant, plant_specs
    values = {s.name: s.default for s in PLANT_PARAMS + plant_specs(true.plant, true)}
    values['with_object'] = False
    plant = build_plant(true.plant, true, values).plant
    try:
        core = Commander(calibrated, CommanderConfig())
    except Exception as exc:  # noqa: BLE001 - what a start that fails says is the figure
        return False, math.nan, math.nan, f'commander: {exc}'
    joints, levers = calibrated.joint_names, calibrated.description.lever_names
    motors = core.motor_names
    plant.set_state(np.zeros(calibrated.size), np.zeros(2 * calibrated.size))
    steps = max(1, round(CONTROL_PERIOD_S / plant.dt))
    errors = []
    for _ in range(round(WATCH_S / CONTROL_PERIOD_S)):
        out = plant.readout()
        events = core.on_motor_states(dict(zip(motors, out.motor_rad.tolist(), strict=True)),
                                      out.time_s)
        events += core.on_joint_states(
            {**dict(zip(levers, out.lever_rad.tolist(), strict=True)),
             **dict(zip(joints, out.position_rad.tolist(), strict=True))}, out.time_s)[1]
        targets, said = core.step(out.time_s, CONTROL_PERIOD_S)
        errors += [e.message for e in events + said if e.level is Level.ERROR]
        for _ in range(steps):
            plant.step(out.motor_rad if targets is None else targets)
    setpoint = core.setpoint
    position_err = float(np.max(np.abs(plant.readout().position_rad - setpoint.position_rad)))
    k_true = np.diag(plant.restoring_stiffness())
    k_err = float(np.max(np.abs(k_true / setpoint.stiffness_nm_per_rad - 1.0)) * 100.0)
    held = core.mode is Mode.RUNNING and not errors and position_err <= HOLD_TOLERANCE_RAD
    return held, position_err, k_err, '; '.join(errors[:2]) or f'mode {core.mode.value}'


def _calibrated_starts(count: int = 20, seed: int = 11) -> dict[str, float]:
    rng = np.random.default_rng(seed)
    ok, worst_q, worst_k = 0, 0.0, 0.0
    start = time.perf_counter()
    for case in range(count):
        name = ('joint', 'finger', 'hand')[case % 3]
        with tempfile.TemporaryDirectory() as folder:
            true, calibrated = _calibrated_copy(name, rng, case, folder)
            held, q_err, k_err, why = _start_on_truth(true, calibrated)
        ok += held
        worst_q, worst_k = max(worst_q, q_err), max(worst_k, k_err)
        print(f'  case {case:2d} {name:6s}: {"holds" if held else "FAILS"}, position error '
              f'{q_err:.4f} rad, stiffness error {k_err:.2f} %' + ('' if held else f' ({why})'),
              flush=True)
    print(f'calibrated descriptions that start and hold: {ok} of {count} '
          f'({time.perf_counter() - start:.0f} s)')
    return {'calibrated_start_ok': ok, 'calibrated_start_cases': count,
            'start_position_err_rad_max': round(worst_q, 5),
            'start_stiffness_err_pct_max': round(worst_k, 3)}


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
    machine = _numpy_op_us()
    print(f'machine: a small numpy addition {machine:.3f} us')
    solve = _solve_figures()
    starts = _calibrated_starts()

    bounds = {**BUILT_BOUNDS, 'motor_radius': (g.motor_radius, g.motor_radius),
              'guide_radius': (g.guide_radius, g.guide_radius)}
    start = time.perf_counter()
    result = optimize_lever(g, bounds, max_generations=40)
    optimize_s = time.perf_counter() - start
    print(f'optimiser (built variant, 40 generations): {optimize_s:.1f} s, '
          f'L* {result.start_objective:.4f} -> {result.objective.objective:.4f} '
          f'({result.evaluations} evaluations)')
    print(json.dumps({'sweep_ms_median': round(sweep_s * 1e3, 4),
                      'loop_ratio': round(loop_s / sweep_s, 1), **solve, **starts,
                      'optimize_s': round(optimize_s, 2), 'numpy_op_us': round(machine, 3)}))


if __name__ == '__main__':
    main()
