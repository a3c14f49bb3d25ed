"""Hand benchmark: the coupled inverse solve, the MuJoCo hand, the whole simulated hand.

- hand_solve_ms_median: `CoupledModel.solve` for the 9 joints of config/hand.yaml (serial
  routing), 400 requests spread over the joints' working range. Goal ≤ 2 ms.
- hand_sim_realtime_factor: `MujocoPlant` (9 joints, 18 tendons, motors, the object and its
  contacts) at 1 kHz, headless, while the fingers close on the object and hold it (the
  demo's grasp): simulated / wall time. Goal ≥ 10.
- hand_cpu_pct: ``vsa-bringup hand sim`` (plant, sensing, commander in one process) at 1×
  real time holding the grasp, % of one core over 10 s. Goal ≤ 100.
- hand_pots_update_us_median: one `PotArrayFilter.update` of the hand's 27 pots (what
  hand_pots does every tick, 100 Hz).
- hand_virtual_can_cpu_pct: ``vsa-bringup hand virtual_can`` (18 emulated EPOS4 on 9 buses
  at 250 Hz, the driver, the 27 pots through pot_raw and hand_pots, MuJoCo, the commander,
  one process) holding still, % of one core over 10 s. No goal: the emulated drives are
  most of it.
- hand_plan_ms_per_s: planning CPU (one thread) per second of a 10 s trajectory of all
  nine joints' positions and stiffnesses (`plan_trajectory`, the vectorised coupled
  solve of every 10 ms sample). Goal ≤ 10.
- trajectory_start_gap_ms_max: against ``vsa-bringup hand sim`` (sim time), the largest
  wall-clock gap between consecutive motor_commands from sending a 10 s hand trajectory
  until 0.5 s after it started executing (the plan is made off the executor). Goal ≤ 25.
- trajectories_as_sent: with two CPU hogs running (``python3 -c 'while 1: pass'``), 20
  hand trajectories of 2 ... 10 s sent one after another: how many were accepted,
  succeeded and took their duration within 2 % on the commander's clock (trajectory_status
  stamp_s, sim time). Goal 20 of 20. The hogs slow that clock as well, so each
  trajectory's duration is also taken on the wall (status arrivals here):
  trajectory_wall_s_per_sim_s_max is the largest wall / sim ratio, and
  trajectory_wall_s_longest the wall seconds of the longest (10 s) one.
- machine_busy_pct: the other processes' CPU before the run (% of one core).
Also prints the stiffness matrix of one finger for both routings of hand.yaml.
Last line: one JSON object.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from _cpu import load_line, machine_busy_pct, tree_cpu_pct
import numpy as np

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(150 + os.getpid() % 50))

from vsa_ros.cli.demo_postures import GRASP_POSITION_RAD, grasp_stiffness  # noqa: E402
from vsa_ros.model.build import model_from_file  # noqa: E402
from vsa_ros.paths import config_file  # noqa: E402
from vsa_ros.sim.mujoco_plant import MujocoPlant  # noqa: E402

PREFIX = Path(sys.prefix)
CPU_MEASURE_S = 10.0


def solve_ms(hand) -> float:
    rng = np.random.default_rng(0)
    q = rng.uniform(-0.5, 0.8, (400, hand.size))
    k = np.tile([0.9, 0.45, 0.25], (400, 3)) * rng.uniform(0.8, 1.2, (400, hand.size))
    times = []
    for qi, ki in zip(q, k, strict=True):
        start = time.perf_counter()
        hand.solve(qi, ki)
        times.append(time.perf_counter() - start)
    return 1e3 * float(np.median(times))


def sim_realtime_factor(hand) -> float:
    plant = MujocoPlant(hand)
    k = grasp_stiffness(hand, low=True)
    start = hand.solve(np.zeros(hand.size), k).motor_rad
    end = hand.solve(np.tile(GRASP_POSITION_RAD, len(hand.description.fingers)), k).motor_rad
    plant.set_state(np.zeros(hand.size), start)
    steps = 3000
    begin = time.perf_counter()
    for i in range(steps):
        plant.step(start + (end - start) * min(i / 1500, 1.0))
    wall = time.perf_counter() - begin
    contact = plant.readout().contact_force_n
    print(f'sim: {steps} steps in {wall:.2f} s, contact forces {np.round(contact, 2)} N')
    return steps * plant.dt / wall


def pots_update_us(hand) -> float:
    from vsa_ros.sensing.pot_array import PotArrayFilter
    from vsa_ros.sensing.potentiometer import Calibration
    channels = hand.description.pot_channels
    pots = PotArrayFilter(channels, [Calibration(2.5, 0.0, 3.4549, 1.0)] * len(channels))
    rng = np.random.default_rng(1)
    times = []
    for tick in range(2000):
        volts = 2.8 + rng.normal(0.0, 0.002, len(channels))
        now = 0.01 * tick
        start = time.perf_counter()
        pots.update(volts, np.full(len(channels), now), now)
        times.append(time.perf_counter() - start)
    return 1e6 * float(np.median(times))


def bringup_cpu_pct(hand, mode: str = 'sim') -> float:
    ns = f'bench_hand_{mode}'
    proc = subprocess.Popen([str(PREFIX / 'bin/vsa-bringup'), 'hand', mode, '--namespace', ns]
                            + (['--no-object'] if mode == 'virtual_can' else []),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        time.sleep(6.0)
        if mode == 'sim':
            _command_grasp(ns, hand)
        time.sleep(4.0)
        return tree_cpu_pct(proc.pid, CPU_MEASURE_S)
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)


def _command_grasp(ns: str, hand) -> None:
    import rclpy
    from std_msgs.msg import Float64
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('bench_hand', namespace=ns, context=context)
    k = grasp_stiffness(hand, low=True)
    q = np.tile(GRASP_POSITION_RAD, len(hand.description.fingers))
    pubs = [(node.create_publisher(Float64, f'{j}/{t}', 10), v) for i, j in
            enumerate(hand.joint_names) for t, v in (('stiffness_setpoint', k[i]),
                                                     ('position_setpoint', q[i]))]
    time.sleep(1.0)
    for pub, value in pubs:
        pub.publish(Float64(data=float(value)))
    time.sleep(0.5)
    node.destroy_node()
    rclpy.shutdown(context=context)


def _poses(hand):
    """Two postures and stiffnesses a hand trajectory moves between (near the demo's grasp):
    within the commander's motor speed limit in 2 s (it needs about 1)."""
    fingers = len(hand.description.fingers)
    low = grasp_stiffness(hand, low=True)
    return ((np.zeros(hand.size), low), (0.8 * np.tile(GRASP_POSITION_RAD, fingers), 1.3 * low))


def _request(hand, times, rows):
    from vsa_ros.control.trajectory import TrajectoryRequest
    names = [*hand.joint_names, *(f'{n}_stiffness' for n in hand.joint_names)]
    return TrajectoryRequest(tuple(names), tuple(times),
                             tuple(tuple(np.concatenate(r)) for r in rows))


def plan_ms_per_s(hand) -> float:
    from vsa_ros.control.params import motion_limits_of_file
    from vsa_ros.control.trajectory import DesiredState, plan_trajectory
    (q0, k0), (q1, _) = _poses(hand)
    k1 = grasp_stiffness(hand, low=False)
    request = _request(hand, (3.5, 7.0, 10.0), ((q1, k0), (q1, k1), (q0, k0)))
    costs = []
    for _ in range(3):
        start = time.process_time()
        plan_trajectory(hand, request, DesiredState(q0, k0), motion_limits_of_file(), 0.0)
        costs.append(time.process_time() - start)
    return 1e3 * float(np.median(costs)) / 10.0


class _TrajectoryProbe:
    """A client of a running simulated hand on its clock: sends trajectories, keeps
    when motor_commands arrive (wall) and each trajectory's states with their stamps."""

    def __init__(self, ns: str) -> None:
        import threading

        from diagnostic_msgs.msg import DiagnosticStatus
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.parameter import Parameter
        from sensor_msgs.msg import JointState
        from trajectory_msgs.msg import JointTrajectory
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('bench_trajectories', namespace=ns, context=self.context,
                                      parameter_overrides=[Parameter('use_sim_time',
                                                                     value=True)])
        self.lock = threading.Lock()
        self.command_times: list[float] = []
        self.states: dict[int, dict[str, float]] = {}
        self.walls: dict[int, dict[str, float]] = {}     # the same, when they arrived
        self.node.create_subscription(JointState, 'motor_commands', self._on_command, 100)
        self.node.create_subscription(DiagnosticStatus, 'trajectory_status', self._on_status,
                                      100)
        self.publisher = self.node.create_publisher(JointTrajectory, 'joint_trajectory', 10)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        threading.Thread(target=self.executor.spin, daemon=True).start()

    def _on_command(self, msg) -> None:
        with self.lock:
            self.command_times.append(time.monotonic())

    def _on_status(self, msg) -> None:
        values = {kv.key: kv.value for kv in msg.values}
        with self.lock:
            self.states.setdefault(int(values['id']), {})[values['state']] = \
                float(values.get('stamp_s', 'nan'))
            self.walls.setdefault(int(values['id']), {})[values['state']] = time.monotonic()

    def send(self, hand, times, rows) -> int:
        from vsa_ros.nodes._convert import make_trajectory
        names = [*hand.joint_names, *(f'{n}_stiffness' for n in hand.joint_names)]
        with self.lock:
            known = set(self.states)
        columns = {n: [np.concatenate(r)[i] for r in rows] for i, n in enumerate(names)}
        self.publisher.publish(make_trajectory(times, columns))
        return known

    def new_id(self, known, timeout_s: float = 30.0) -> int | None:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with self.lock:
                new = sorted(set(self.states) - known)
            if new:
                return new[0]
            time.sleep(0.01)
        return None

    def wait_done(self, tid: int, timeout_s: float) -> dict[str, float]:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with self.lock:
                states = dict(self.states.get(tid, {}))
            if {'succeeded', 'rejected', 'aborted', 'preempted'} & set(states):
                return states
            time.sleep(0.02)
        return states

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        import rclpy
        rclpy.try_shutdown(context=self.context)


def trajectory_figures(hand, count: int = 20) -> dict[str, float]:
    ns = 'bench_hand_trajectories'
    proc = subprocess.Popen([str(PREFIX / 'bin/vsa-bringup'), 'hand', 'sim', '--no-object',
                             '--namespace', ns], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    probe = _TrajectoryProbe('/' + ns)
    hogs: list[subprocess.Popen] = []
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            with probe.lock:
                flowing = len(probe.command_times) > 50
            if flowing:
                break
            time.sleep(0.2)
        time.sleep(2.0)
        (q0, k0), (q1, k1) = _poses(hand)
        k_firm = grasp_stiffness(hand, low=False)
        # Start gap: a 10 s trajectory of all joints, motor_commands watched throughout.
        sent_at = time.monotonic()
        known = probe.send(hand, (3.5, 7.0, 10.0), ((q1, k0), (q1, k_firm), (q0, k0)))
        tid = probe.new_id(known)
        while tid is not None and 'executing' not in probe.states.get(tid, {}) and \
                time.monotonic() < sent_at + 30:
            time.sleep(0.01)
        time.sleep(0.5)
        with probe.lock:
            times = np.array([t for t in probe.command_times if t >= sent_at])
        gap_ms = 1e3 * float(np.diff(times).max()) if times.size > 1 else math.inf
        probe.wait_done(tid, 60.0) if tid is not None else None
        # As sent, under load: 20 trajectories of 2 ... 10 s, one after another.
        hogs = [subprocess.Popen([sys.executable, '-c', 'while 1: pass']) for _ in range(2)]
        as_sent, worst, wall_ratio, wall_longest = 0, 0.0, 0.0, math.nan
        for i in range(count):
            duration = 2.0 + 8.0 * i / max(count - 1, 1)
            target = (q1, k1) if i % 2 == 0 else (q0, k0)
            known = probe.send(hand, (duration,), (target,))
            tid = probe.new_id(known)
            states = probe.wait_done(tid, 20 * duration + 60) if tid is not None else {}
            ran = states.get('succeeded', math.nan) - states.get('executing', math.nan)
            with probe.lock:
                walls = dict(probe.walls.get(tid, {})) if tid is not None else {}
            ran_wall = walls.get('succeeded', math.nan) - walls.get('executing', math.nan)
            if math.isfinite(ran_wall) and math.isfinite(ran) and ran > 0:
                wall_ratio = max(wall_ratio, ran_wall / ran)
            if i == count - 1:
                wall_longest = ran_wall
            error = abs(ran - duration) / duration
            worst = max(worst, error) if math.isfinite(error) else math.inf
            if 'accepted' in states and 'succeeded' in states and error <= 0.02:
                as_sent += 1
            else:
                print(f'  trajectory {i} ({duration:.2f} s): {sorted(states)}, ran {ran:.3f} s',
                      flush=True)
        return {'trajectory_start_gap_ms_max': round(gap_ms, 1),
                'trajectories_as_sent': as_sent,
                'trajectory_duration_err_pct_max': round(100 * worst, 2),
                'trajectory_wall_s_per_sim_s_max': round(wall_ratio, 2),
                'trajectory_wall_s_longest': round(wall_longest, 2)}
    finally:
        for hog in hogs:
            hog.kill()
        probe.close()
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)


def main() -> None:
    busy = machine_busy_pct()
    print(load_line(busy))
    hand = model_from_file(config_file('hand.yaml'))
    np.set_printoptions(precision=4, suppress=True, linewidth=120)
    for routing in ('serial', 'through_axis'):
        h = model_from_file(config_file('hand.yaml'), routing)
        q = np.tile(GRASP_POSITION_RAD, 3)
        solved = h.solve(q, np.tile([0.9, 0.45, 0.25], 3))
        print(f'K of the index finger, {routing} routing, at q = {q[:3]} [N*m/rad]:')
        print(solved.stiffness_matrix_nm_per_rad[:3, :3])
    figures = {'hand_solve_ms_median': round(solve_ms(hand), 3),
               'hand_sim_realtime_factor': round(sim_realtime_factor(hand), 1),
               'hand_cpu_pct': round(bringup_cpu_pct(hand), 1),
               'hand_pots_update_us_median': round(pots_update_us(hand), 1),
               'hand_virtual_can_cpu_pct': round(bringup_cpu_pct(hand, 'virtual_can'), 1),
               'hand_plan_ms_per_s': round(plan_ms_per_s(hand), 2),
               **trajectory_figures(hand), 'machine_busy_pct': round(busy, 1)}
    print(f'coupled solve {figures["hand_solve_ms_median"]} ms median (goal <= 2), MuJoCo '
          f'hand {figures["hand_sim_realtime_factor"]}x real time (goal >= 10), whole '
          f'simulated hand {figures["hand_cpu_pct"]} % of one core (goal <= 100); planning '
          f'{figures["hand_plan_ms_per_s"]} ms per trajectory second (goal <= 10), start gap '
          f'{figures["trajectory_start_gap_ms_max"]} ms (goal <= 25), '
          f'{figures["trajectories_as_sent"]} of 20 trajectories as sent under load (on the '
          f'wall up to {figures["trajectory_wall_s_per_sim_s_max"]} s per simulated s; the '
          f'10 s one took {figures["trajectory_wall_s_longest"]} s)')
    print(json.dumps(figures))


if __name__ == '__main__':
    main()
