"""Motion benchmark: trajectories tracked by the simulated joint, across processes, at 1x
real time; the natural frequency identified from torque sines; the commander's CPU per
trajectory sample. Each figure with the dynamics feed-forward on and off.

The joint runs as ``vsa-bringup sim`` in its own process. Its motors are set to 8 rad/s
(sim motor.profile_velocity_rad_s, commander motion.max_motor_speed_rad_s): the 2 s ramp
from 0.1 to 2.0 N·m/rad needs 6.6 rad/s at its soft end, more than the default 3 rad/s
motor limit, with which the commander rejects that trajectory (as it should).

Last line: one JSON object (sine_rms_rad, ramp_max_dev_rad, natural_freq_err_pct,
sample_us_median, and the same with _ff_off).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import yaml

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(100 + os.getpid() % 50))

import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from std_msgs.msg import String  # noqa: E402

from vsa_ros.analysis.dynamics import fit_second_order, frequency_point  # noqa: E402
from vsa_ros.control.trajectory import (  # noqa: E402
    DesiredState,
    MotionLimits,
    plan_trajectory,
    TrajectoryRequest,
)
from vsa_ros.experiment.dynamic import sine_frequencies, TrackProtocol  # noqa: E402
from vsa_ros.model.build import joint_model  # noqa: E402
from vsa_ros.model.params import joint_from_yaml  # noqa: E402
from vsa_ros.nodes.joint_client import JointClient  # noqa: E402
from vsa_ros.paths import config_file  # noqa: E402

MOTOR_SPEED = 8.0
INERTIA = 2.0e-5
Q, K = 'finger_joint', 'finger_joint_stiffness'


def sample_us(feedforward: bool, runs: int = 20) -> float:
    """Median commander CPU per trajectory sample: interpolation, inverse solve, feed-forward
    (the whole plan of a 4 s, 100 Hz trajectory, divided by its samples)."""
    joint = joint_model(joint_from_yaml(), INERTIA)
    t, q, qd = TrackProtocol(sine_periods=2).sine()
    request = TrajectoryRequest((Q, K), tuple(t), tuple((a, 1.0) for a in q),
                                tuple((b, 0.0) for b in qd))
    limits = MotionLimits(max_motor_speed_rad_s=MOTOR_SPEED, feedforward=feedforward)
    times = []
    for _ in range(runs):
        start = time.process_time()
        plan = plan_trajectory(joint, request, DesiredState(0.0, 1.0), limits, 0.0)
        times.append((time.process_time() - start) / len(plan.times_s) * 1e6)
    return statistics.median(times)


def _config(feedforward: bool) -> Path:
    folder = Path(tempfile.mkdtemp(prefix='bench_motion_'))
    for name in ('mechanism.yaml', 'sim.yaml', 'pot_sensor.yaml', 'commander.yaml'):
        shutil.copy(config_file(name), folder / name)
    for name, node, key, value in (
            ('sim.yaml', '/**/sim_plant', ('motor', 'profile_velocity_rad_s'), MOTOR_SPEED),
            ('commander.yaml', '/**/commander', ('motion', 'max_motor_speed_rad_s'),
             MOTOR_SPEED),
            ('commander.yaml', '/**/commander', ('motion', 'feedforward'), feedforward)):
        data = yaml.safe_load((folder / name).read_text())
        data[node]['ros__parameters'].setdefault(key[0], {})[key[1]] = value
        (folder / name).write_text(yaml.safe_dump(data))
    return folder


class Joint:
    """vsa-bringup sim in its own process, a client here."""

    def __init__(self, feedforward: bool) -> None:
        self.folder = _config(feedforward)
        self.proc = subprocess.Popen(
            [sys.executable, '-m', 'vsa_ros.nodes.entry', 'bringup', 'sim', '--namespace',
             'motion',
             '--config-dir', str(self.folder)], stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL)
        self.client = JointClient('/motion', name='bench_motion')
        self.excite = self.client.create_publisher(String, 'sim/excitation', 10)
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.client)
        import threading
        threading.Thread(target=self.executor.spin, daemon=True).start()
        if not self.client.wait_for_joint(60.0):
            raise RuntimeError('the simulated joint did not come up')

    def run(self, times, columns, velocities) -> dict:
        c = self.client
        c.start_recording()
        _, states, message = c.run_trajectory(times, columns, velocities)
        if 'succeeded' not in states:
            raise RuntimeError(message)
        time.sleep(1.0)
        return {k: np.array(v) for k, v in c.stop_recording().items()}

    def close(self) -> None:
        self.executor.shutdown()
        self.client.destroy_node()
        self.proc.send_signal(signal.SIGINT)
        try:
            self.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        shutil.rmtree(self.folder, ignore_errors=True)


def sine_rms(joint: Joint) -> float:
    """±0.3 rad at 0.5 Hz around 0 at k = 1.0, RMS of truth − desired over periods 2…5."""
    joint.client.command(1.0, 0.0)
    t, q, qd = TrackProtocol(sine_periods=5).sine()
    series = joint.run(t, {Q: q, K: np.full_like(t, 1.0)}, {Q: qd, K: np.zeros_like(t)})
    desired, truth = series['desired'], series['truth']
    t0 = desired[0, 0]
    window = (desired[:, 0] >= t0 + 2.0) & (desired[:, 0] <= t0 + 10.0)
    error = np.interp(desired[window, 0], truth[:, 0], truth[:, 1]) - desired[window, 1]
    return float(np.sqrt(np.mean(error ** 2)))


def ramp_deviation(joint: Joint) -> float:
    """k 0.1 → 2.0 N·m/rad in 2 s at q = 0.2 rad: largest |q − 0.2| during and 1 s after."""
    joint.client.command(0.1, 0.2)
    protocol = TrackProtocol(ramp_from_nm_per_rad=0.1, ramp_to_nm_per_rad=2.0, ramp_s=2.0,
                             ramp_position_rad=0.2)
    t, k, rate = protocol.ramp()
    series = joint.run(t, {Q: np.full_like(t, 0.2), K: k}, {Q: np.zeros_like(t), K: rate})
    desired, truth = series['desired'], series['truth']
    t0 = desired[0, 0]
    window = (truth[:, 0] >= t0) & (truth[:, 0] <= t0 + 3.0)
    return float(np.abs(truth[window, 1] - 0.2).max())


def natural_frequency_error(joint: Joint) -> tuple[float, float]:
    """Stepped torque sines at k = 1.0 (the plant applies them at 1 kHz); % error of the
    fitted natural frequency against √(k/I), and the fitted damping ratio."""
    c = joint.client
    c.command(1.0, 0.0)
    expected = math.sqrt(1.0 / INERTIA) / (2 * math.pi)
    freqs, response = [], []
    for f in sine_frequencies(expected, 9):
        cycles, settle = 16, 8
        total = (cycles + settle) / f
        c.start_recording()
        joint.excite.publish(String(data=json.dumps({
            'kind': 'sine', 'amplitude_nm': 0.01, 'frequency_hz': float(f),
            'duration_s': total})))
        time.sleep(total + 0.3)
        truth = np.array(c.stop_recording()['truth'])
        active = np.flatnonzero(truth[:, 3] != 0.0)
        rows = truth[active[0]:active[-1] + 1]
        rows = rows[rows[:, 0] >= rows[0, 0] + settle / f]
        freqs.append(f)
        response.append(frequency_point(rows[:, 0], rows[:, 3], rows[:, 1], f))
    fit = fit_second_order(np.array(freqs), np.array(response))
    return 100.0 * (fit.natural_frequency_hz / expected - 1.0), fit.damping_ratio


def main() -> None:
    results = {}
    rclpy.init()
    try:
        for ff in (True, False):
            suffix = '' if ff else '_ff_off'
            results['sample_us_median' + suffix] = sample_us(ff)
            joint = Joint(ff)
            try:
                results['sine_rms_rad' + suffix] = sine_rms(joint)
                results['ramp_max_dev_rad' + suffix] = ramp_deviation(joint)
                if ff:
                    err, zeta = natural_frequency_error(joint)
                    results['natural_freq_err_pct'] = err
                    results['damping_ratio'] = zeta
            finally:
                joint.close()
            print(f'feed-forward {"on" if ff else "off"}: sine RMS '
                  f'{results["sine_rms_rad" + suffix] * 1e3:.2f} mrad, ramp max deviation '
                  f'{results["ramp_max_dev_rad" + suffix] * 1e3:.2f} mrad, '
                  f'{results["sample_us_median" + suffix]:.1f} µs per sample', flush=True)
    finally:
        rclpy.try_shutdown()
    print(f'natural frequency at k = 1.0: {results["natural_freq_err_pct"]:+.2f} % against '
          f'√(k/I) = {math.sqrt(1 / INERTIA) / (2 * math.pi):.2f} Hz; damping ratio '
          f'{results["damping_ratio"]:.3f} (sim: b = 1e-3 N·m·s/rad gives 0.112, plus dry '
          'friction)')
    print(json.dumps({k: round(v, 5) for k, v in results.items()}))


if __name__ == '__main__':
    main()
