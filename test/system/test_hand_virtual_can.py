"""vsa-bringup hand virtual_can as its own process: 18 VirtualEpos4 on 9 virtual buses,
the driver over CANopen, MuJoCo on the emulated drives' motors, the 27 pots on the drives'
analog inputs and hand_pots turning their volts into joint_states (the hardware's chain).
(A module of its own: the sim hand of test_hand_sim is stopped by then; both at once
overload two cores.)"""

import math
from pathlib import Path
import signal
import subprocess
import sys
import time

import numpy as np
import rclpy
from sensor_msgs.msg import JointState
from spin_thread import SpinThread
from stack_cli import starved_config, starved_drive_plan
from std_msgs.msg import Float64

from vsa_ros.nodes._ros import events_executor

PREFIX = Path(sys.prefix)
JOINTS = [f'{f}_{j}' for f in ('index', 'middle', 'thumb') for j in ('mcp', 'pip', 'dip')]
Q = dict(zip(JOINTS, np.tile([0.2, 0.4, 0.3], 3), strict=True))


def test_virtual_can_hand_reaches_its_positions_over_canopen(tmp_path):
    """vsa-bringup hand virtual_can: 18 VirtualEpos4 on 9 virtual buses, the driver over
    CANopen, MuJoCo on the emulated drives' motors; a clean stop disables the drives."""
    ns = 'handcan'
    # virtual_can cycles its buses at 250 Hz by default: 18 emulated drives at 1 kHz, MuJoCo
    # and three nodes on two cores fall behind (bench_can: the hand's buses hold ~0.9 of
    # 1 kHz with nothing else running).
    proc = subprocess.Popen([str(PREFIX / 'bin/vsa-bringup'), 'hand', 'virtual_can',
                             '--no-object', '--namespace', ns, '--hardware',
                             str(starved_drive_plan(tmp_path, 'presets/hand_drives.yaml')),
                             '--config-dir', str(starved_config(tmp_path))],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('can_probe', namespace=ns, context=context)
    truth: dict[str, float] = {}
    sensed: dict[str, float] = {}
    tension: dict[str, float] = {}          # the sim's efforts: a motor's cable torque [N·m]
    effort: dict[str, float] = {}           # the driver's, from the motor currents [N·m]

    def on_truth(m):
        truth.update(zip(m.name, m.position, strict=True))
        tension.update(zip(m.name, m.effort, strict=True))
    node.create_subscription(JointState, 'sim/ground_truth', on_truth, 10)
    node.create_subscription(JointState, 'motor_states',
                             lambda m: effort.update(zip(m.name, m.effort, strict=True)), 10)
    node.create_subscription(JointState, 'joint_states',
                             lambda m: sensed.update(zip(m.name, m.position, strict=True)), 10)
    # hand_pots takes the analog inputs in process; a subscriber of its own still gets them
    raw: list[float] = []
    node.create_subscription(Float64, 'pot_raw/middle_pip', lambda m: raw.append(m.data), 10)
    executor = events_executor(context)
    executor.add_node(node)
    spinner = SpinThread(executor)
    try:
        deadline = time.monotonic() + 30
        while not all(j in truth for j in JOINTS) and time.monotonic() < deadline:
            time.sleep(0.1)
        time.sleep(1.0)
        pubs = {j: node.create_publisher(Float64, f'{j}/position_setpoint', 10) for j in JOINTS}
        want = np.array([Q[j] for j in JOINTS])
        # Sent again until the hand is there: 6 s on an idle machine, 17 s beside two busy
        # loops (the wall-clock plant falls behind); the deadline only stops a hand that never
        # gets there.
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline:
            for j in JOINTS:
                pubs[j].publish(Float64(data=float(Q[j])))
            time.sleep(0.5)
            if np.abs(np.array([truth[j] for j in JOINTS]) - want).max() < 0.01:
                break
        reached = np.abs(np.array([truth[j] for j in JOINTS]) - want).max() < 0.01
        levers = [f'{j}_lever_{side}' for j in JOINTS for side in ('upper', 'lower')]

        def pots_error():
            return np.abs(np.array([sensed.get(j, np.nan) - truth[j] for j in JOINTS]))

        def sensing_agrees():                        # volts -> AI (mV) -> hand_pots
            return np.all(pots_error() < 0.01) and \
                all(0.0 < sensed.get(lever, np.nan) < 1.6 for lever in levers)
        # Settled: the pots agree with the truth (a wall-clock chain: on a starved machine a
        # late TPDO2 makes a channel NaN for a moment, as it should; wait it out).
        deadline = time.monotonic() + 30
        while not sensing_agrees() and time.monotonic() < deadline:
            time.sleep(0.1)
        agreed = sensing_agrees()
        time.sleep(0.5)
        motors = [f'{j}_{side}' for j in JOINTS for side in ('upper', 'lower')]
        torque = {m: (effort.get(m, np.nan), tension[m]) for m in motors}
        # the default calibration of a joint's pot: 2.5 V at 0, 5 V over 300 degrees
        volts_error = abs(raw[-1] - (2.5 + truth['middle_pip'] * 5.0 / math.radians(300.0))) \
            if raw else math.nan
    finally:
        spinner.stop()
        node.destroy_node()
        rclpy.shutdown(context=context)
        proc.send_signal(signal.SIGINT)
        out = proc.communicate(timeout=30)[0]
    assert reached, out
    assert sorted(sensed) == sorted(JOINTS + levers), sorted(sensed)
    assert agreed, (pots_error(), {lever: sensed.get(lever) for lever in levers})
    assert volts_error < 0.01, (raw[-3:], truth['middle_pip'])
    assert 'hand_pots: source topic (in process)' in out, out
    # every motor's current (TPDO3) as the torque its cable puts on the pulley: the sim's
    # within 5 % and 1 mA (0.002 N·m)
    assert all(abs(e - t) < 0.05 * abs(t) + 0.002 for e, t in torque.values()), torque
    assert proc.returncode == 0, out
    assert '18 drives up on 9 bus(es)' in out and 'Traceback' not in out, out
    assert 'index_mcp 250 Hz' in out, out

