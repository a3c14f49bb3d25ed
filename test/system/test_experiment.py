"""vsa-experiment on the simulated joint, then vsa-analyze on its bags; Ctrl-C mid-run."""

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import pytest
from rosbags.rosbag2 import Reader

from vsa_ros.analysis import analyse_run, read_run

PREFIX = Path(sys.prefix)


def _experiment(tmp_path, *args, namespace, **popen):
    return subprocess.Popen(
        [str(PREFIX / 'bin/vsa-experiment'), 'stiffness', '--out', str(tmp_path),
         '--namespace', namespace, '--no-progress', *args],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **popen)


def test_short_experiment_recovers_the_commanded_stiffness(tmp_path):
    proc = _experiment(tmp_path, '--lever-angles', '20,40', '--joint-angles', '0',
                       '--arms', '20,40', '--repeats', '1', '--realtime-factor', '3',
                       namespace='exp_full')
    out, _ = proc.communicate(timeout=240)
    assert proc.returncode == 0, out
    bags = sorted(p for p in tmp_path.iterdir() if (p / 'metadata.yaml').is_file())
    assert len(bags) == 2
    for bag in bags:
        result = analyse_run(read_run(bag))
        assert result.in_linear_range == 5          # 2 loads on, then off in reverse
        assert result.stiffness_nm_per_rad == pytest.approx(result.stiffness_cmd_nm_per_rad,
                                                            rel=0.05)
        assert result.fit.r_squared >= 0.99
    run = read_run(bags[0])
    assert run.settings['lever_angle_deg'] == '20.0'
    assert [s.index for s in run.steps] == list(range(5))
    assert [s.arm_m for s in run.steps] == [0.0, 0.02, 0.04, 0.02, 0.0]
    assert [s.branch for s in run.steps] == ['loading'] * 3 + ['unloading'] * 2
    assert run.steps[-1].torque_nm == 0.0
    # The unloading branch comes back to where loading started, within the friction band.
    assert abs(run.steps[-1].position_rad - run.steps[0].position_rad) < 2e-3
    assert all(s.motor_upper_rad == s.motor_upper_rad for s in run.steps)   # recorded


def test_ctrl_c_leaves_valid_bags(tmp_path):
    # Started with SIGINT ignored, as a shell script's `vsa-experiment ... &` starts it
    # (no job control): Ctrl-C must still stop it.
    proc = _experiment(tmp_path, '--load-ramp-s', '0', '--lever-angles', '20,30,40',
                       '--joint-angles', '0', '--realtime-factor', '3',
                       '--repeats', '1', namespace='exp_interrupt',
                       preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
    try:
        deadline = time.monotonic() + 120
        topics = {0: 0, 1: 0}                         # run -> topics its recorder took
        closed = 0
        while time.monotonic() < deadline and not (closed and topics[1] == topics[0] > 0):
            line = proc.stdout.readline()
            if 'bag closed' in line:
                closed += 1
            elif ': recording /' in line:
                topics[min(closed, 1)] += 1
        assert closed and topics[1] == topics[0], ('no second run recording', topics)
        time.sleep(0.5)                               # its messages flowing (300/s)
        os.kill(proc.pid, signal.SIGINT)              # in the middle of the second run
        out = proc.communicate(timeout=60)[0]
        assert proc.returncode == 130, out[-3000:]
    finally:
        if proc.poll() is None:
            proc.kill()
    bags = [p for p in tmp_path.iterdir() if p.is_dir()]
    assert len(bags) == 2
    for bag in bags:
        assert (bag / 'metadata.yaml').is_file(), f'{bag} was left open'
        with Reader(bag) as reader:
            assert reader.message_count > 0
