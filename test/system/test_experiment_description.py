"""vsa-experiment on one joint of a coupled description (the hand in MuJoCo), then the
analysis from its bag alone; what it refuses before anything starts."""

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


def test_a_joint_of_the_hand_meets_the_stiffness_its_model_expects(tmp_path):
    done = _experiment(tmp_path, '--description', 'hand', '--joint', 'index_dip',
                       '--namespace', 'exp_hand', '--lever-angles', '40',
                       '--joint-angles', '10', '--arms', '20,40', '--repeats', '1',
                       '--hold-stiffness', '1.0', '--realtime-factor', '3')
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    bags = sorted(p for p in tmp_path.iterdir() if (p / 'metadata.yaml').is_file())
    assert len(bags) == 1
    run = read_run(bags[0])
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


def test_what_cannot_run_is_refused_before_anything_starts(tmp_path):
    done = _experiment(tmp_path, '--description', 'finger', timeout=60)
    assert done.returncode == 2 and "give one of ['finger_mcp'" in done.stderr, done.stderr
    assert not any(tmp_path.iterdir())                    # nothing started, nothing written


def test_the_dynamic_experiments_say_they_need_the_single_joints_plant(tmp_path):
    done = subprocess.run([str(PREFIX / 'bin/vsa-experiment'), 'step-load', '--out',
                           str(tmp_path), '--description', 'finger', '--joint', 'finger_dip'],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and 'no sim/excitation' in done.stderr, done.stderr
