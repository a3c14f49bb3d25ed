"""Motion-stack benchmark: FollowJointTrajectory goal -> motion, and the /tf rate.

The simulated hand runs as ``vsa-bringup hand sim --no-object`` in its own process; this
process is the action client (as MoveIt would be). For each of `--goals` nine-joint goals
(every joint to a new angle in 2 s, alternating) it takes the wall time from sending the
goal to the first motor_commands message of its trajectory (the first with velocities: the
commander sends those only along a trajectory), after the previous goal's result. /tf is
counted over `--tf-seconds` of the wall, and per second of the hand's clock (its stamps).

Last line: one JSON object (action_goal_to_motion_ms_median, _p90, _max, goals_succeeded,
tf_rate_hz, tf_rate_hz_sim).
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import signal
import statistics
import subprocess
import sys
import threading
import time

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(150 + os.getpid() % 50))

import numpy as np  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from tf2_msgs.msg import TFMessage  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'test' / 'system'))
from motion_client import goal, MotionClient  # noqa: E402

from vsa_ros.description.description import description_path, load_description  # noqa: E402

NS = 'bench_action'


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--goals', type=int, default=20)
    parser.add_argument('--tf-seconds', type=float, default=5.0)
    args = parser.parse_args()
    joints = [n for f in load_description(description_path('hand')).fingers for n in f.joint_names]
    proc = subprocess.Popen([str(Path(sys.prefix) / 'bin/vsa-bringup'), 'hand', 'sim',
                             '--no-object', '--namespace', NS],
                            stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    client = MotionClient(NS)
    first_motion: list[float] = []
    armed = threading.Event()

    def on_commands(msg: JointState) -> None:
        if armed.is_set() and len(msg.velocity):
            first_motion.append(time.monotonic())
            armed.clear()

    client.node.create_subscription(JointState, 'motor_commands', on_commands, 100)
    tf_stamps: list[float] = []
    client.node.create_subscription(TFMessage, '/tf', lambda m: tf_stamps.append(
        m.transforms[0].header.stamp.sec + m.transforms[0].header.stamp.nanosec * 1e-9), 100)
    try:
        client.wait_running('index_pip_stiffness', 0.3)
        latencies_ms, succeeded = [], 0
        for i in range(args.goals):
            angle = 0.1 if i % 2 else 0.25
            g = goal([(2.0, {n: angle for n in joints})])
            first_motion.clear()
            armed.set()
            sent = time.monotonic()
            outcome = client.run(g)
            succeeded += outcome.code == 0
            if outcome.code:
                print(f'goal {i}: {outcome.code} {outcome.message}', file=sys.stderr)
            if first_motion:
                latencies_ms.append((first_motion[0] - sent) * 1e3)
        count = len(tf_stamps)
        start = time.monotonic()
        time.sleep(args.tf_seconds)
        wall = time.monotonic() - start
        recent = tf_stamps[count:]
        sim_s = recent[-1] - recent[0]
        figures = {
            'action_goal_to_motion_ms_median': round(statistics.median(latencies_ms), 2),
            'action_goal_to_motion_ms_p90': round(float(np.percentile(latencies_ms, 90)), 2),
            'action_goal_to_motion_ms_max': round(max(latencies_ms), 2),
            'goals': args.goals, 'goals_succeeded': succeeded,
            'latencies_ms': [round(x, 1) for x in latencies_ms],
            'tf_rate_hz': round(len(recent) / wall, 1),
            'tf_rate_hz_sim': round((len(recent) - 1) / sim_s, 1),
        }
    finally:
        client.close()
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)
    for key, value in figures.items():
        print(f'{key:36s} {value}')
    print(json.dumps(figures))
    return 0


if __name__ == '__main__':
    sys.exit(main())
