"""The recorder node over DDS, and the recorded joint surviving SIGTERM and SIGKILL."""

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import pytest
import rclpy
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message
from rosbags.rosbag2 import Reader
from sensor_msgs.msg import JointState
from spin_thread import SpinThread
from std_msgs.msg import Float64

from vsa_ros.nodes._ros import events_executor
from vsa_ros.nodes.recorder import RecorderNode
from vsa_ros.recording.cli import main as vsa_bag

PREFIX = Path(sys.prefix)


def test_recorded_payloads_are_what_went_over_dds(tmp_path):
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    talker = rclpy.create_node('talker', namespace='/rec', context=ctx)
    pubs = {'a': talker.create_publisher(Float64, 'torque_estimate', 100),
            'b': talker.create_publisher(JointState, 'joint_states', 100)}
    # What DDS delivers, as a second raw subscriber sees it (padding bytes included).
    delivered = []
    for msg_type, topic in ((Float64, 'torque_estimate'), (JointState, 'joint_states')):
        talker.create_subscription(msg_type, topic, delivered.append, 1000, raw=True)
    recorder = RecorderNode(context=ctx, namespace='/rec', parameter_overrides=[
        Parameter('output_dir', value=str(tmp_path)), Parameter('experiment', value='dds'),
        Parameter('topics', value=['torque_estimate', 'joint_states'])])
    executor = events_executor(ctx)
    executor.add_node(recorder)
    executor.add_node(talker)
    spinner = SpinThread(executor)
    sent = []
    try:
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and any(
                p.get_subscription_count() == 0 for p in pubs.values()):
            time.sleep(0.05)
        for i in range(200):
            f = Float64(data=i * 0.25)
            j = JointState(name=['finger_joint'], position=[i * 1e-3])
            pubs['a'].publish(f)
            pubs['b'].publish(j)
            sent += [f, j]
            time.sleep(0.002)
        deadline = time.monotonic() + 10
        while (sum(recorder.bag.counts.values()) < len(sent) or len(delivered) < len(sent)) \
                and time.monotonic() < deadline:
            time.sleep(0.05)
    finally:
        spinner.stop()
        recorder.shutdown()
        recorder.destroy_node()
        talker.destroy_node()
        rclpy.shutdown(context=ctx)
    with Reader(recorder.bag.path) as reader:
        got = [bytes(d) for _, _, d in reader.messages()]
        types = {c.topic: c.msgtype for c in reader.connections}
    assert types == {'/rec/torque_estimate': 'std_msgs/msg/Float64',
                     '/rec/joint_states': 'sensor_msgs/msg/JointState'}
    assert len(got) == len(sent) == 400
    assert sorted(got) == sorted(delivered)
    values = sorted(deserialize_message(d, Float64).data for d in got if len(d) == 12)
    assert values == [i * 0.25 for i in range(200)]
    assert recorder.bag.path.name.endswith('_dds')


def _recorded_joint(tmp_path, *options):
    return subprocess.Popen(
        [str(PREFIX / 'bin/vsa-bringup'), 'sim', '--namespace', 'recjoint', '--record',
         '--bag-dir', str(tmp_path), *options],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def _run_then_signal(proc, sig, seconds=0.0, timeout=30, exit_timeout=30):
    """Until the joint runs (`seconds` more), then `sig`: it must exit 0 within
    `exit_timeout` s (killed if not)."""
    try:
        _wait_for(proc, 'sensors up: running', timeout)
        time.sleep(seconds)
        proc.send_signal(sig)
        assert proc.wait(timeout=exit_timeout) == 0
    finally:
        if proc.poll() is None:
            proc.kill()


def _wait_for(proc, text, timeout=30):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if text in line:
            return
    raise AssertionError(f'{text!r} not seen')


@pytest.mark.parametrize('sig', [signal.SIGTERM, signal.SIGINT])
def test_signal_leaves_a_closed_bag_with_every_topic(tmp_path, sig):
    _run_then_signal(_recorded_joint(tmp_path), sig, 1.5, exit_timeout=20)
    bag = next(tmp_path.iterdir())
    with Reader(bag) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    # However slowly a loaded machine ran the sim in those 1.5 s: every topic is in, and
    # the 100 Hz ones with at least a tenth of a second of it.
    assert {'/recjoint/motor_commands', '/recjoint/joint_states',
            '/recjoint/sim/ground_truth', '/diagnostics'} <= set(counts)
    assert min(counts[f'/recjoint/{t}'] for t in ('motor_commands', 'joint_states',
                                                  'sim/ground_truth')) >= 10, counts
    assert counts['/diagnostics'] >= 1, counts


def test_sigkill_then_repair_loses_at_most_the_last_second(tmp_path, capsys):
    # On the wall clock: the loss is measured against the wall time of the kill.
    proc = _recorded_joint(tmp_path, '--wall-clock')
    try:
        _wait_for(proc, 'sensors up: running')
        time.sleep(2.0)
        killed_ns = time.time_ns()
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    bag = next(tmp_path.iterdir())
    assert not (bag / 'metadata.yaml').exists()
    assert vsa_bag(['repair', str(bag)]) == 0
    assert 'rebuilt' in capsys.readouterr().out
    with Reader(bag) as reader:
        assert reader.message_count > 300
        assert killed_ns - reader.end_time < 1_000_000_000


def test_a_watchers_wrong_guess_of_a_type_does_not_stop_the_recorded_finger(tmp_path):
    """A client already subscribed to the finger's sim/stiffness_matrix as a Float64 (the
    plant's is a Float64MultiArray): the recording bringup still starts, and records the
    topic with its publisher's type."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    watcher = rclpy.create_node('watcher', namespace='/recguess', context=ctx)
    watcher.create_subscription(Float64, 'sim/stiffness_matrix', lambda _: None, 10)
    executor = events_executor(ctx)
    executor.add_node(watcher)
    spinner = SpinThread(executor)
    proc = subprocess.Popen(
        [str(PREFIX / 'bin/vsa-bringup'), 'finger', 'sim', '--namespace', 'recguess',
         '--record', '--bag-dir', str(tmp_path)],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        _run_then_signal(proc, signal.SIGINT, timeout=60)
    finally:
        spinner.stop()
        watcher.destroy_node()
        rclpy.shutdown(context=ctx)
    with Reader(next(tmp_path.iterdir())) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
    assert types['/recguess/sim/stiffness_matrix'] == 'std_msgs/msg/Float64MultiArray', types
