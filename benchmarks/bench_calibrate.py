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
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(60 + os.getpid() % 40))

from vsa_ros.cli.calibration_check import true_stiffness_errors_pct  # noqa: E402
from vsa_ros.experiment import plan_runs, SHORT_PROTOCOL  # noqa: E402
from vsa_ros.model.params import build_joint, mechanism_values  # noqa: E402
from vsa_ros.paths import config_file  # noqa: E402
from vsa_ros.sim.truth import write_truth_files  # noqa: E402

PREFIX = Path(sys.prefix)
NS = 'bench_cal'
TRUTH = {'spring': 1.08, 'pretension_mm': 1.0, 'radius': 0.95,
         'coulomb_nm': 5e-4, 'tension_ratio': 0.002}


def main() -> None:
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
    print(f'spring rate fitted {spring:.4f} N/mm (true '
          f'{1.892 * TRUTH["spring"]:.4f}); unidentifiable {summary["unidentifiable"]}')
    print(json.dumps({'calibrate_s': round(calibrate_s, 2),
                      'stiffness_err_pct_before': round(max(before), 2),
                      'stiffness_err_pct_after': round(max(after), 2),
                      'rms_residual_before': summary['rms_residual_before'],
                      'rms_residual_after': summary['rms_residual_after']}))


if __name__ == '__main__':
    main()
