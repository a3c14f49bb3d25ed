"""The simulated hand over DDS, the plant (MuJoCo), the pots and the commander in processes
of their own (vsa-bringup hand sim --only plant / pots / commander): every joint reaches its
position under the coupling with the requested stiffness (measured by probing the sim),
off-diagonals as the model predicts, bad input per joint, a stalled motor faults its
finger only."""

import math
from pathlib import Path
import signal
import subprocess
import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
import pytest
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
import rclpy
from rclpy.node import Node
from sensor_msgs.msg import JointState
from spin_thread import SpinThread
from std_msgs.msg import Float64, Float64MultiArray
from std_srvs.srv import Trigger

from vsa_ros.nodes._ros import events_executor
from vsa_ros.pacing import wait_on_clock

PREFIX = Path(sys.prefix)
NS = 'handtest'
JOINTS = [f'{f}_{j}' for f in ('index', 'middle', 'thumb') for j in ('mcp', 'pip', 'dip')]
Q = dict(zip(JOINTS, np.tile([0.2, 0.4, 0.3], 3), strict=True))
K = dict(zip(JOINTS, np.tile([0.6, 0.3, 0.2], 3), strict=True))


class HandProbe(Node):
    def __init__(self, context):
        # On the hand's clock (vsa-bringup hand sim drives /clock): waits stretch with it.
        super().__init__('hand_probe', namespace=NS, context=context, parameter_overrides=[
            rclpy.parameter.Parameter('use_sim_time', value=True)])
        self.lock = threading.Lock()
        self.truth: dict[str, float] = {}
        self.matrix: np.ndarray | None = None
        self.statuses: list = []
        self._pubs = {}
        self.create_subscription(JointState, 'sim/ground_truth', self._on_truth, 10)
        self.create_subscription(Float64MultiArray, 'stiffness_matrix', self._on_matrix, 10)
        self.probed: list[np.ndarray] = []
        self.create_subscription(Float64MultiArray, 'sim/stiffness_matrix', self._on_probed, 10)
        self.create_subscription(DiagnosticArray, '/diagnostics', self._on_diag, 50)
        self.measure = self.create_client(Trigger, 'sim/measure_stiffness')
        self.set_sim_params = self.create_client(SetParameters, 'hand_sim/set_parameters')
        self.clear_faults = self.create_client(Trigger, 'clear_faults')

    def _on_truth(self, msg):
        with self.lock:
            self.truth = dict(zip(msg.name, msg.position, strict=True))

    def _on_matrix(self, msg):
        n = msg.layout.dim[0].size
        with self.lock:
            self.matrix = np.array(msg.data).reshape(n, n)

    def _on_probed(self, msg):
        n = msg.layout.dim[0].size
        with self.lock:
            self.probed.append(np.array(msg.data).reshape(n, n))

    def _on_diag(self, msg):
        with self.lock:
            self.statuses.extend(s for s in msg.status if 'hand_commander' in s.name)

    def publish(self, topic, value):
        if topic not in self._pubs:
            self._pubs[topic] = self.create_publisher(Float64, topic, 10)
            time.sleep(0.3)
        self._pubs[topic].publish(Float64(data=float(value)))

    def positions(self):
        with self.lock:
            return np.array([self.truth.get(j, math.nan) for j in JOINTS])

    def now_ns(self):
        return self.get_clock().now().nanoseconds

    def wait(self, predicate, timeout):
        """Until `predicate()`, or `timeout` s of the hand's clock (`wait_on_clock`)."""
        return wait_on_clock(self.now_ns, predicate, timeout, 0.05)

    def sleep(self, seconds):
        self.wait(lambda: False, seconds)

    def call(self, client, request, timeout=30.0):
        assert client.wait_for_service(timeout_sec=20.0), client.srv_name
        future = client.call_async(request)
        assert self.wait(future.done, timeout), f'{client.srv_name}: no answer'
        return future.result()

    def finger_status(self, finger, since):
        with self.lock:
            mine = [s for s in self.statuses[since:] if s.name.endswith(f'/{finger}')]
        return mine[-1] if mine else None


@pytest.fixture(scope='module')
def hand():
    bringup = str(PREFIX / 'bin/vsa-bringup')
    plant = subprocess.Popen([bringup, 'hand', 'sim', '--only', 'plant', '--no-object',
                              '--namespace', NS, '--ros-args', '-p',
                              'motor.profile_velocity_rad_s:=8.0', '-p',
                              'motor.profile_acceleration_rad_s2:=80.0'],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    commander = subprocess.Popen([bringup, 'hand', 'sim', '--only', 'commander', '--namespace',
                                  NS, '--ros-args', '-p', 'max_motor_speed_rad_s:=6.0'],
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    pots = subprocess.Popen([bringup, 'hand', 'sim', '--only', 'pots', '--namespace', NS],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    probe = HandProbe(context)
    executor = events_executor(context)
    executor.add_node(probe)
    spinner = SpinThread(executor)
    assert probe.wait(lambda: not np.isnan(probe.positions()).any(), 30.0)
    yield probe, plant, commander
    for proc in (commander, pots, plant):
        proc.send_signal(signal.SIGINT)
    outputs = [proc.communicate(timeout=30)[0] for proc in (commander, pots, plant)]
    spinner.stop()
    probe.destroy_node()
    rclpy.shutdown(context=context)
    for proc, out in zip((commander, pots, plant), outputs, strict=True):
        assert proc.returncode == 0, out
        assert 'Traceback' not in out, out


def command_all(probe):
    """Every joint's setpoints, sent again every 2 s (a setpoint is idempotent; a loaded
    machine may take long to match 18 new publishers, and a message sent before its
    publisher matched is lost) until the hand is there and the commander holds every
    stiffness asked (its stiffness_matrix: a lost stiffness setpoint leaves a joint at the
    initial 0.3 N*m/rad, at the right position)."""
    want = np.array([Q[j] for j in JOINTS])
    stiffness = np.array([K[j] for j in JOINTS])

    def there():
        with probe.lock:
            model = probe.matrix
        return np.abs(probe.positions() - want).max() < 0.005 and model is not None and \
            np.allclose(np.diag(model), stiffness, rtol=1e-6)
    deadline = time.monotonic() + 60.0
    while time.monotonic() < deadline:
        for j in JOINTS:
            probe.publish(f'{j}/stiffness_setpoint', K[j])
            probe.publish(f'{j}/position_setpoint', Q[j])
        if probe.wait(there, 2.0):
            break
    probe.sleep(1.0)
    return want


def test_every_joint_reaches_its_position_with_its_stiffness_under_the_coupling(hand):
    probe, _, _ = hand
    want = command_all(probe)
    assert np.abs(probe.positions() - want).max() < 0.01
    with probe.lock:
        before = len(probe.probed)
    assert probe.call(probe.measure, Trigger.Request()).success   # ±5 mN*m on each joint
    assert probe.wait(lambda: len(probe.probed) > before, 30.0)
    with probe.lock:
        measured = probe.probed[-1]
    requested = np.array([K[j] for j in JOINTS])
    assert np.diag(measured) == pytest.approx(requested, rel=0.05)
    with probe.lock:
        model = probe.matrix.copy()
    assert np.diag(model) == pytest.approx(requested, rel=1e-6)
    off = ~np.eye(9, dtype=bool)
    assert np.abs(measured - model)[off].max() < 0.02
    assert measured[0, 1] > 0.15 and model[0, 1] > 0.15     # the serial routing couples
    assert np.abs(measured[:3, 3:]).max() < 0.01            # fingers do not


def test_a_hand_trajectory_moves_the_index_finger_and_reports_its_progress(hand):
    """One joint_trajectory for the index finger (position and stiffness), fed forward
    with the fingers' dynamics: accepted, executing, succeeded on trajectory_status;
    trajectory_desired carries every joint and ends at the goal; the finger gets there."""
    from diagnostic_msgs.msg import DiagnosticStatus
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
    probe, _, _ = hand
    command_all(probe)
    statuses, desired = [], []
    probe.create_subscription(DiagnosticStatus, 'trajectory_status', statuses.append, 10)
    probe.create_subscription(JointState, 'trajectory_desired', desired.append, 10)
    publisher = probe.create_publisher(JointTrajectory, 'joint_trajectory', 10)
    assert probe.wait(lambda: publisher.get_subscription_count() > 0 and desired, 10.0)
    goal = {'index_mcp': 0.5, 'index_pip': 0.6, 'index_dip': 0.5, 'index_pip_stiffness': 0.4}
    point = JointTrajectoryPoint(positions=list(goal.values()))
    point.time_from_start.sec = 2
    publisher.publish(JointTrajectory(joint_names=list(goal), points=[point]))
    assert probe.wait(lambda: any('succeeded' in s.message for s in statuses), 15.0), \
        [s.message for s in statuses]
    states = [s.message.split(':')[0].split()[-1] for s in statuses]
    assert states[:3] == ['accepted', 'executing', 'succeeded'], states
    # Its clock started when it was accepted, on the commander's (sim) clock: it ran its
    # whole 2 s, not 2 s less the planning time (one 10 ms control tick either way).
    stamps = {kv.value: float(next(v.value for v in s.values if v.key == 'stamp_s'))
              for s in statuses for kv in s.values if kv.key == 'state'}
    assert stamps['succeeded'] - stamps['executing'] == pytest.approx(2.0, abs=0.025)
    assert stamps['executing'] - stamps['accepted'] < 0.025
    # (trajectory_status goes out before the step's trajectory_desired: wait for that too)
    assert probe.wait(lambda: dict(zip(desired[-1].name, desired[-1].position, strict=True))
                      ['index_pip_stiffness'] == pytest.approx(0.4), 5.0)
    last = dict(zip(desired[-1].name, desired[-1].position, strict=True))
    assert len(last) == 18 and last['index_pip_stiffness'] == pytest.approx(0.4)
    assert last['middle_pip'] == pytest.approx(Q['middle_pip'])       # held
    moving = [m for m in desired if any(abs(v) > 1e-3 for v in m.velocity)]
    assert moving, 'no rates while the trajectory ran'
    want = np.array([goal.get(j, Q[j]) for j in JOINTS])
    assert probe.wait(lambda: np.abs(probe.positions() - want).max() < 0.01, 5.0), \
        probe.positions() - want
    command_all(probe)                           # back to the setpoints of the others


def test_vsa_ctl_sets_one_joint_of_the_hand(hand, capsys):
    """vsa-ctl set --joint: one joint's position and stiffness as one hand trajectory;
    an unknown joint is rejected with the commander's reason."""
    from vsa_ros.cli.ctl import main as vsa_ctl
    probe, _, _ = hand
    command_all(probe)
    assert vsa_ctl(['--namespace', NS, 'set', '--joint', 'middle_dip', '--position', '0.15',
                    '--stiffness', '0.25']) == 0, capsys.readouterr().err
    assert 'succeeded' in capsys.readouterr().out
    want = np.array([0.15 if j == 'middle_dip' else Q[j] for j in JOINTS])
    assert probe.wait(lambda: np.abs(probe.positions() - want).max() < 0.01, 5.0), \
        probe.positions() - want
    assert vsa_ctl(['--namespace', NS, 'set', '--joint', 'middle_knuckle', '--position',
                    '0.1']) == 1
    err = capsys.readouterr().err
    assert 'rejected' in err and 'middle_knuckle' in err, err
    command_all(probe)


def test_vsa_ctl_runs_a_csv_across_fingers_and_watches_every_joint(hand, capsys, tmp_path):
    """vsa-ctl --description hand: a trajectory CSV with columns of two fingers' joints
    (the others held), then the watch table: a row per joint, a mode per finger."""
    from vsa_ros.cli.ctl import main as vsa_ctl
    probe, _, _ = hand
    command_all(probe)
    move = tmp_path / 'move.csv'
    move.write_text('time_s,index_pip.position_rad,thumb_mcp.position_rad,'
                    'thumb_mcp.stiffness_nm_per_rad\n1.0,0.3,0.1,0.7\n')
    args = ['--description', 'hand', '--namespace', NS]
    assert vsa_ctl([*args, 'trajectory', str(move)]) == 0, capsys.readouterr().err
    assert 'succeeded' in capsys.readouterr().out
    goal = {'index_pip': 0.3, 'thumb_mcp': 0.1}
    want = np.array([goal.get(j, Q[j]) for j in JOINTS])
    assert probe.wait(lambda: np.abs(probe.positions() - want).max() < 0.01, 5.0), \
        probe.positions() - want
    assert vsa_ctl([*args, 'watch', '--count', '1']) == 0
    out = capsys.readouterr().out
    rows = {cells[0]: cells[1:] for cells in (line.split() for line in out.splitlines())
            if cells and cells[0] in JOINTS}
    assert set(rows) == set(JOINTS), out
    for joint in JOINTS:
        assert float(rows[joint][0]) == pytest.approx(goal.get(joint, Q[joint]), abs=0.02), out
    assert float(rows['thumb_mcp'][1]) == pytest.approx(0.7, rel=0.05), out
    for finger in ('index', 'middle', 'thumb'):
        assert f'{finger}: running' in out, out
    command_all(probe)


@pytest.mark.parametrize('joint, topic, value', [('index_pip', 'stiffness_setpoint', math.nan),
                                                  ('thumb_dip', 'stiffness_setpoint', -1.0),
                                                  ('middle_mcp', 'position_setpoint', math.inf)])
def test_bad_input_to_one_joint_is_rejected_naming_it(hand, joint, topic, value):
    probe, _, _ = hand
    want = command_all(probe)
    finger = joint.split('_')[0]
    with probe.lock:
        since = len(probe.statuses)
    for _ in range(10):          # sent again until seen (a new publisher may match late)
        probe.publish(f'{joint}/{topic}', value)
        if probe.wait(lambda: (s := probe.finger_status(finger, since)) is not None
                      and s.level == b'\x01', 1.0):
            break
    status = probe.finger_status(finger, since)
    assert status is not None and status.level == b'\x01', status
    assert joint in status.message and 'rejected' in status.message
    probe.sleep(0.5)
    assert np.abs(probe.positions() - want).max() < 0.01


def test_a_stalled_motor_faults_its_finger_not_the_hand(hand):
    probe, _, _ = hand
    command_all(probe)
    request = SetParameters.Request(parameters=[ParameterMsg(
        name='fault.stall_motor', value=ParameterValue(type=ParameterType.PARAMETER_STRING,
                                                       string_value='middle_pip_upper'))])
    assert probe.call(probe.set_sim_params, request).results[0].successful
    with probe.lock:
        since = len(probe.statuses)
    probe.publish('middle_pip/position_setpoint', -0.4)
    probe.publish('index_pip/position_setpoint', -0.4)
    assert probe.wait(lambda: (s := probe.finger_status('middle', since)) is not None
                      and s.level == b'\x02' and 'fault' in s.message, 20.0)
    for finger in ('index', 'thumb'):
        status = probe.finger_status(finger, since)
        assert status.level == b'\x00' and status.message == 'running', status
    index_pip = JOINTS.index('index_pip')
    assert probe.positions()[index_pip] == pytest.approx(-0.4, abs=0.01)
    request.parameters[0].value.string_value = ''            # the motor runs again ...
    assert probe.call(probe.set_sim_params, request).results[0].successful
    answer = probe.call(probe.clear_faults, Trigger.Request())    # ... and the finger
    assert answer.success and 'middle' in answer.message
    command_all(probe)
    assert probe.positions()[JOINTS.index('middle_pip')] == pytest.approx(Q['middle_pip'],
                                                                          abs=0.01)


def test_a_malformed_joint_states_is_rejected_and_the_hand_goes_on(hand):
    probe, _, _ = hand
    want = command_all(probe)
    with probe.lock:
        since = len(probe.statuses)
    bad = probe.create_publisher(JointState, 'joint_states', 10)
    time.sleep(0.5)
    for _ in range(10):
        bad.publish(JointState(name=['index_mcp', 'index_pip'], position=[0.1]))
        if probe.wait(lambda: (s := probe.finger_status('thumb', since)) is not None
                      and s.level == b'\x01' and 'joint_states rejected' in s.message, 1.0):
            break
    status = probe.finger_status('thumb', since)
    assert status is not None and 'joint_states rejected' in status.message, status
    assert 'position' in status.message and '1 values' in status.message
    probe.sleep(0.5)
    assert np.abs(probe.positions() - want).max() < 0.01
    probe.destroy_publisher(bad)
