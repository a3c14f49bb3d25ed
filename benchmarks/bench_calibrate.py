"""Calibration benchmark: a perturbed simulated joint, the shortened protocol recorded as
bags, vsa-calibrate on them, and the commanded-vs-true stiffness before and after.

The sim's true mechanism differs from config/mechanism.yaml by what a user would meet
(spring rate +8 %, pretension +1 mm, joint radius -5 %, dry friction on: sim truth file in
a temporary directory). ``vsa-experiment stiffness --short`` records the runs (real nodes,
DDS, bags); ``vsa-calibrate`` fits them (timed: calibrate_s, goal <= 30 s on 2 cores);
then the joint is started twice more, with and without calibrated.yaml, and every setting
of the protocol is commanded while sim/stiffness (the true stiffness) is read:
stiffness_err_pct_before / _after are the worst |true - commanded| / commanded (goal
after <= 3). Last line: one JSON object.

Then the hand (issue 19): every one of its nine joints' true mechanism differs from
hand.yaml's (spring rate, joint radius, pretension: `HAND_TRUTH`, hand_sim's truth_file);
with the hand sim running (3x real time), ``vsa-experiment stiffness --connect
--description hand --joint J`` records two lever settings of each joint in turn, the
others held, and ``vsa-calibrate`` writes the calibrated hand: calibrate_hand_s is the
time from the first recording to that file (goal <= 300 s). Every joint is then set and
the sim's K measured (sim/measure_stiffness) with the believed and with the calibrated
hand: hand_stiffness_err_pct_before / _after are the worst |K_ii - commanded| / commanded
(goal after <= 3).

Then coverage (issue 20), offline (`calibration.rehearsal`: the plant's physics stepped
without ROS): `COVERAGE_TRUTHS` random perturbed joints (spring rate ±10 %, pretension
+0…1 mm, radius ±5 %, dry friction 0.1–1 mN·m, tension friction 0–0.5 %), each run through
the shortened protocol and calibrated: friction_err_pct_after is the worst |fitted − true|
/ true dry friction (goal <= 20), coverage_2sigma_pct the share of (truth, key) estimates
within 2σ (goal >= 90; coverage_2sigma_pct_worst_key for the worst key alone),
coverage_3sigma_pct within 3σ. ``--coverage-only`` runs just that part.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import tempfile
import time

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(60 + os.getpid() % 40))

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'test' / 'system'))
from calibration_check import (  # noqa: E402
    hand_stiffness_errors_pct,
    true_stiffness_errors_pct,
)

from vsa_ros.experiment import plan_runs, SHORT_PROTOCOL  # noqa: E402
from vsa_ros.model.params import build_joint, mechanism_values  # noqa: E402
from vsa_ros.paths import config_file  # noqa: E402
from vsa_ros.sim.truth import write_truth_description, write_truth_files  # noqa: E402

PREFIX = Path(sys.prefix)
NS = 'bench_cal'
TRUTH = {'spring': 1.08, 'pretension_mm': 1.0, 'radius': 0.95,
         'coulomb_nm': 5e-4, 'tension_ratio': 0.002}


HAND_NS = 'bench_hand_cal'
#: Per joint of each finger (mcp, pip, dip): spring rate scale, radius scale, pretension
#: offset [mm] of the true mechanism.
HAND_TRUTH = {'mcp': (1.06, 1.03, 0.4), 'pip': (0.94, 0.97, 0.2), 'dip': (1.08, 1.04, 0.5)}
#: The setting the stiffness is checked at: (N*m/rad, rad) per joint of each finger.
HAND_CHECK = {'mcp': (1.2, 0.2), 'pip': (0.8, 0.3), 'dip': (0.4, 0.2)}
HOLD_NM_PER_RAD = 1.2


def hand_part(work: Path) -> dict[str, float]:
    """calibrate_hand_s and the hand's stiffness errors before and after."""
    from vsa_ros.model.build import model_from_file
    hand = model_from_file(config_file('hand.yaml'))
    changes = {}
    for joint in hand.joint_names:
        spring, radius, pretension = HAND_TRUTH[joint.rsplit('_', 1)[1]]
        changes[joint] = {'spring_rate_scale': spring, 'joint_radius_scale': radius,
                          'pretension_offset_mm': pretension}
    truth = write_truth_description(work / 'hand_truth', 'hand', changes)
    sim_truth = work / 'hand_truth' / 'sim_truth.yaml'
    # The commander's initial hold well inside every joint's reach: the coupled solve of
    # the calibrated hand does not converge below about 0.5 N*m/rad at the mcp (noted).
    sim_truth.write_text(f'/**/hand_sim:\n  ros__parameters:\n    truth_file: {truth}\n'
                         '    realtime_factor: 3.0\n/**/hand_commander:\n  ros__parameters:\n'
                         '    initial_stiffness_nm_per_rad: 0.8\n')
    bags = work / 'hand_bags'
    proc = subprocess.Popen([str(PREFIX / 'bin/vsa-bringup'), 'hand', 'sim', '--no-object',
                             '--namespace', HAND_NS, '--ros-args', '--params-file',
                             str(sim_truth)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        start = time.monotonic()
        for joint in hand.joint_names:
            run = subprocess.run(
                [str(PREFIX / 'bin/vsa-experiment'), 'stiffness', '--connect', '--description',
                 'hand', '--joint', joint, '--namespace', HAND_NS, '--lever-angles', '20,40',
                 '--joint-angles', '10', '--arms', '20,40', '--repeats', '1',
                 '--hold-stiffness', str(HOLD_NM_PER_RAD), '--out', str(bags / joint),
                 '--no-progress'], capture_output=True, text=True)
            if run.returncode != 0:
                raise SystemExit(f'{joint}: experiment failed: {run.stderr[-2000:]}')
            print(f'  {joint} recorded at {time.monotonic() - start:.0f} s', flush=True)
        calibrated = work / 'calibrated_hand.yaml'
        fit = subprocess.run([str(PREFIX / 'bin/vsa-calibrate'), str(bags), '--out',
                              str(calibrated), '--bootstrap', '0'], capture_output=True,
                             text=True)
        calibrate_hand_s = time.monotonic() - start
        if fit.returncode != 0:
            raise SystemExit(f'vsa-calibrate (hand) failed: {fit.stderr}')
        print(fit.stdout)
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)
    setting = {j: HAND_CHECK[j.rsplit('_', 1)[1]] for j in hand.joint_names}
    before = hand_stiffness_errors_pct(config_file('hand.yaml'), [sim_truth], setting,
                                       HAND_NS)
    after = hand_stiffness_errors_pct(calibrated, [sim_truth], setting, HAND_NS)
    print('hand error before [%]:', {j: round(e, 2) for j, e in before.items()})
    print('hand error after  [%]:', {j: round(e, 2) for j, e in after.items()})
    return {'calibrate_hand_s': round(calibrate_hand_s, 1),
            'hand_stiffness_err_pct_before': round(max(before.values()), 2),
            'hand_stiffness_err_pct_after': round(max(after.values()), 2)}


COVERAGE_TRUTHS = 20


def coverage_part() -> dict[str, float]:
    """friction_err_pct_after and the coverage of σ over random truths, offline."""
    import numpy as np

    from vsa_ros.calibration.rehearsal import calibrate_random_truths
    believed = mechanism_values(config_file('mechanism.yaml'))
    z: dict[str, list[float]] = {}
    friction_err = []
    start = time.perf_counter()
    for truth, cal in calibrate_random_truths(believed, SHORT_PROTOCOL, COVERAGE_TRUTHS,
                                              seed=2026):
        true = truth.values()
        for key, (value, _) in cal.fitted.items():
            z.setdefault(key, []).append(abs(value - true[key]) / cal.sigma[key])
        friction = cal.estimates.get('friction.coulomb_nm', math.nan)
        friction_err.append(100 * abs(friction - truth.coulomb_nm) / truth.coulomb_nm)
    every = np.concatenate([np.array(v) for v in z.values()])
    per_key = {k: 100 * float(np.mean(np.array(v) <= 2.0)) for k, v in z.items()}
    print('coverage within 2 sigma per key [%]:', {k: round(v) for k, v in per_key.items()})
    return {'coverage_truths': COVERAGE_TRUTHS,
            'coverage_s': round(time.perf_counter() - start, 1),
            'friction_err_pct_after': round(max(friction_err), 2),
            'coverage_2sigma_pct': round(100 * float(np.mean(every <= 2.0)), 1),
            'coverage_2sigma_pct_worst_key': round(min(per_key.values()), 1),
            'coverage_3sigma_pct': round(100 * float(np.mean(every <= 3.0)), 1)}


def main() -> None:
    if '--coverage-only' in sys.argv[1:]:
        print(json.dumps(coverage_part()))
        return
    work = Path(tempfile.mkdtemp(prefix='bench_calibrate_'))
    sim_truth = write_truth_files(
        work, spring_rate_scale=TRUTH['spring'], pretension_offset_mm=TRUTH['pretension_mm'],
        joint_radius_scale=TRUTH['radius'], coulomb_nm=TRUTH['coulomb_nm'],
        tension_ratio=TRUTH['tension_ratio'])
    bags = work / 'bags'
    bags.mkdir()
    start = time.monotonic()
    run = subprocess.run([str(PREFIX / 'bin/vsa-experiment'), 'stiffness', '--short',
                          '--out', str(bags), '--namespace', NS, '--no-progress',
                          '--params', str(sim_truth)], capture_output=True, text=True)
    if run.returncode != 0:
        raise SystemExit(f'experiment failed: {run.stdout[-2000:]}')
    print(f'protocol recorded in {time.monotonic() - start:.0f} s')
    calibrated = work / 'calibrated.yaml'
    start = time.perf_counter()
    fit = subprocess.run([str(PREFIX / 'bin/vsa-calibrate'), str(bags), '--out',
                          str(calibrated), '--json'], capture_output=True, text=True)
    calibrate_s = time.perf_counter() - start
    if fit.returncode != 0:
        raise SystemExit(f'vsa-calibrate failed: {fit.stderr}')
    summary = json.loads(fit.stdout.strip().splitlines()[-1])
    print(calibrated.read_text())
    joint = build_joint(mechanism_values(config_file('mechanism.yaml')))
    settings = [(r.stiffness_nm_per_rad, r.position_rad) for r in plan_runs(joint,
                                                                           SHORT_PROTOCOL)]
    before = true_stiffness_errors_pct([sim_truth], settings, NS)
    after = true_stiffness_errors_pct([sim_truth, calibrated], settings, NS)
    print('settings (k, q):', [(round(k, 4), round(q, 3)) for k, q in settings])
    print('error before [%]:', [round(e, 2) for e in before])
    print('error after  [%]:', [round(e, 2) for e in after])
    spring = summary.get('scale.spring_rate_n_per_mm', {}).get('value', math.nan)
    friction = summary.get('friction.coulomb_nm', {}).get('value', math.nan)
    friction_ros_pct = 100 * abs(friction - TRUTH['coulomb_nm']) / TRUTH['coulomb_nm']
    print(f'spring rate fitted {spring:.4f} N/mm (true '
          f'{1.892 * TRUTH["spring"]:.4f}); unidentifiable {summary["unidentifiable"]}')
    hand = hand_part(work)
    coverage = coverage_part()
    print(json.dumps({'calibrate_s': round(calibrate_s, 2),
                      'friction_err_pct_ros': round(friction_ros_pct, 2),
                      'stiffness_err_pct_before': round(max(before), 2),
                      'stiffness_err_pct_after': round(max(after), 2),
                      'rms_residual_before': summary['rms_residual_before'],
                      'rms_residual_after': summary['rms_residual_after'], **hand,
                      **coverage}))


if __name__ == '__main__':
    main()
