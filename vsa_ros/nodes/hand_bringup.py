"""``vsa-bringup DESCRIPTION sim|virtual_can|hardware``: the nodes of a description
(config/finger.yaml, config/hand.yaml, config/joint.yaml with ``--plant mujoco``, or any
description file; `vsa_ros.hand.description`), named and namespaced as it says.

- ``sim``: hand_sim (MuJoCo, the motors with the EPOS4 profile) and hand_commander.
- ``virtual_can``: the epos4_driver talking CANopen to a VirtualEpos4 per motor on the buses
  of `--hardware` (default: the description's ``drives``, for the hand
  config/presets/hand_drives.yaml: 18 drives on 9 buses; cycled at 250 Hz unless
  `--cycle-hz`), hand_sim closing the loop on the emulated drives' positions (MuJoCo) and
  feeding the pots' volts to their analog inputs, hand_pots and hand_commander: the
  hardware's chain, drives and pots included.
- ``hardware``: the epos4_driver on real buses (the pots on the drives' analog inputs,
  published as pot_raw/<channel>), hand_pots (volts -> joint_states, msg_docs/hand.md)
  and hand_commander.

``--only plant|drivers|pots|commander`` starts one part (the hand is DDS-distributed: run the
others in other processes, or on other machines of the same ROS domain); in virtual_can the
plant and the drivers share the in-process virtual buses and run together. ``--fingers
index,thumb`` gives the drivers only those fingers' buses (one driver process per finger;
commands for the other fingers' motors are then ignored, not refused).
Options as the joint's bringup (`--namespace`, default the description's; `--record`,
`--bag-dir`, `--config-dir`, extra ``--ros-args``) plus `--routing NAME` and `--no-object`.
A drive plan without a drive for every motor of the description (or, in virtual_can, an
analog input for every pot) is refused before anything starts, naming the file and key.
In sim, hand_sim drives /clock and every node runs on it (use_sim_time: a plant behind
real time slows the hand together, msg_docs/sim.md); `--wall-clock` runs on the wall
clock (give it to every process of a distributed sim hand alike).
Ctrl-C or SIGTERM stops everything cleanly (drives disabled).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
import os
from pathlib import Path
import sys

from rclpy.node import Node
from rclpy.parameter import Parameter

from vsa_ros.hand.bringup_plan import (
    analog_inputs,
    checked_plan,
    drive_plan_file,
    drive_positions,
    finger_buses,
    MODE_PARTS,
    PARTS,
    parts_of,
)
from vsa_ros.nodes._ros import run_nodes, sim_time_parameters
from vsa_ros.paths import config_file

#: The emulated buses' cycle unless --cycle-hz says otherwise: on two cores the 18
#: emulated drives at the plan's 1 kHz fall behind their commands (a tracking fault in
#: about half the starts, measured); at 250 Hz they keep up.
VIRTUAL_CYCLE_HZ = 250.0
#: The hand's drive plan (config/hand.yaml's `drives`), which launch/hand.launch.py starts.
HAND_DRIVES = 'presets/hand_drives.yaml'


def _parser(prog: str = 'hand') -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=f'vsa-bringup {prog}',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('mode', choices=sorted(MODE_PARTS), help='which node set to start')
    parser.add_argument('--namespace', help="namespace of the nodes (the description's)")
    parser.add_argument('--plant', choices=('mujoco',), default='mujoco',
                        help='the simulation (mujoco: any description)')
    parser.add_argument('--only', choices=sorted(PARTS),
                        help='start only this part (the others run in other processes)')
    parser.add_argument('--fingers', default='',
                        help="drivers: only these fingers' buses (comma-separated)")
    parser.add_argument('--hardware', type=Path, help='virtual_can/hardware: the driver '
                        "parameter file (default: the description's drives)")
    parser.add_argument('--cycle-hz', type=float, help="drivers: every bus's SYNC cycle "
                        "instead of the file's; virtual_can's default is "
                        f'{VIRTUAL_CYCLE_HZ:g} Hz (18 emulated drives at 1 kHz, MuJoCo and the '
                        'nodes want more than 2 cores)')
    parser.add_argument('--routing', default='', help="cable routing of the hand file "
                        "(default: the file's own; config/hand.yaml has serial, through_axis)")
    parser.add_argument('--hand-file', type=Path, help='the description file instead '
                        '(as the DESCRIPTION argument)')
    parser.add_argument('--no-object', action='store_true', help='no object on the stand')
    parser.add_argument('--wall-clock', action='store_true',
                        help='sim: run on the wall clock, not on the /clock hand_sim drives')
    parser.add_argument('--record', action='store_true',
                        help="also record the hand's topics into a bag under bags/")
    parser.add_argument('--bag-dir', type=Path, help='with --record: where bags go')
    parser.add_argument('--foxglove', action='store_true', help="also serve the description's "
                        'topics over the Foxglove WebSocket protocol (127.0.0.1; layout '
                        'config/foxglove/<description>.json)')
    parser.add_argument('--foxglove-port', type=int, metavar='N',
                        help='with --foxglove: the port (default: foxglove_bridge.yaml, 8765)')
    parser.add_argument('--config-dir', type=Path,
                        help='directory with the YAML files (default: the installed config/)')
    return parser


def node_factories(args: argparse.Namespace, parts: list[str], plan=None, virtual=None,
                   context=None, *, hand=None, driver_file=None) -> list[Callable[[], Node]]:
    """Constructors of the chosen parts (`virtual`: the emulated buses of virtual_can;
    `context`: an rclpy Context, for tests; `hand`, `driver_file`: the description and
    driver values `main` has read, else read here)."""
    from vsa_ros.hand import load_hand
    hand = hand or load_hand(args.hand_file or config_file('hand.yaml'), args.routing)
    sim_time = args.mode == 'sim' and not getattr(args, 'wall_clock', False)
    clock = sim_time_parameters(sim_time)
    shared = [Parameter('routing', value=args.routing), *clock]
    if args.hand_file:
        shared.append(Parameter('hand_file', value=str(args.hand_file)))
    namespace = args.namespace or '/' + hand.namespace
    factories: list[Callable[[], Node]] = []
    if driver_file is None and ('drivers' in parts or virtual is not None):
        from vsa_ros.epos4.params import epos4_driver_values
        driver_file = epos4_driver_values(drive_plan_file(args.hardware, args.config_dir,
                                                          hand))
    if 'plant' in parts:
        from vsa_ros.nodes.hand_sim import HandSimNode
        plant = shared + ([Parameter('with_object', value=False)] if args.no_object else []) \
            + ([Parameter('publish_clock', value=True)] if sim_time else [])
        source = sink = None
        if virtual is not None:
            source = drive_positions(hand, virtual)
            sink = analog_inputs(virtual, driver_file)
        factories.append(lambda: HandSimNode(source, sink, namespace=namespace,
                                             context=context, parameter_overrides=plant))
    if 'drivers' in parts:
        from vsa_ros.nodes.epos4_driver import Epos4DriverNode
        # The driver file's values as overrides (not --params-file): a finger's driver has
        # a name of its own (epos4_driver_index), which the file's /**/epos4_driver misses.
        values = dict(driver_file)
        values.update({f'bus.{bus}.{key}': value
                       for bus, channel in (virtual.channels if virtual else {}).items()
                       for key, value in (('interface', 'virtual'), ('channel', channel))})
        if args.cycle_hz:
            values.update({f'bus.{b.name}.cycle_hz': float(args.cycle_hz) for b in plan})
        name = 'epos4_driver'
        if args.fingers:
            from vsa_ros.epos4.params import analog_wiring
            values['buses'] = finger_buses(plan, args.fingers.split(','), hand.finger_of)
            mine = {d.joint for b in plan if b.name in values['buses'] for d in b.drives}
            values['analog_channels'] = [ch for ch, (drive, _) in analog_wiring(values).items()
                                         if drive in mine] or ['']
            values['ignore_other_motors'] = True
            name += '_' + '_'.join(args.fingers.split(','))
        overrides = [Parameter(k, value=v) for k, v in values.items()] + clock
        factories.append(lambda: Epos4DriverNode(name, namespace=namespace,
                                                 context=context,
                                                 parameter_overrides=overrides))
    if 'pots' in parts:
        from vsa_ros.nodes.hand_pots import HandPotsNode
        factories.append(lambda: HandPotsNode(namespace=namespace, context=context,
                                              parameter_overrides=shared))
    if 'commander' in parts:
        from vsa_ros.nodes.hand_commander import HandCommanderNode
        factories.append(lambda: HandCommanderNode(namespace=namespace, context=context,
                                                   parameter_overrides=shared))
    if args.foxglove:       # (imported only when asked for: the SDK starts its own runtime)
        from vsa_ros.hand.topics import client_publish_topics, hand_topics
        from vsa_ros.nodes.foxglove_bridge import FoxgloveBridgeNode
        bridge = [Parameter('topics', value=hand_topics(hand)),
                  Parameter('publish_topics', value=client_publish_topics(hand)), *clock]
        if args.foxglove_port is not None:
            bridge.append(Parameter('port', value=int(args.foxglove_port)))
        factories.append(lambda: FoxgloveBridgeNode(namespace=namespace, context=context,
                                                    parameter_overrides=bridge))
    if args.record:
        from vsa_ros.hand.topics import hand_topics
        from vsa_ros.nodes.recorder import RecorderNode
        recorder = [Parameter('topics', value=hand_topics(hand)),
                    Parameter('experiment', value=Path(hand.source).stem), *clock]
        if args.bag_dir:
            recorder.append(Parameter('output_dir', value=str(args.bag_dir)))
        factories.insert(0, lambda: RecorderNode(namespace=namespace, context=context,
                                                 parameter_overrides=recorder))
    return factories


def ros_args(args: argparse.Namespace, parts: list[str], extra: list[str]) -> list[str]:
    paths = [_config(args, PARTS[p]) for p in parts if PARTS[p]]
    if args.record:
        paths.append(_config(args, 'recorder.yaml'))
    if args.foxglove:
        paths.append(_config(args, 'foxglove_bridge.yaml'))
    out = ['--ros-args']
    for path in paths:
        if not path.is_file():
            raise FileNotFoundError(f'{path}: no such configuration file')
        out += ['--params-file', str(path)]
    return out + extra


def _config(args: argparse.Namespace, name: str) -> Path:
    return (args.config_dir / name) if args.config_dir else config_file(name)


def main(argv: list[str], description: Path | None = None, prog: str = 'hand') -> int:
    """Start the nodes of `description` (default: the hand; `--hand-file` overrides)."""
    from vsa_ros.hand import load_hand
    from vsa_ros.model.errors import ModelError
    ours, extra = (argv[:argv.index('--ros-args')], argv[argv.index('--ros-args') + 1:]) \
        if '--ros-args' in argv else (argv, [])
    args = _parser(prog).parse_args(ours)
    args.hand_file = args.hand_file or description
    if args.mode == 'virtual_can' and args.cycle_hz is None:
        args.cycle_hz = VIRTUAL_CYCLE_HZ
    try:
        if args.hand_file and not args.hand_file.is_file():
            raise FileNotFoundError(f'{args.hand_file}: no such description file')
        hand = load_hand(args.hand_file or config_file('hand.yaml'), args.routing)
        args.namespace = '/' + (args.namespace or hand.namespace).strip('/')
        parts = parts_of(args)
        rclpy_args = ros_args(args, parts, extra)
        plan, driver_file = checked_plan(drive_plan_file(args.hardware, args.config_dir, hand),
                                         hand, args.mode, args.fingers) \
            if 'drivers' in parts else (None, None)
    except (FileNotFoundError, ValueError, ModelError) as exc:
        print(f'vsa-bringup {prog}: error: {exc}', file=sys.stderr)
        return 2
    ns = args.namespace
    print(f'vsa-bringup {prog} {args.mode}: {", ".join(parts)} in namespace {ns} '
          f'({len(hand.fingers)} finger(s), {len(hand.joint_names)} joint(s), '
          f'{len(hand.cable_names)} motors: {hand.source})', flush=True)
    if 'commander' in parts:
        print(f'  hand_commander {ns}/<joint>/{{stiffness,position}}_setpoint, '
              f'{ns}/joint_trajectory, {ns}/motor_commands, {ns}/<joint>/stiffness_estimate, '
              f'{ns}/stiffness_matrix, {ns}/clear_faults (service)', flush=True)
    if 'plant' in parts:
        sensed = "the drives' analog inputs" if 'drivers' in parts else \
            f'{ns}/joint_states, {ns}/motor_states'
        print(f'  hand_sim       {sensed}, {ns}/sim/ground_truth, '
              f'{ns}/sim/contact_forces, {ns}/sim/measure_stiffness (service)', flush=True)
    if 'drivers' in parts:
        buses = finger_buses(plan, args.fingers.split(','), hand.finger_of) \
            if args.fingers else [b.name for b in plan]
        print(f'  epos4_driver   {ns}/motor_states, {ns}/pot_raw/<channel>, {ns}/drives/* '
              '(services): '
              f'{sum(len(b.drives) for b in plan if b.name in buses)} drives on '
              f'{len(buses)} bus(es)', flush=True)
    if 'pots' in parts:
        print(f'  hand_pots      {ns}/pot_raw/<channel> (V) -> {ns}/joint_states', flush=True)
    if args.record:
        print("  recorder       the description's topics -> bags/ (rosbag2, MCAP)", flush=True)
    if args.foxglove:
        port = args.foxglove_port if args.foxglove_port is not None else 8765
        layout = 'vsa_joint' if hand.plant == 'analytic' else Path(hand.source).stem
        print(f'  foxglove       ws://127.0.0.1:{port}: Foxglove WebSocket, layout '
              f'config/foxglove/{layout}.json', flush=True)
    if args.mode == 'sim':
        print('  clock          ' + ('the wall clock' if args.wall_clock else
                                     'sim time: hand_sim drives /clock, every node follows it'),
              flush=True)
    print('  diagnostics /diagnostics; Ctrl-C to stop', flush=True)
    virtual = None
    if args.mode == 'virtual_can' and 'drivers' in parts:
        from vsa_ros.sim.virtual_buses import VirtualBuses
        virtual = VirtualBuses(plan, f'vsa_hand_can_{os.getpid()}')
        virtual.start()
        print(f'  virtual CAN: {virtual.drive_count} VirtualEpos4 on {len(plan)} virtual '
              f'buses at {args.cycle_hz:g} Hz (--cycle-hz), MuJoCo on their motors',
              flush=True)
    try:
        return run_nodes(node_factories(args, parts, plan, virtual, hand=hand,
                                        driver_file=driver_file),
                         args=['vsa-bringup', *rclpy_args])
    finally:
        if virtual is not None:
            virtual.stop()
