"""Simulated-joint benchmark: setpoint -> motor_commands latency across processes, headless
plant speed, CPU of the running joint.

The joint runs as ``vsa-bringup sim`` in its own process (commander timer slowed to 1 Hz
so nearly every motor_commands message is the answer to a setpoint); this process
publishes stiffness setpoints and timestamps the first motor_commands after each.
A setpoint not answered within ANSWER_WAIT_S counts in the percentiles as that wait (a
lower bound of its latency), never dropped; how many there were is a key of its own.
Last line: one JSON object (latency_ms_median, latency_ms_p99, latency_unanswered_samples,
sim_realtime_factor, cpu_pct, machine_busy_pct).
"""

from __future__ import annotations

import json
import os
import signal
import statistics
import subprocess
import sys
import threading
import time

from _cpu import load_line, machine_busy_pct, tree_cpu_pct
import numpy as np

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(150 + os.getpid() % 50))

import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402

from vsa_ros.model import AntagonisticJoint, BUILT_LEVER, MechanismCurve  # noqa: E402
from vsa_ros.model.build import joint_model  # noqa: E402
from vsa_ros.nodes.joint_client import JointClient  # noqa: E402
from vsa_ros.sim.plant import PlantParams, PlantState, step  # noqa: E402

SAMPLES = 300
ANSWER_WAIT_S = 1.0


def sim_realtime_factor(seconds: float = 5.0) -> float:
    params = PlantParams(AntagonisticJoint(MechanismCurve.from_geometry(BUILT_LEVER)))
    upper, lower = joint_model(params.joint).solve([0.1], [0.5]).motor_rad.tolist()
    state, n = PlantState(), int(seconds / params.step_s)
    start = time.perf_counter()
    for i in range(n):
        state = step(params, state, upper, lower, 0.01 if i % 2000 > 1000 else 0.0)
    return seconds / (time.perf_counter() - start)


def main() -> None:
    busy = machine_busy_pct()
    print(load_line(busy))
    factor = sim_realtime_factor()
    print(f'plant stepping headless at 1 kHz: {factor:.1f}x real time')

    proc = subprocess.Popen([sys.executable, '-m', 'vsa_ros.nodes.entry', 'bringup', 'sim',
                             '--namespace', 'bench', '--ros-args', '-p', 'commander:rate_hz:=1.0'],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    rclpy.init()
    client = JointClient('/bench', name='bench')
    arrivals: list[float] = []
    lock = threading.Lock()

    def on_command(_msg: JointState) -> None:
        with lock:
            arrivals.append(time.perf_counter())
    client.create_subscription(JointState, 'motor_commands', on_command, 50)
    executor = SingleThreadedExecutor()
    executor.add_node(client)
    threading.Thread(target=executor.spin, daemon=True).start()
    try:
        assert client.wait_for_joint(30.0), 'joint did not come up'
        time.sleep(1.0)
        latencies, unanswered = [], 0
        for i in range(SAMPLES):
            with lock:
                arrivals.clear()
            sent = time.perf_counter()
            client.pubs['stiffness_setpoint'].publish(Float64(data=0.3 + 0.05 * (i % 2)))
            client.wait_until(lambda: bool(arrivals), ANSWER_WAIT_S, period_s=0.0005)
            with lock:
                if arrivals:
                    latencies.append((arrivals[0] - sent) * 1e3)
                else:
                    latencies.append(ANSWER_WAIT_S * 1e3)
                    unanswered += 1
            time.sleep(0.03)
        cpu = tree_cpu_pct(proc.pid, 10.0)
    finally:
        executor.shutdown()
        client.destroy_node()
        rclpy.try_shutdown()
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=20)
    median, p99 = statistics.median(latencies), float(np.percentile(latencies, 99))
    print(f'stiffness_setpoint -> motor_commands across processes: median {median:.2f} ms, '
          f'p99 {p99:.2f} ms ({SAMPLES - unanswered}/{SAMPLES} answered; an unanswered one '
          f'counts as {ANSWER_WAIT_S * 1e3:.0f} ms)')
    print(f'CPU of the running joint (sim_plant + pot_sensor + commander, one process): '
          f'{cpu:.0f} % of one core')
    print(json.dumps({'latency_ms_median': round(median, 3), 'latency_ms_p99': round(p99, 3),
                      'latency_unanswered_samples': unanswered,
                      'sim_realtime_factor': round(factor, 1), 'cpu_pct': round(cpu, 1),
                      'machine_busy_pct': round(busy, 1)}))


if __name__ == '__main__':
    main()
