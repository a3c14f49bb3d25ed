"""``vsa-zero``: motor zero offsets from the potentiometers, for config/hardware.yaml.

Wind both cables in until the levers visibly move (a stiffness setpoint does it), then run
this against the running joint. It averages joint_states (lever and joint angles) and
motor_states for a second and prints, per motor, the ``zero_offset_inc`` that puts our 0
("cable just taut at the zero-stiffness configuration") where the levers say it is. The
drives' own positions are not touched. Pure computation: `vsa_ros.control.zeroing`.

``vsa-zero hand`` does the same for the hand's 18 motors from its 27 pots (every cable's
deflection from its lever, through the routing: `vsa_ros.hand.zeroing`), for
config/presets/hand_drives.yaml; ``vsa-zero finger`` (or any description, ``vsa-zero
FILE.yaml``) for that description's motors and its drive plan, in its namespace.
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
import sys

import numpy as np

__all__ = ['main']


JOINT_NAMES = ('lever_upper', 'lever_lower', 'finger_joint', 'motor_upper', 'motor_lower')


def _average(namespace: str, seconds: float, timeout_s: float,
             names: tuple[str, ...] = JOINT_NAMES,
             motors: tuple[str, ...] = ('motor_upper', 'motor_lower')) -> dict[str, float]:
    """Mean of each name's joint_states / motor_states positions over `seconds`.

    Raises:
        TimeoutError: a name never came.
        ModelError: a reading moved while averaged (`check_still`).
    """
    from vsa_ros.control.zeroing import check_still
    from vsa_ros.nodes.joint_client import JointClient, Spinner
    with Spinner(lambda context: JointClient(namespace, name='vsa_zero', watched=(),
                                             context=context)) as client:
        samples = client.sample(names, seconds, timeout_s)
    missing = [k for k, v in samples.items() if not v]
    if missing:
        raise TimeoutError(f'no {missing} from {namespace} (is the joint running?)')
    check_still(samples, motors)
    return {k: float(np.mean(v)) for k, v in samples.items()}


def hand_main(argv: list[str], name: str = 'hand') -> int:
    """``vsa-zero DESCRIPTION``: every drive's zero_offset_inc from the description's pots
    (the hand's 27, the finger's 9)."""
    parser = argparse.ArgumentParser(
        prog=f'vsa-zero {name}', description=f"the {name}'s motor zero offsets from its pots, "
        "for its driver file (the description's drives). Wind every cable in until its "
        'lever moves (a stiffness setpoint on every joint does it), then run this.')
    parser.add_argument('--namespace', help="the description's namespace unless given")
    parser.add_argument('--seconds', type=float, default=1.0, help='averaging time')
    parser.add_argument('--timeout', type=float, default=10.0,
                        help="how long to wait for the hand's topics [s]")
    parser.add_argument('--hand-file', type=Path, help=f'description file (default: the '
                        f'installed {name})')
    parser.add_argument('--routing', default='', help="cable routing ('': the file's own)")
    parser.add_argument('--hardware', type=Path, help='driver file (encoder lines, gear '
                        "ratios, current offsets; default: the description's drives)")
    args = parser.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

    from vsa_ros.epos4.params import epos4_driver_values
    from vsa_ros.epos4.units import AxisUnits
    from vsa_ros.hand import hand_from_file
    from vsa_ros.hand.description import description_path
    from vsa_ros.hand.zeroing import hand_motor_zero
    from vsa_ros.model.errors import ModelError
    from vsa_ros.params import ParameterError
    from vsa_ros.paths import config_file
    try:
        hand = hand_from_file(args.hand_file or description_path(name), args.routing)
        drives = epos4_driver_values(args.hardware or config_file(hand.description.drives))
    except (OSError, ModelError, ParameterError) as exc:
        print(f'vsa-zero {name}: error: {exc}', file=sys.stderr)
        return 2
    args.namespace = args.namespace or hand.description.namespace
    levers = hand.description.lever_names
    missing = [c for c in hand.cable_names if f'{c}.encoder_pulses' not in drives]
    if missing:
        print(f'vsa-zero {name}: error: the driver file has no drives {missing}',
              file=sys.stderr)
        return 2
    try:
        m = _average('/' + args.namespace.strip('/'), args.seconds, args.timeout,
                     (*hand.joint_names, *levers, *hand.cable_names),
                     tuple(hand.cable_names))
    except (TimeoutError, ModelError) as exc:
        print(f'vsa-zero {name}: error: {exc}'.replace('the joint', f'the {name}'),
              file=sys.stderr)
        return 2
    try:
        zero = hand_motor_zero(hand, [m[c] for c in hand.cable_names], [m[n] for n in levers],
                               [m[j] for j in hand.joint_names])
    except ModelError as exc:
        print(f'vsa-zero {name}: error: {exc}', file=sys.stderr)
        return 2
    joints = ', '.join(f'{j} {math.degrees(m[j]):.1f}°' for j in hand.joint_names)
    print(f'# vsa-zero {name}: joints {joints}')
    for cable, zero_rad in zip(hand.cable_names, zero, strict=True):
        units = AxisUnits(int(drives[f'{cable}.encoder_pulses']),
                          float(drives[f'{cable}.gear_ratio']),
                          int(drives[f'{cable}.zero_offset_inc']))
        offset = units.zero_offset_inc + round(zero_rad * units.inc_per_rad)
        print(f'{cable}: {{zero_offset_inc: {offset}}}   # moves our 0 by {zero_rad:+.4f} rad')
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] and not argv[0].startswith('-') and argv[0] != 'joint':
        return hand_main(argv[1:], argv[0])
    argv = argv[1:] if argv[:1] == ['joint'] else argv
    parser = argparse.ArgumentParser(prog='vsa-zero', description=__doc__.split('\n')[0]
                                     + " (vsa-zero finger|hand|FILE: a description's)")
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
    from vsa_ros.model.params import joint_from_yaml
    from vsa_ros.paths import config_file
    joint = joint_from_yaml(args.mechanism)
    hardware = yaml.safe_load((args.hardware or config_file('hardware.yaml')).read_text())
    drivers = next(iter(hardware.values()))['ros__parameters']
    try:
        m = _average('/' + args.namespace.strip('/'), args.seconds, args.timeout)
    except (TimeoutError, ModelError) as exc:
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
