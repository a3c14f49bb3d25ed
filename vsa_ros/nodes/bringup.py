"""``vsa-bringup``: one joint's nodes in one process, one executor (no launch_ros here).

``vsa-bringup sim [--namespace NS]`` starts sim_plant, pot_sensor and commander with the
YAML files in config/; ``vsa-bringup virtual_can`` replaces sim_plant by epos4_driver
talking CANopen to VirtualEpos4s on python-can virtual buses (one per bus of the plan in
hardware.yaml, or `--hardware FILE`), the plant physics closing the loop on the joint's
motors; ``vsa-bringup hardware`` is the same against real drives. A plan without the
joint's motors (presets/hand_drives.yaml: 18 drives on 9 buses) starts the driver alone.
``--foxglove [--foxglove-port N]`` adds the Foxglove WebSocket bridge (127.0.0.1 only).
In sim, the plant drives /clock and every node runs on it (use_sim_time): a plant slower
than real time slows the whole joint together (msg_docs/sim.md); ``--wall-clock`` runs
them on the wall clock instead.
``vsa-bringup DESCRIPTION sim|virtual_can|hardware`` starts the nodes of a description
instead (`joint`, `finger`, `hand` in config/, or a file; `vsa_ros.nodes.hand_bringup`):
``vsa-bringup joint sim`` is this joint, ``vsa-bringup joint sim --plant mujoco`` the same
joint in MuJoCo on the description's nodes, with the same names.
Ctrl-C or SIGTERM shuts everything down cleanly (drives quick-stopped and disabled). For a
full ROS install, launch/vsa.launch.py starts the same node sets.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
import os
from pathlib import Path
import sys

from rclpy.node import Node
from rclpy.parameter import Parameter

from vsa_ros.hand.bringup_plan import JOINT_MODE_PARTS, JOINT_PARTS
from vsa_ros.nodes._ros import run_nodes, sim_time_parameters
from vsa_ros.paths import config_file

#: The joint's parameter files per mode (those of launch_nodes; virtual_can: hardware's).
CONFIG_FILES = {mode: ('mechanism.yaml', *(JOINT_PARTS[p] or 'hardware.yaml' for p in
                                           JOINT_MODE_PARTS['sim' if mode == 'sim' else
                                                            'hardware']))
                for mode in ('sim', 'virtual_can', 'hardware')}

TOPICS = {
    'commander': ('stiffness_setpoint', 'position_setpoint', 'motor_commands',
                  'stiffness_estimate', 'torque_estimate', 'clear_faults (service)'),
    'pot_sensor': ('joint_states',),
    'sim_plant': ('motor_states', 'pot_raw/lever_upper', 'pot_raw/lever_lower',
                  'pot_raw/finger_joint', 'sim/external_torque', 'sim/ground_truth',
                  'sim/stiffness'),
    'epos4_driver': ('motor_states', 'pot_raw/<channel>', 'drives/{enable,disable,'
                     'clear_faults,quick_stop} (services)'),
}


def node_factories(mode: str, namespace: str, record: bool = False,
                   bag_dir: Path | None = None, can_channels: dict[str, str] | None = None,
                   context=None, drives_only: bool = False, foxglove: bool = False,
                   foxglove_port: int | None = None, sim_time: bool = False
                   ) -> list[Callable[[], Node]]:
    """Constructors of the node set of `mode` (`context`: an rclpy Context, for tests).

    `can_channels` (bus name -> virtual channel) points the driver's buses at emulators;
    `drives_only` starts the driver alone (a plan without the single joint's motors);
    `foxglove` adds the bridge (on `foxglove_port` instead of foxglove_bridge.yaml's);
    `sim_time`: the plant publishes /clock and every node runs on it.
    """
    from vsa_ros.nodes.commander import CommanderNode
    from vsa_ros.nodes.epos4_driver import Epos4DriverNode
    from vsa_ros.nodes.pot_sensor import PotSensorNode
    from vsa_ros.nodes.recorder import RecorderNode
    from vsa_ros.nodes.sim_plant import SimPlantNode
    hardware = (Epos4DriverNode, PotSensorNode, CommanderNode)
    classes = {'sim': (SimPlantNode, PotSensorNode, CommanderNode), 'virtual_can': hardware,
               'hardware': hardware}[mode]
    if drives_only and mode != 'sim':
        classes = (Epos4DriverNode,)
    overrides = {Epos4DriverNode: [
        Parameter(f'bus.{bus}.{key}', value=value)
        for bus, channel in (can_channels or {}).items()
        for key, value in (('interface', 'virtual'), ('channel', channel))]}
    # The recorder comes first so it is destroyed last: it closes the bag after the
    # others have stopped publishing.
    clock = sim_time_parameters(sim_time)
    overrides[SimPlantNode] = clock + ([Parameter('publish_clock', value=True)]
                                       if sim_time else [])
    factories = [lambda cls=cls: cls(namespace=namespace, context=context,
                                     parameter_overrides=overrides.get(cls, clock))
                 for cls in classes]
    if foxglove:            # (imported only when asked for: the SDK starts its own runtime)
        from vsa_ros.nodes.foxglove_bridge import FoxgloveBridgeNode
        port = [] if foxglove_port is None else [Parameter('port', value=int(foxglove_port))]
        factories.append(lambda: FoxgloveBridgeNode(namespace=namespace, context=context,
                                                    parameter_overrides=port + clock))
    if record:
        bag = clock + ([] if bag_dir is None else [Parameter('output_dir', value=str(bag_dir))])
        factories.insert(0, lambda: RecorderNode(namespace=namespace, context=context,
                                                 parameter_overrides=bag))
    return factories


def config_files(mode: str, config_dir: Path | None, record: bool = False,
                 hardware: Path | None = None, foxglove: bool = False) -> list[Path]:
    """The parameter files of `mode`; `hardware` replaces hardware.yaml."""
    names = CONFIG_FILES[mode] + (('recorder.yaml',) if record else ()) + \
        (('foxglove_bridge.yaml',) if foxglove else ())
    return [hardware if (n == 'hardware.yaml' and hardware) else
            (config_dir / n) if config_dir else config_file(n) for n in names]


def ros_args(mode: str, config_dir: Path | None, extra: list[str], record: bool = False,
             hardware: Path | None = None, foxglove: bool = False) -> list[str]:
    files = config_files(mode, config_dir, record, hardware, foxglove)
    args = ['--ros-args']
    for path in files:
        if not path.is_file():
            raise FileNotFoundError(f'{path}: no such configuration file')
        args += ['--params-file', str(path)]
    return args + extra


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='vsa-bringup', description=__doc__.split('\n')[0])
    parser.add_argument('mode', choices=sorted(CONFIG_FILES), help='which node set to start '
                        "(and 'vsa-bringup DESCRIPTION MODE': finger, hand or a description "
                        'file, see vsa-bringup hand -h)')
    parser.add_argument('--plant', choices=('analytic', 'mujoco'), default='analytic',
                        help="sim: the joint's own physics (analytic) or MuJoCo on the "
                        "description's nodes (config/joint.yaml)")
    parser.add_argument('--namespace', default='vsa', help='namespace of the joint (vsa)')
    parser.add_argument('--record', action='store_true',
                        help="also record the joint's topics into a bag under bags/")
    parser.add_argument('--bag-dir', type=Path,
                        help='with --record: where bags go (default: recorder.yaml, bags/)')
    parser.add_argument('--foxglove', action='store_true',
                        help='also serve the joint over the Foxglove WebSocket protocol')
    parser.add_argument('--foxglove-port', type=int, metavar='N',
                        help='with --foxglove: the port (default: foxglove_bridge.yaml, 8765)')
    parser.add_argument('--config-dir', type=Path,
                        help='directory with the YAML files (default: the installed config/)')
    parser.add_argument('--hardware', type=Path,
                        help='virtual_can/hardware: the driver parameter file (buses, drives) '
                             'instead of hardware.yaml')
    parser.add_argument('--wall-clock', action='store_true',
                        help='sim: run on the wall clock, not on the /clock the plant drives')
    return parser


def _description_bringup(argv: list[str]) -> tuple[int | None, list[str]]:
    """`vsa-bringup DESCRIPTION MODE ...`: (the exit code of the description's nodes in
    MuJoCo, or None for the single joint on its own physics, which `main` starts; the
    arguments left for it)."""
    from vsa_ros.hand.description import description_path, load_hand
    from vsa_ros.model.errors import ModelError
    from vsa_ros.nodes import hand_bringup
    named = bool(argv) and argv[0] not in CONFIG_FILES and not argv[0].startswith('-')
    name, rest = (argv[0], argv[1:]) if named else ('joint', argv)
    plant = argparse.ArgumentParser(add_help=False)
    plant.add_argument('--plant')
    mujoco = plant.parse_known_args(rest)[0].plant == 'mujoco'
    if not named and not mujoco:
        return None, rest
    try:
        path = description_path(name)
        analytic = load_hand(path).plant == 'analytic' and not mujoco
    except (FileNotFoundError, ModelError) as exc:
        print(f'vsa-bringup: error: {exc}', file=sys.stderr)
        return 2, rest
    if not analytic:
        return hand_bringup.main(rest, path, prog=name), rest
    if path.resolve() != config_file('joint.yaml').resolve():
        print(f'vsa-bringup: error: {path}: plant=analytic: the analytic plant runs the joint '
              'of config/ (mechanism.yaml, sim.yaml); give --plant mujoco for this '
              'description', file=sys.stderr)
        return 2, rest
    return None, rest


def main(argv: list[str] | None = None) -> int:
    started, argv = _description_bringup(list(sys.argv[1:] if argv is None else argv))
    if started is not None:
        return started
    ours, extra = (argv[:argv.index('--ros-args')], argv[argv.index('--ros-args') + 1:]) \
        if '--ros-args' in argv else (argv, [])
    args = _parser().parse_args(ours)
    namespace = '/' + args.namespace.strip('/')
    try:
        if args.foxglove_port is not None and not args.foxglove:
            raise ValueError('--foxglove-port needs --foxglove')
        rclpy_args = ros_args(args.mode, args.config_dir, extra, args.record, args.hardware,
                              args.foxglove)
        plan = _bus_plan(args) if args.mode != 'sim' else []
    except (FileNotFoundError, ValueError) as exc:
        print(f'vsa-bringup: error: {exc}', file=sys.stderr)
        return 2
    drives_only = bool(plan) and not {'motor_upper', 'motor_lower'} <= {
        d.joint for b in plan for d in b.drives}
    print(f'vsa-bringup {args.mode}: joint in namespace {namespace}', flush=True)
    shown = ('commander', 'pot_sensor', 'sim_plant' if args.mode == 'sim' else 'epos4_driver')
    if drives_only:
        shown = ('epos4_driver',)
        print(f'  (no motor_upper/motor_lower in the plan: the driver alone, '
              f'{sum(len(b.drives) for b in plan)} drives on {len(plan)} buses)', flush=True)
    for node in shown:
        print(f'  {node:11s} ' + ', '.join(f'{namespace}/{t}' for t in TOPICS[node]), flush=True)
    if args.record:
        print("  recorder    the joint's topics -> bags/ (rosbag2, MCAP)", flush=True)
    if args.foxglove:
        port = args.foxglove_port if args.foxglove_port is not None else \
            'port of foxglove_bridge.yaml (8765)'
        print(f'  foxglove    ws://127.0.0.1:{port}: Foxglove WebSocket, layout '
              'config/foxglove/vsa_joint.json', flush=True)
    sim_time = args.mode == 'sim' and not args.wall_clock
    if args.mode == 'sim':
        print('  clock       ' + ('sim time: sim_plant drives /clock, every node follows it '
                                  '(--wall-clock: the wall)' if sim_time else 'the wall clock'),
              flush=True)
    print('  diagnostics /diagnostics; Ctrl-C to stop', flush=True)
    virtual = None
    channels = None
    if args.mode == 'virtual_can':
        from vsa_ros.model.params import joint_from_yaml
        from vsa_ros.sim.plant import PlantParams
        from vsa_ros.sim.virtual_buses import VirtualBuses
        mechanism = (args.config_dir / 'mechanism.yaml') if args.config_dir else None
        virtual = VirtualBuses(plan, f'vsa_virtual_can_{os.getpid()}',
                               None if drives_only else PlantParams(joint_from_yaml(mechanism)))
        channels = virtual.channels
        virtual.start()
        print(f'  virtual CAN: {virtual.drive_count} VirtualEpos4 on {len(plan)} virtual '
              f'bus(es){"" if virtual.joint is None else ", the plant on the joint motors"}',
              flush=True)
    try:
        return run_nodes(node_factories(args.mode, namespace, args.record, args.bag_dir,
                                        channels, drives_only=drives_only,
                                        foxglove=args.foxglove,
                                        foxglove_port=args.foxglove_port,
                                        sim_time=sim_time),
                         args=['vsa-bringup', *rclpy_args])
    finally:
        if virtual is not None:
            virtual.stop()


def _bus_plan(args: argparse.Namespace):
    """The driver's bus plan from its parameter file (what the node will declare)."""
    from vsa_ros.epos4.params import build_bus_configs, epos4_driver_values
    files = config_files(args.mode, args.config_dir, hardware=args.hardware)
    path = files[CONFIG_FILES[args.mode].index('hardware.yaml')]
    return build_bus_configs(epos4_driver_values(path))


if __name__ == '__main__':
    sys.exit(main())
