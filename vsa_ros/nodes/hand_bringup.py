"""``vsa-bringup hand sim``: the hand's nodes (hand_sim in MuJoCo, hand_commander) in one
process, or each in its own (``--only plant`` / ``--only commander``: the hand is
DDS-distributed, any machine on the same domain may run either part).

Options as the joint's bringup (`--namespace`, default hand; `--record`, `--bag-dir`,
`--config-dir`, extra ``--ros-args``) plus `--routing NAME` and `--hand-file FILE` (given
to both nodes) and `--no-object`. Ctrl-C or SIGTERM stops everything cleanly.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
import sys

from rclpy.node import Node
from rclpy.parameter import Parameter

from vsa_ros.nodes._ros import run_nodes
from vsa_ros.paths import config_file

PARTS = {'plant': 'hand_sim.yaml', 'commander': 'hand_commander.yaml'}


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='vsa-bringup hand',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('mode', choices=['sim'], help='which node set to start')
    parser.add_argument('--namespace', default='hand', help='namespace of the hand (hand)')
    parser.add_argument('--only', choices=sorted(PARTS),
                        help='start only this part (the other runs in another process)')
    parser.add_argument('--routing', default='', help="cable routing of the hand file "
                        "(default: the file's own; config/hand.yaml has serial, through_axis)")
    parser.add_argument('--hand-file', type=Path, help='hand description (default: the '
                        'installed config/hand.yaml)')
    parser.add_argument('--no-object', action='store_true', help='no object on the stand')
    parser.add_argument('--record', action='store_true',
                        help="also record the hand's topics into a bag under bags/")
    parser.add_argument('--bag-dir', type=Path, help='with --record: where bags go')
    parser.add_argument('--config-dir', type=Path,
                        help='directory with the YAML files (default: the installed config/)')
    return parser


def node_factories(args: argparse.Namespace, context=None) -> list[Callable[[], Node]]:
    """Constructors of the chosen node set (`context`: an rclpy Context, for tests)."""
    from vsa_ros.nodes.hand_commander import HandCommanderNode
    from vsa_ros.nodes.hand_sim import HandSimNode
    shared = [Parameter('routing', value=args.routing)]
    if args.hand_file:
        shared.append(Parameter('hand_file', value=str(args.hand_file)))
    plant = shared + ([Parameter('with_object', value=False)] if args.no_object else [])
    classes = {'plant': (HandSimNode, plant), 'commander': (HandCommanderNode, shared)}
    parts = [args.only] if args.only else ['plant', 'commander']
    factories = [lambda cls=classes[p][0], o=classes[p][1]: cls(
        namespace=args.namespace, context=context, parameter_overrides=o) for p in parts]
    if args.record:
        from vsa_ros.hand import load_hand
        from vsa_ros.hand.topics import hand_topics
        from vsa_ros.nodes.recorder import RecorderNode
        hand = load_hand(args.hand_file or config_file('hand.yaml'), args.routing)
        recorder = [Parameter('topics', value=hand_topics(hand.joint_names)),
                    Parameter('experiment', value='hand')]
        if args.bag_dir:
            recorder.append(Parameter('output_dir', value=str(args.bag_dir)))
        factories.insert(0, lambda: RecorderNode(namespace=args.namespace, context=context,
                                                 parameter_overrides=recorder))
    return factories


def ros_args(args: argparse.Namespace, extra: list[str]) -> list[str]:
    names = [PARTS[args.only]] if args.only else list(PARTS.values())
    if args.record:
        names.append('recorder.yaml')
    out = ['--ros-args']
    for name in names:
        path = (args.config_dir / name) if args.config_dir else config_file(name)
        if not path.is_file():
            raise FileNotFoundError(f'{path}: no such configuration file')
        out += ['--params-file', str(path)]
    return out + extra


def main(argv: list[str]) -> int:
    ours, extra = (argv[:argv.index('--ros-args')], argv[argv.index('--ros-args') + 1:]) \
        if '--ros-args' in argv else (argv, [])
    args = _parser().parse_args(ours)
    args.namespace = '/' + args.namespace.strip('/')
    try:
        if args.hand_file and not args.hand_file.is_file():
            raise FileNotFoundError(f'{args.hand_file}: no such hand file')
        rclpy_args = ros_args(args, extra)
    except FileNotFoundError as exc:
        print(f'vsa-bringup hand: error: {exc}', file=sys.stderr)
        return 2
    parts = [args.only] if args.only else sorted(PARTS)
    ns = args.namespace
    print(f'vsa-bringup hand {args.mode}: {" and ".join(parts)} in namespace {ns}', flush=True)
    if 'commander' in parts:
        print(f'  hand_commander {ns}/<joint>/{{stiffness,position}}_setpoint, '
              f'{ns}/joint_trajectory, {ns}/motor_commands, {ns}/<joint>/stiffness_estimate, '
              f'{ns}/stiffness_matrix, {ns}/clear_faults (service)', flush=True)
    if 'plant' in parts:
        print(f'  hand_sim       {ns}/motor_states, {ns}/joint_states, {ns}/sim/ground_truth, '
              f'{ns}/sim/contact_forces, {ns}/sim/measure_stiffness (service)', flush=True)
    if args.record:
        print("  recorder       the hand's topics -> bags/ (rosbag2, MCAP)", flush=True)
    print('  diagnostics /diagnostics; Ctrl-C to stop', flush=True)
    return run_nodes(node_factories(args), args=['vsa-bringup', *rclpy_args])
