"""The dynamic experiments, short versions, on the simulated joint, on the joint in MuJoCo
and on a joint of the finger (MuJoCo, the others held); vsa-analyze on their bags: natural
frequency against √(k/I), step-load stiffness, tracking errors."""

from pathlib import Path
import subprocess
import sys

import pytest

from vsa_ros.analysis.bags import read_dynamic_run
from vsa_ros.analysis.dynamic_report import analyse_frequency, analyse_step, analyse_track

PREFIX = Path(sys.prefix)


#: Simulated seconds per wall second asked of every run's sim (as far as the machine keeps
#: up: everything follows the sim's clock, and the analysis reads the bag's stamps).
REALTIME_FACTOR = '4'


def _run(tmp_path, command, namespace, *extra, short=True):
    out = tmp_path / command
    run = subprocess.run(
        [str(PREFIX / 'bin/vsa-experiment'), command, *['--short'] * short, '--out', str(out),
         '--namespace', namespace, '--no-progress', '--realtime-factor', REALTIME_FACTOR,
         *extra], capture_output=True, text=True, timeout=240)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-3000:]
    return sorted(p for p in out.iterdir() if (p / 'metadata.yaml').is_file())


def test_frequency_response_identifies_the_resonance(tmp_path):
    (bag,) = _run(tmp_path, 'frequency-response', 'dyn_freq')
    result = analyse_frequency(read_dynamic_run(bag))
    assert result.expected_hz == pytest.approx(35.59, abs=0.01)       # k = 1, I = 2e-5
    assert abs(result.error_pct) < 5.0, result.fit
    assert 0.05 < result.fit.damping_ratio < 0.3
    report = subprocess.run([str(PREFIX / 'bin/vsa-analyze'), str(bag.parent)],
                            capture_output=True, text=True, timeout=120)
    assert report.returncode == 0, report.stderr
    assert '## Frequency response' in report.stdout and (bag.parent / 'bode.png').is_file()


def test_step_load_gives_the_commanded_stiffness(tmp_path):
    bags = _run(tmp_path, 'step-load', 'dyn_step')
    assert len(bags) == 2
    for bag in bags:
        run = read_dynamic_run(bag)
        metrics = analyse_step(run)
        k = run.setting('stiffness_cmd_nm_per_rad')
        assert metrics.stiffness_nm_per_rad == pytest.approx(k, rel=0.05)
        assert metrics.overshoot_pct > 10.0             # lightly damped: it rings
        assert 0.0 < metrics.settling_time_s < 0.4


def test_track_follows_the_sine_and_holds_position_through_the_ramp(tmp_path):
    bags = _run(tmp_path, 'track', 'dyn_track')
    results = {r.motion: r for r in (analyse_track(read_dynamic_run(b)) for b in bags)}
    assert results['sine'].position.rms < 0.01, results['sine'].position
    assert results['ramp'].position_deviation_rad < 0.01
    assert results['ramp'].stiffness.rms < 0.05
    report = subprocess.run([str(PREFIX / 'bin/vsa-analyze'), str(bags[0].parent)],
                            capture_output=True, text=True, timeout=120)
    assert report.returncode == 0 and '## Tracking' in report.stdout, report.stderr
    assert (bags[0].parent / 'track.png').is_file()


FINGER_DIP = ('--description', 'finger', '--joint', 'finger_dip', '--hold-stiffness', '1.0')


def test_the_joint_in_mujoco_shows_its_resonance_where_the_analytic_one_does(tmp_path):
    (bag,) = _run(tmp_path, 'frequency-response', 'dyn_mj_freq', '--description', 'joint',
                  '--plant', 'mujoco')
    run = read_dynamic_run(bag)
    assert run.settings['plant'] == 'mujoco'
    assert run.setting('inertia_kg_m2') == pytest.approx(2e-5)     # the description's link
    result = analyse_frequency(run)
    assert abs(result.error_pct) < 5.0, result.fit


def test_a_step_load_on_a_joint_of_the_finger_meets_what_the_model_says(tmp_path):
    (bag,) = _run(tmp_path, 'step-load', 'dyn_finger_step', *FINGER_DIP, '--stiffness', '0.4',
                  short=False)
    run = read_dynamic_run(bag)
    assert run.settings['channel.joint'] == 'finger_dip'
    expected = run.setting('stiffness_expected_nm_per_rad')
    assert expected < 0.9 * run.setting('stiffness_cmd_nm_per_rad')    # the others give
    metrics = analyse_step(run)
    assert metrics.stiffness_nm_per_rad == pytest.approx(expected, rel=0.03)


def test_a_joint_of_the_finger_tracks_a_sine_and_a_stiffness_ramp(tmp_path):
    bags = _run(tmp_path, 'track', 'dyn_finger_track', *FINGER_DIP, '--amplitude-rad', '0.1',
                '--periods', '2', '--stiffness', '0.4', '--ramp-to', '0.8', short=False)
    results = {r.motion: r for r in (analyse_track(read_dynamic_run(b)) for b in bags)}
    assert results['sine'].position.rms < 0.01, results['sine'].position
    assert results['ramp'].position_deviation_rad < 0.01
    assert results['ramp'].stiffness.rms < 0.05
