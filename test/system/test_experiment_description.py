"""vsa-experiment on one joint of a coupled description (the hand in MuJoCo, its true
index_dip not the believed one), then the analysis and the calibration from its bags alone;
what it refuses before anything starts."""

import json
from pathlib import Path
import subprocess
import sys

import pytest

from vsa_ros.analysis import analyse_run, read_run
from vsa_ros.analysis.report import write_report
from vsa_ros.analysis.stiffness import repeatability

PREFIX = Path(sys.prefix)


def _experiment(tmp_path, *args, timeout=240):
    return subprocess.run(
        [str(PREFIX / 'bin/vsa-experiment'), 'stiffness', '--out', str(tmp_path),
         '--no-progress', *args], capture_output=True, text=True, timeout=timeout)


def test_a_joint_of_the_hand_is_measured_and_calibrated_to_its_truth(tmp_path):
    from vsa_ros.model.build import model_from_file
    from vsa_ros.sim.truth import write_truth_description
    truth = write_truth_description(tmp_path / 'truth', 'hand', {
        'index_dip': {'spring_rate_scale': 1.1, 'joint_radius_scale': 0.95}})
    sim_truth = tmp_path / 'truth' / 'sim_truth.yaml'
    sim_truth.write_text(f'/**/hand_sim:\n  ros__parameters:\n    truth_file: {truth}\n')
    bags_dir = tmp_path / 'bags'
    done = _experiment(bags_dir, '--description', 'hand', '--joint', 'index_dip',
                       '--namespace', 'exp_hand', '--lever-angles', '20,40',
                       '--joint-angles', '10', '--arms', '20,40', '--repeats', '1',
                       '--hold-stiffness', '1.0', '--realtime-factor', '3',
                       '--params', str(sim_truth))
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    bags = sorted(p for p in bags_dir.iterdir() if (p / 'metadata.yaml').is_file())
    assert len(bags) == 2
    run = read_run(bags[-1])
    assert run.settings['channel.joint'] == 'index_dip'
    assert run.settings['channel.lever_upper'] == 'index_dip_lever_upper'
    assert run.settings['description'] == 'hand' and run.settings['plant'] == 'mujoco'
    assert all(s.lever_upper_rad == s.lever_upper_rad for s in run.steps)    # recorded
    result = analyse_run(run)
    # The others (held by their motors) give: less than commanded, as the model says.
    assert result.expected_nm_per_rad < 0.97 * result.stiffness_cmd_nm_per_rad
    assert result.stiffness_nm_per_rad == pytest.approx(result.expected_nm_per_rad, rel=0.05)
    assert result.fit.r_squared >= 0.99
    report = write_report([result], repeatability([result]), tmp_path / 'report')
    assert 'k expected' in report.read_text() and 'index_dip' in report.read_text()
    # vsa-calibrate on the two runs: the dip's true spring rate and radius, and a
    # calibrated copy of the hand with them.
    out = tmp_path / 'calibrated_hand.yaml'
    fit = subprocess.run([str(PREFIX / 'bin/vsa-calibrate'), str(bags_dir), '--out',
                          str(out), '--json', '--bootstrap', '0'], capture_output=True,
                         text=True, timeout=120)
    assert fit.returncode == 0, fit.stderr
    summary = json.loads(fit.stdout.strip().splitlines()[-1])['index_dip']
    assert 'scale.spring_rate_n_per_mm' in summary, summary
    true_hand, calibrated = model_from_file(truth), model_from_file(out)
    i = true_hand.joint_names.index('index_dip')
    true_rate = true_hand.joints[i].curve.scale.spring_rate_n_per_mm
    assert summary['scale.spring_rate_n_per_mm']['value'] == pytest.approx(true_rate,
                                                                           rel=0.01)
    assert calibrated.joints[i].joint_radius_m == pytest.approx(
        true_hand.joints[i].joint_radius_m, rel=0.01)
    assert calibrated.joints[0].joint_radius_m == true_hand.joints[0].joint_radius_m


def test_what_cannot_run_is_refused_before_anything_starts(tmp_path):
    done = _experiment(tmp_path, '--description', 'finger', timeout=60)
    assert done.returncode == 2 and "give one of ['finger_mcp'" in done.stderr, done.stderr
    assert not any(tmp_path.iterdir())                    # nothing started, nothing written
