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
import time

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
import pytest
import rclpy
from sensor_msgs.msg import JointState
from spin_thread import SpinThread
from stack_cli import starved_config, starved_drive_plan
from std_msgs.msg import Float64

from vsa_ros.cli.demo_postures import grasp_stiffness
from vsa_ros.cli.zero import main as vsa_zero
from vsa_ros.control.supervision import Mode
from vsa_ros.model.build import model_from_file
from vsa_ros.nodes._ros import events_executor
from vsa_ros.paths import config_file

PREFIX = Path(sys.prefix)


def _wrong_offset_file(tmp_path, plan: str, wrong: str):
    return starved_drive_plan(tmp_path, plan, **{wrong: {'zero_offset_inc': 3000}})


def _spread(series: deque, seconds: float, now: float) -> np.ndarray | None:
    """Each channel's spread over the last `seconds` (None while fewer than 5 samples came
    or the series is younger: a starved emulation publishes at a fraction of its 100 Hz)."""
    recent = [p for t, p in list(series) if now - t <= seconds]
    if len(recent) < 5 or series[0][0] > now - seconds:
        return None
    return np.ptp(np.array(recent), axis=0)


class _CommanderModes:
    """The commander's mode per finger from /diagnostics, and since when every finger has
    been running (None while one is not)."""

    def __init__(self, ns: str) -> None:
        self._prefix = f'/{ns}/'
        self._modes: dict[str, str] = {}
        self.running_since: float | None = None

    def on_diagnostics(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            values = {v.key: v.value for v in status.values}
            if status.name.startswith(self._prefix) and 'commander' in status.name \
                    and 'mode' in values:
                self._modes[status.name] = values['mode']
        if self._modes and all(m == Mode.RUNNING.value for m in self._modes.values()):
            self.running_since = self.running_since or time.monotonic()
        else:
            self.running_since = None


def _wait_still(commands: deque, motors: deque, pots: deque, names: dict[str, list[str]],
                modes: _CommanderModes, seconds: float = 1.5, timeout_s: float = 60.0
                ) -> str | None:
    """None once every motor command and motor has stayed within 1e-4 rad and every pot
    (levers, joints) within 10 mrad (half what vsa-zero allows) for `seconds`, all of them
    after the commander reported every finger running; else what moved. A commander not yet
    running holds the motors where they are: a starved hand looked still then and moved
    under vsa-zero once running (CI: a lever 0.21 rad). The motors come to rest after the
    commander, and the fingers in MuJoCo swing on after them: vsa-zero refuses a hand still
    moving."""
    deadline = time.monotonic() + timeout_s
    moved = 'no motor_commands, motor_states or joint_states'
    while time.monotonic() < deadline:
        now = time.monotonic()
        moved = ''
        since = modes.running_since
        if since is None or now - since < seconds:
            moved = f'the commander not running for {seconds} s yet'
            time.sleep(0.1)
            continue
        for kind, series, limit in (('command', commands, 1e-4), ('motor', motors, 1e-4),
                                    ('pot', pots, 1e-2)):
            spread = _spread(series, seconds, now)
            if spread is None:
                moved = f'{len(series)} {kind} samples, not yet {seconds} s of them'
            elif spread.max() >= limit:
                worst = int(np.argmax(spread))
                moved = f'{names[kind][worst]} moved {spread[worst]:.2e} rad within {seconds} s'
            if moved:
                break
        if not moved:
            return None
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
    hand = model_from_file(config_file(f'{name}.yaml'))
    motor_count = len(hand.cable_names)
    context = rclpy.Context()
    rclpy.init(context=context)
    probe = rclpy.create_node('probe', namespace=ns, context=context)
    commands: deque = deque(maxlen=500)
    motors: deque = deque(maxlen=500)
    pots: deque = deque(maxlen=500)
    names: dict[str, list[str]] = {'command': [], 'motor': [], 'pot': []}

    def keep(kind: str, series: deque, count: int):
        def on_state(m: JointState) -> None:
            if len(m.name) == count and all(np.isfinite(m.position)):
                names[kind][:] = m.name
                series.append((time.monotonic(), list(m.position)))
        return on_state
    probe.create_subscription(JointState, 'motor_commands',
                              keep('command', commands, motor_count), 10)
    probe.create_subscription(JointState, 'motor_states', keep('motor', motors, motor_count),
                              10)
    probe.create_subscription(JointState, 'joint_states',
                              keep('pot', pots, len(hand.description.pot_channels)), 10)
    modes = _CommanderModes(ns)
    probe.create_subscription(DiagnosticArray, '/diagnostics', modes.on_diagnostics, 10)
    topic = hand.description.joint_topic            # (the joint's: no folder)
    pubs = {j: probe.create_publisher(Float64, topic(j, 'stiffness_setpoint'), 10)
            for j in hand.joint_names}
    executor = events_executor(context)
    executor.add_node(probe)
    spinner = SpinThread(executor)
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
        moving = _wait_still(commands, motors, pots, names, modes)
        # Three seconds of averaging: a starved emulation sends the pots seldom (CI: one
        # zero 591 inc off with the default second).
        code = None if moving else vsa_zero([name, '--namespace', ns, '--hardware',
                                             str(drives), '--seconds', '3'])
    finally:
        spinner.stop()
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
