"""``vsa-zero``: motor zero offsets from the potentiometers, for config/hardware.yaml.

Wind both cables in until the levers visibly move (a stiffness setpoint does it), then run
this against the running joint. It averages joint_states (lever and joint angles) and
motor_states for a second and prints, per motor, the ``zero_offset_inc`` that puts our 0
("cable just taut at the zero-stiffness configuration") where the levers say it is. The
drives' own positions are not touched.

``vsa-zero hand`` does the same for the hand's 18 motors from its 27 pots, ``vsa-zero
finger`` (or any description, ``vsa-zero FILE.yaml``) for that description's motors and
its drive plan, in its namespace; ``vsa-zero`` (``vsa-zero joint``) the joint's, for
hardware.yaml, whichever plant runs it. One code for all: every cable's deflection from its
lever, through the routing (`vsa_ros.commissioning.zeroing`).
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
import sys

import numpy as np

__all__ = ['main']


def _average(namespace: str, seconds: float, timeout_s: float, names: tuple[str, ...],
             motors: tuple[str, ...]) -> dict[str, float]:
    """Mean of each name's joint_states / motor_states positions over `seconds`.

    Raises:
        TimeoutError: a name never came.
        ModelError: a reading moved while averaged (`check_still`).
    """
    from vsa_ros.commissioning.zeroing import check_still
    from vsa_ros.nodes.joint_client import JointClient
    from vsa_ros.nodes.spinner import Spinner
    with Spinner(lambda context: JointClient(namespace, name='vsa_zero', watched=(),
                                             context=context)) as client:
        samples = client.sample(names, seconds, timeout_s)
    missing = [k for k, v in samples.items() if not v]
    if missing:
        raise TimeoutError(f'no {missing} from {namespace} (is the joint running?)')
    check_still(samples, motors)
    return {k: float(np.mean(v)) for k, v in samples.items()}


def main(argv: list[str] | None = None) -> int:
    """``vsa-zero [DESCRIPTION]``: every drive's zero_offset_inc from the description's pots
    (the joint's 3 by default, the finger's 9, the hand's 27)."""
    argv = sys.argv[1:] if argv is None else argv
    named = bool(argv[:1]) and not argv[0].startswith('-')
    name, argv = (argv[0], argv[1:]) if named else ('joint', argv)
    prog = 'vsa-zero' + (f' {name}' if named else '')
    parser = argparse.ArgumentParser(
        prog=prog,
        description=__doc__.split('\n')[0] + " (vsa-zero finger|hand|FILE: a description's)."
        ' Wind every cable in until its lever moves (a stiffness setpoint on every joint '
        'does it), then run this.')
    parser.add_argument('--namespace', help="the description's namespace unless given")
    parser.add_argument('--seconds', type=float, default=1.0, help='averaging time')
    parser.add_argument('--timeout', type=float, default=10.0,
                        help=f"how long to wait for the {name}'s topics [s]")
    parser.add_argument('--mechanism', type=Path, action='append', default=[],
                        help='a parameter file the commander reads on top of the '
                        "description's (mechanism.yaml, calibrated.yaml; repeatable)")
    parser.add_argument('--hand-file', type=Path, help=f'description file (default: the '
                        f'installed {name})')
    parser.add_argument('--routing', default='', help="cable routing ('': the file's own)")
    parser.add_argument('--hardware', type=Path, help='driver file (encoder lines, gear '
                        "ratios, current offsets; default: the description's drives)")
    args = parser.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

    from vsa_ros.commissioning.zeroing import motor_zero
    from vsa_ros.description.description import description_path
    from vsa_ros.epos4.params import epos4_driver_values
    from vsa_ros.epos4.units import AxisUnits
    from vsa_ros.model.build import believed_model
    from vsa_ros.model.errors import ModelError
    from vsa_ros.params import ParameterError
    from vsa_ros.paths import config_file
    try:   # the mechanisms its commander believes (and --mechanism's on top)
        hand = believed_model(str(args.hand_file or description_path(name)), args.routing,
                              param_files=tuple(map(str, args.mechanism)))
        drives = epos4_driver_values(args.hardware or config_file(hand.description.drives))
    except (OSError, ModelError, ParameterError, ValueError) as exc:
        print(f'{prog}: error: {exc}', file=sys.stderr)
        return 2
    args.namespace = args.namespace or hand.description.namespace
    levers = hand.description.lever_names
    missing = [c for c in hand.cable_names if f'{c}.encoder_pulses' not in drives]
    if missing:
        print(f'{prog}: error: the driver file has no drives {missing}', file=sys.stderr)
        return 2
    try:
        m = _average('/' + args.namespace.strip('/'), args.seconds, args.timeout,
                     (*hand.joint_names, *levers, *hand.cable_names),
                     tuple(hand.cable_names))
        zero = motor_zero(hand, [m[c] for c in hand.cable_names], [m[n] for n in levers],
                               [m[j] for j in hand.joint_names])
    except (TimeoutError, ModelError) as exc:
        print(f'{prog}: error: {exc}'.replace('the joint running', f'the {name} running'),
              file=sys.stderr)
        return 2
    print(f'# {prog}: ' + ', '.join(f'{n} {math.degrees(m[n]):.1f}°'
                                    for n in (*levers, *hand.joint_names)))
    for cable, zero_rad in zip(hand.cable_names, zero, strict=True):
        units = AxisUnits(int(drives[f'{cable}.encoder_pulses']),
                          float(drives[f'{cable}.gear_ratio']),
                          int(drives[f'{cable}.zero_offset_inc']))
        offset = units.zero_offset_inc + round(zero_rad * units.inc_per_rad)
        print(f'{cable}: {{zero_offset_inc: {offset}}}   # moves our 0 by {zero_rad:+.4f} rad')
    return 0
