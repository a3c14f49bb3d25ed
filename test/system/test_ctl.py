"""vsa-ctl against the simulated joint (vsa-bringup sim --record in its own process):
set, a rejected value, trajectory from a file, watch, status, clear-faults, record."""

from pathlib import Path
import signal
import subprocess
import sys

import pytest
from stack_cli import _wait_running

from vsa_ros.client.table import status_lines, watch_table
from vsa_ros.client.trajectory_csv import read_trajectory_csv, TrajectoryFileError
from vsa_ros.recording.mcap_check import check_bag

PREFIX = Path(sys.prefix)
NS = 'ctltest'


@pytest.fixture(scope='module')
def joint(tmp_path_factory):
    bags = tmp_path_factory.mktemp('ctl_bags')
    proc = subprocess.Popen([str(PREFIX / 'bin/vsa-bringup'), 'sim', '--namespace', NS,
                             '--record', '--bag-dir', str(bags)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        _wait_running('--namespace', NS, '--description', 'joint')   # (loaded: not in 2 s)
        yield bags
    finally:                             # (also when it never came up: no stack left over)
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)


def ctl(*args, timeout=60):
    run = subprocess.run([str(PREFIX / 'bin/vsa-ctl'), '--namespace', NS, *args],
                         capture_output=True, text=True, timeout=timeout)
    return run.returncode, run.stdout, run.stderr


def _position():
    code, out, _ = ctl('watch', '--count', '1')
    assert code == 0, out
    line = next(ln for ln in out.splitlines() if 'position applied / measured' in ln)
    return float(line.split('/')[-1])


def test_set_both_at_once_then_a_rejected_value(joint):
    code, out, err = ctl('set', '--stiffness', '0.8', '--position', '0.25')
    assert code == 0, out + err
    assert 'succeeded' in out
    assert _position() == pytest.approx(0.25, abs=0.01)
    code, out, err = ctl('set', '--stiffness', '40')
    assert code == 1 and 'rejected' in err and 'outside the reachable' in err, out + err
    code, out, err = ctl('set', '--position', 'nan')
    assert code == 1 and 'not a finite number' in err, out + err
    code, _, err = ctl('set')
    assert code == 2 and 'give --stiffness' in err


def test_trajectory_from_a_file(joint, tmp_path):
    path = tmp_path / 'move.csv'
    path.write_text('# a short move\ntime_s,position_rad,stiffness_nm_per_rad\n'
                    '2.0,-0.1,0.6\n3.0,0.1,0.6\n')   # (from wherever the joint is)
    code, out, err = ctl('trajectory', str(path))
    assert code == 0 and 'succeeded' in out, out + err
    assert _position() == pytest.approx(0.1, abs=0.01)
    bad = tmp_path / 'bad.csv'
    bad.write_text('time_s,position_rad\n1.0,abc\n')
    code, _, err = ctl('trajectory', str(bad))
    assert code == 2 and 'bad.csv:2: position_rad=' in err


def test_watch_refreshes_and_status_summarises(joint):
    code, out, _ = ctl('watch', '--count', '3', '--period', '0.2')
    assert code == 0
    assert out.count(f'joint /{NS}') == 3 and 'lever upper / lower' in out
    assert 'running' in out
    code, out, err = ctl('status')
    assert code in (0, 1), out + err
    assert f'/{NS}/commander' in out and f'/{NS}/pot_sensor' in out


def test_clear_faults_and_recorder_control(joint):
    code, out, err = ctl('clear-faults')
    assert code == 0 and 'no fault' in out, out + err
    code, out, _ = ctl('record', 'pause')
    assert code == 0 and out.startswith('paused')
    code, out, _ = ctl('record', 'resume')
    assert code == 0 and out.startswith('recording')
    code, out, _ = ctl('record', 'split')
    assert code == 0 and 'closed' in out and '_part2' in out
    parts = sorted(p for p in joint.iterdir() if p.is_dir())
    assert (parts[0] / 'metadata.yaml').is_file()       # the first part is complete
    # What Foxglove needs, read from the file alone: cdr, ros2msg schemas that decode.
    channels, problems = check_bag(parts[0])
    assert not problems, problems
    assert {f'/{NS}/joint_states', f'/{NS}/stiffness_estimate', '/diagnostics'} <= \
        {c.topic for c in channels if c.messages}
    run = subprocess.run([str(PREFIX / 'bin/vsa-bag'), 'check', str(parts[0])],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0 and 'Foxglove can decode every topic' in run.stdout


def test_no_joint_is_a_clear_no_answer():
    run = subprocess.run([str(PREFIX / 'bin/vsa-ctl'), '--namespace', 'nobody_here',
                          '--timeout', '1', 'set', '--position', '0.1'],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 3 and 'no commander is listening' in run.stderr


# -- the pure side ------------------------------------------------------------------------
def test_trajectory_csv_reading(tmp_path):
    path = tmp_path / 't.csv'
    path.write_text('time_s,position_rad,velocity_rad_s\n0.5,0.1,0.0\n1.0,0.2,0.0\n')
    traj = read_trajectory_csv(path)
    assert traj.times_s == [0.5, 1.0] and traj.positions == {'finger_joint': [0.1, 0.2]}
    assert traj.velocities == {'finger_joint': [0.0, 0.0]}
    for text, match in (('time_s,elbow\n1,2\n', 'unknown'), ('time_s\n1\n', 'needs'),
                        ('time_s,position_rad\n1,inf\n', 'not finite'),
                        ('time_s,position_rad\n1\n', '1 values for 2 columns')):
        path.write_text(text)
        with pytest.raises(TrajectoryFileError, match=match):
            read_trajectory_csv(path)


def test_table_and_status_text():
    text = watch_table('/vsa', {'mode': 'running', 'stiffness_applied': 0.5,
                                'finger_joint': float('nan')})
    assert 'running' in text and '0.5000 / —' in text and 'nan' in text
    lines, worst = status_lines([('/vsa/a', 0, 'ok'), ('/vsa/b', 2, 'bad')])
    assert worst == 2 and lines[0].startswith('ERROR /vsa/b')
