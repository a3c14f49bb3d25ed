"""vsa-zero hand (and finger, and the joint in MuJoCo) against `vsa-bringup hand|finger|joint
virtual_can --plant mujoco` (its own process): the driver file puts one drive's 0 3000 inc
away from the emulated drive's own; the pots (27; the finger's 9, the joint's 3), read
through the drives' analog inputs and hand_pots, say where every motor's 0 really is."""

from collections import deque
from pathlib import Path
import re
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
from stack_cli import starved_config, starved_drive_plan
from std_msgs.msg import Float64

from vsa_ros.cli.zero import main as vsa_zero
from vsa_ros.hand import hand_from_file
from vsa_ros.hand.demo import grasp_stiffness
from vsa_ros.paths import config_file

PREFIX = Path(sys.prefix)


def _wrong_offset_file(tmp_path, plan: str, wrong: str):
    return starved_drive_plan(tmp_path, plan, **{wrong: {'zero_offset_inc': 3000}})


def _wait_still(motors: deque, names: list[str], seconds: float = 1.0,
                timeout_s: float = 60.0) -> str | None:
    """None once every motor has stayed within 1e-4 rad for `seconds`; else what moved."""
    deadline = time.monotonic() + timeout_s
    moved = 'no motor_states'
    while time.monotonic() < deadline:
        now = time.monotonic()
        recent = [p for t, p in list(motors) if now - t <= seconds]
        moved = f'{len(recent)} motor_states in the last {seconds} s ({len(motors)} in all)'
        # A few will do: a starved emulation publishes at a fraction of its 100 Hz.
        if len(recent) >= 5 and motors[0][0] < now - seconds:
            spread = np.ptp(np.array(recent), axis=0)
            if spread.max() < 1e-4:
                return None
            worst = int(np.argmax(spread))
            moved = f'{names[worst]} moved {spread[worst]:.2e} rad within {seconds} s'
        time.sleep(0.1)
    return moved


@pytest.mark.parametrize('name, plan, wrong', [
    ('hand', 'presets/hand_drives.yaml', 'index_pip_upper'),
    ('finger', 'presets/finger_drives.yaml', 'finger_pip_upper'),
    ('joint', 'hardware.yaml', 'motor_upper')])       # the joint in MuJoCo
def test_zero_finds_a_wrong_offset_over_canopen(tmp_path, capsys, name, plan, wrong):
    drives = _wrong_offset_file(tmp_path, plan, wrong)
    ns = f'{name}zero'
    proc = subprocess.Popen([str(PREFIX / 'bin/vsa-bringup'), name, 'virtual_can',
                             '--plant', 'mujoco', '--no-object', '--namespace', ns,
                             '--hardware', str(drives),
                             '--config-dir', str(starved_config(tmp_path))],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    hand = hand_from_file(config_file(f'{name}.yaml'))
    motor_count = len(hand.cable_names)
    context = rclpy.Context()
    rclpy.init(context=context)
    probe = rclpy.create_node('probe', namespace=ns, context=context)
    motors: deque = deque(maxlen=500)
    names: list[str] = []
    probe.create_subscription(JointState, 'motor_states', lambda m: (
        names[:] or names.extend(m.name), motors.append((time.monotonic(), list(m.position))))
        if len(m.name) == motor_count else None, 10)
    topic = hand.description.joint_topic            # (the joint's: no folder)
    pubs = {j: probe.create_publisher(Float64, topic(j, 'stiffness_setpoint'), 10)
            for j in hand.joint_names}
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(probe)
    spin = threading.Thread(target=executor.spin, daemon=True)
    spin.start()
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and any(p.get_subscription_count() == 0
                                                  for p in pubs.values()):
            time.sleep(0.1)
        # Every joint at 0 rad, firm (the demo's firm grasp): every lever well deflected.
        firm = [1.0] if name == 'joint' else grasp_stiffness(hand, low=False)
        for joint, k in zip(hand.joint_names, firm, strict=True):
            pubs[joint].publish(Float64(data=float(k)))
        time.sleep(1.0)
        moving = _wait_still(motors, names)
        code = None if moving else vsa_zero([name, '--namespace', ns, '--hardware',
                                             str(drives)])
    finally:
        executor.shutdown()
        spin.join(timeout=5.0)
        probe.destroy_node()
        rclpy.shutdown(context=context)
        proc.send_signal(signal.SIGINT)
        log = proc.communicate(timeout=30)[0]
    captured = capsys.readouterr()
    assert moving is None, f'{moving}\n{log}'
    assert code == 0, captured.err + log
    offsets = {m: int(v) for m, v in re.findall(r'^(\w+): \{zero_offset_inc: (-?\d+)\}',
                                                captured.out, re.M)}
    assert len(offsets) == motor_count, captured.out
    # Every true zero is 0 inc (the emulated drives' own): the 3000 inc error is found, and
    # nothing is invented for the others. ±500 inc = ±10 mrad of motor angle, a sixth of
    # the error: the 12-bit pots' quantisation through the levers and the routing, and on a
    # loaded machine pots read through a starved emulation (seen up to 188 inc idle, 351
    # in a CI run).
    assert all(abs(v) < 500 for v in offsets.values()), captured.out
    print(captured.out)                            # the figures, with pytest -rP


def test_zero_hand_needs_a_running_hand(capsys):
    assert vsa_zero(['hand', '--namespace', 'nobody', '--seconds', '0.1', '--timeout',
                     '1']) == 2
    assert 'is the hand running' in capsys.readouterr().err
