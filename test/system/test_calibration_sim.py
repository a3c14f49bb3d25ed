"""Calibration end to end on the simulated joint: a perturbed plant (spring +8 %,
pretension +1 mm, joint radius -5 %, friction on), vsa-experiment records a small
protocol, vsa-calibrate fits it, and the commander with calibrated.yaml reaches its
commanded stiffness (the sim's true one) within 3 % where the uncalibrated one misses."""

import json
from pathlib import Path
import subprocess
import sys

from calibration_check import true_stiffness_errors_pct
import pytest

from vsa_ros.model.params import mechanism_values
from vsa_ros.sim.params import sim_truth_values
from vsa_ros.sim.truth import write_truth_files

PREFIX = Path(sys.prefix)
NS = 'calsim'
SETTINGS = ((0.075, 0.0), (0.5, 0.2))            # (N*m/rad, rad): low stiffness, and not
COULOMB_NM = 5e-4                                # the plant's dry friction


@pytest.fixture(scope='module')
def calibrated(tmp_path_factory):
    work = tmp_path_factory.mktemp('calsim')
    truth = write_truth_files(work, spring_rate_scale=1.08, pretension_offset_mm=1.0,
                              joint_radius_scale=0.95, coulomb_nm=COULOMB_NM, tension_ratio=0.002)
    bags = work / 'bags'
    bags.mkdir()
    run = subprocess.run([str(PREFIX / 'bin/vsa-experiment'), 'stiffness', '--out', str(bags),
                          '--namespace', NS, '--no-progress', '--lever-angles', '10,40',
                          '--joint-angles', '0,20', '--arms', '20,40', '--repeats', '1',
                          '--realtime-factor', '3', '--params', str(truth)],
                         capture_output=True, text=True, timeout=400)
    assert run.returncode == 0, run.stdout + run.stderr
    out = work / 'calibrated.yaml'
    fit = subprocess.run([str(PREFIX / 'bin/vsa-calibrate'), str(bags), '--out', str(out),
                          '--json', '--bootstrap', '5'], capture_output=True, text=True,
                         timeout=120)
    assert fit.returncode == 0, fit.stderr
    return truth, out, json.loads(fit.stdout.strip().splitlines()[-1])


def test_the_fit_finds_the_true_mechanism(calibrated):
    truth_file, _, summary = calibrated
    true = sim_truth_values(truth_file)
    for key, tolerance in (('scale.spring_rate_n_per_mm', 0.01), ('joint.radius_m', 0.01)):
        fitted = summary[key]
        assert fitted['value'] == pytest.approx(true[key], rel=tolerance), key
        assert abs(fitted['value'] - true[key]) <= 3 * fitted['std'] + tolerance * true[key]
    pretension = summary['mechanism.pretension']['value']
    assert abs(pretension - true['mechanism.pretension']) * 50.0 < 0.2        # mm
    assert summary['rms_residual_after'] < 0.3 * summary['rms_residual_before']
    assert 'friction.viscous_nm_s_per_rad' in summary['unidentifiable']
    # The loads crept on (sim, 3x real time, the ramp sent at the clock's pace): the dry
    # friction is read at the band's edge, not 61-70 % low as with a staircase.
    friction = summary['friction.coulomb_nm']
    assert friction['value'] == pytest.approx(COULOMB_NM, rel=0.2), friction


def test_the_calibrated_commander_reaches_its_stiffness(calibrated):
    truth, overlay, _ = calibrated
    before = true_stiffness_errors_pct([truth], SETTINGS, NS)
    after = true_stiffness_errors_pct([truth, overlay], SETTINGS, NS)
    assert max(before) > 3.0, before
    assert max(after) <= 3.0, after
    # What the commander believed changed; what the plant is did not.
    assert mechanism_values(PREFIX / 'share/vsa_ros/config/mechanism.yaml', overlay)[
        'scale.spring_rate_n_per_mm'] != 1.892
