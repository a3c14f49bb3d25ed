"""``vsa-zero``: motor zero offsets from the potentiometers, for config/hardware.yaml.

Wind both cables in until the levers visibly move (a stiffness setpoint does it), then run
this against the running joint. It averages joint_states (lever and joint angles) and
motor_states for a second and prints, per motor, the ``zero_offset_inc`` that puts our 0
("cable just taut at the zero-stiffness configuration") where the levers say it is. The
drives' own positions are not touched. Pure computation: `vsa_ros.control.zeroing`.
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
import sys
import threading
import time

import numpy as np

__all__ = ['main']


def _average(namespace: str, seconds: float, timeout_s: float) -> dict[str, float]:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import JointState

    from vsa_ros.nodes._ros import subscription
    samples: dict[str, list[float]] = {k: [] for k in (
        'lever_upper', 'lever_lower', 'finger_joint', 'motor_upper', 'motor_lower')}
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('vsa_zero', namespace=namespace, context=context)

    def keep(msg):
        for name, value in zip(msg.name, msg.position, strict=False):
            if name in samples and math.isfinite(value):
                samples[name].append(value)
    subscription(node, JointState, 'joint_states', keep)
    subscription(node, JointState, 'motor_states', keep)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    threading.Thread(target=executor.spin, daemon=True).start()
    try:
        deadline = time.monotonic() + seconds + timeout_s
        start = None
        while time.monotonic() < deadline:
            if start is None and all(samples.values()):
                for values in samples.values():
                    values.clear()
                start = time.monotonic()
            if start is not None and time.monotonic() - start >= seconds:
                break
            time.sleep(0.02)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=context)
    missing = [k for k, v in samples.items() if not v]
    if missing:
        raise TimeoutError(f'no {missing} from {namespace} (is the joint running?)')
    return {k: float(np.mean(v)) for k, v in samples.items()}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='vsa-zero', description=__doc__.split('\n')[0])
    parser.add_argument('--namespace', default='vsa')
    parser.add_argument('--seconds', type=float, default=1.0, help='averaging time')
    parser.add_argument('--timeout', type=float, default=10.0,
                        help="how long to wait for the joint's topics [s]")
    parser.add_argument('--mechanism', type=Path, help='mechanism YAML (default: installed)')
    parser.add_argument('--hardware', type=Path, help='hardware YAML (encoder lines, gear '
                        'ratio, current offsets; default: installed)')
    args = parser.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

    import yaml

    from vsa_ros.control.zeroing import motor_zero
    from vsa_ros.epos4.units import AxisUnits
    from vsa_ros.model.errors import ModelError
    from vsa_ros.params import joint_from_yaml
    from vsa_ros.paths import config_file
    joint = joint_from_yaml(args.mechanism)
    hardware = yaml.safe_load((args.hardware or config_file('hardware.yaml')).read_text())
    drivers = next(iter(hardware.values()))['ros__parameters']
    try:
        m = _average('/' + args.namespace.strip('/'), args.seconds, args.timeout)
    except TimeoutError as exc:
        print(f'vsa-zero: error: {exc}', file=sys.stderr)
        return 2
    print(f'# vsa-zero: levers {math.degrees(m["lever_upper"]):.1f}°, '
          f'{math.degrees(m["lever_lower"]):.1f}°, joint {math.degrees(m["finger_joint"]):.2f}°')
    for motor, side in (('motor_upper', 'upper'), ('motor_lower', 'lower')):
        d = drivers[motor]
        units = AxisUnits(int(d['encoder_pulses']), float(d['gear_ratio']),
                          int(d['zero_offset_inc']))
        try:
            zero_rad = motor_zero(joint, side, m[motor], m[f'lever_{side}'], m['finger_joint'])
        except ModelError as exc:
            print(f'vsa-zero: error: {motor}: {exc}', file=sys.stderr)
            return 2
        offset = units.zero_offset_inc + round(zero_rad * units.inc_per_rad)
        print(f'{motor}: {{zero_offset_inc: {offset}}}   # moves our 0 by {zero_rad:+.4f} rad')
    return 0


if __name__ == '__main__':
    sys.exit(main())
