"""Hand benchmark: the coupled inverse solve, the MuJoCo hand, the whole simulated hand.

- hand_solve_ms_median: `CoupledHand.solve` for the 9 joints of config/hand.yaml (serial
  routing), 400 requests spread over the joints' working range. Goal ≤ 2 ms.
- hand_sim_realtime_factor: `HandPlant` (9 joints, 18 tendons, motors, the object and its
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
Also prints the stiffness matrix of one finger for both routings of hand.yaml.
Last line: one JSON object.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import numpy as np
import psutil

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(150 + os.getpid() % 50))

from vsa_ros.hand import hand_from_file  # noqa: E402
from vsa_ros.hand.demo import GRASP_POSITION_RAD, grasp_stiffness  # noqa: E402
from vsa_ros.hand.mujoco_plant import HandPlant  # noqa: E402
from vsa_ros.paths import config_file  # noqa: E402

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
    plant = HandPlant(hand)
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
        process = psutil.Process(proc.pid)
        process.cpu_percent()
        time.sleep(CPU_MEASURE_S)
        return process.cpu_percent()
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


def main() -> None:
    hand = hand_from_file(config_file('hand.yaml'))
    np.set_printoptions(precision=4, suppress=True, linewidth=120)
    for routing in ('serial', 'through_axis'):
        h = hand_from_file(config_file('hand.yaml'), routing)
        q = np.tile(GRASP_POSITION_RAD, 3)
        solved = h.solve(q, np.tile([0.9, 0.45, 0.25], 3))
        print(f'K of the index finger, {routing} routing, at q = {q[:3]} [N*m/rad]:')
        print(solved.stiffness_matrix_nm_per_rad[:3, :3])
    figures = {'hand_solve_ms_median': round(solve_ms(hand), 3),
               'hand_sim_realtime_factor': round(sim_realtime_factor(hand), 1),
               'hand_cpu_pct': round(bringup_cpu_pct(hand), 1),
               'hand_pots_update_us_median': round(pots_update_us(hand), 1),
               'hand_virtual_can_cpu_pct': round(bringup_cpu_pct(hand, 'virtual_can'), 1)}
    print(f'coupled solve {figures["hand_solve_ms_median"]} ms median (goal <= 2), MuJoCo '
          f'hand {figures["hand_sim_realtime_factor"]}x real time (goal >= 10), whole '
          f'simulated hand {figures["hand_cpu_pct"]} % of one core (goal <= 100)')
    print(json.dumps(figures))


if __name__ == '__main__':
    main()
