"""``vsa-bringup [DESCRIPTION] sim|virtual_can|hardware``: a description's nodes in one
process, one executor (no launch_ros here): the node set `launch/vsa.launch.py` starts,
from the same plan (`vsa_ros.launch_plan.launch_nodes`).

DESCRIPTION is `joint` (the default), `finger`, `hand` (config/) or a description file,
named and namespaced as it says; its nodes are those its `nodes` names (the joint's
sim_plant, pot_sensor and commander; a finger's and the hand's hand_sim, hand_pots and
hand_commander), its plant the description's (`analytic`: the single joint's own
physics; `mujoco`: any description) unless `--plant`. Every mode runs the same sensing:
the pots' volts through the pots node.

- ``sim``: the plant, the pots node and the commander. The plant drives /clock and every
  node runs on it (use_sim_time: a plant behind real time slows the whole stack together,
  msg_docs/sim.md); `--wall-clock` runs them on the wall clock.
- ``virtual_can``: the epos4_driver talking CANopen to a VirtualEpos4 per motor on
  python-can virtual buses (one per bus of the description's drive plan, or `--hardware
  FILE`), the plant closing the loop on the emulated drives' positions and feeding the
  pots' volts to their analog inputs, the pots node and the commander: the hardware's
  chain, drives and pots included. A plan of more than two drives cycles at
  VIRTUAL_CYCLE_HZ beside the plant unless `--cycle-hz`; `--only drivers` starts the
  emulated drives and the driver alone (`vsa-bringup hand virtual_can --only drivers`: the
  hand's 18 drives on 9 buses at 1 kHz).
- ``hardware``: the same against real drives.

``--only plant|drivers|pots|commander`` starts one part (the others in other processes or
on other machines of the same domain; in virtual_can the plant takes the drivers with
it); ``--fingers index,thumb`` gives the drivers only those fingers' buses.
``--record`` adds the recorder (the description's topics), and ``--foxglove
[--foxglove-port N]`` the Foxglove WebSocket bridge (127.0.0.1 only). A description, a
mechanism file or a drive plan that is wrong (a drive plan without a drive for every
motor of the description or, in virtual_can, an analog input for every pot) is refused
before anything starts, naming the file, the line and the key: exit 2. Ctrl-C or SIGTERM
shuts everything down cleanly (drives quick-stopped and disabled).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
import dataclasses
import os
from pathlib import Path
import sys

from rclpy.node import Node
from rclpy.parameter import Parameter

from vsa_ros.description.description import Description
from vsa_ros.launch_plan import (
    analog_inputs,
    checked_plan,
    drive_plan_file,
    drive_positions,
    finger_buses,
    launch_nodes,
    LaunchNode,
    MODE_PARTS,
    motor_loads,
    parts_of,
)
from vsa_ros.nodes._ros import run_nodes
from vsa_ros.paths import config_file
from vsa_ros.sensing.feed import VoltsFeed

__all__ = ['Bringup', 'prepare', 'node_factories', 'main']

#: virtual_can's cycle of a plan of more than two drives unless --cycle-hz: on two cores
#: the 18 emulated drives at the plan's 1 kHz fall behind their commands (a tracking fault
#: in about half the starts, measured); at 250 Hz they keep up.
VIRTUAL_CYCLE_HZ = 250.0
#: What each part serves, for the start-up summary (`{j}`: a joint's own topic folder).
TOPICS = {
    'commander': ('{j}stiffness_setpoint', '{j}position_setpoint', 'joint_trajectory',
                  'motor_commands', '{j}stiffness_estimate', 'clear_faults (service)',
                  'follow_joint_trajectory (action)', 'controller_state'),
    'robot_state_publisher': ('robot_description', '/tf', '/tf_static'),
    'pots': ('pot_raw/<channel> (V) -> joint_states',),
    'plant': ('motor_states', 'pot_raw/<channel>', '{j}sim/external_torque',
              'sim/joint_torque', 'sim/ground_truth', '{j}sim/stiffness',
              'sim/measure_stiffness (service)'),
    'drivers': ('motor_states', 'pot_raw/<channel>', 'drives/* (services)'),
}


@dataclasses.dataclass
class Bringup:
    """What a bringup starts, read and checked before anything does (`prepare`)."""

    args: argparse.Namespace
    name: str
    hand: Description
    plant: str
    parts: list[str]
    nodes: list[LaunchNode]
    ros_args: list[str]
    plan: list | None = None
    driver_values: dict | None = None
    drives_only: bool = False

    @property
    def sim_time(self) -> bool:
        return self.args.mode == 'sim' and not self.args.wall_clock


def _parser(prog: str) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=prog, description=__doc__.split('\n')[0])
    parser.add_argument('mode', choices=sorted(MODE_PARTS), help='which node set to start '
                        '(vsa-bringup DESCRIPTION MODE: finger, hand or a description file)')
    parser.add_argument('--plant', choices=('analytic', 'mujoco'),
                        help="the simulation: the description's (analytic: the single "
                        "joint's own physics) or mujoco (any description)")
    parser.add_argument('--namespace', help="namespace of the nodes (the description's)")
    parser.add_argument('--only', choices=sorted({p for ps in MODE_PARTS.values() for p in ps}),
                        help='start only this part (the others run in other processes)')
    parser.add_argument('--fingers', default='',
                        help="drivers: only these fingers' buses (comma-separated)")
    parser.add_argument('--hardware', type=Path, help='virtual_can/hardware: the driver '
                        "parameter file (default: the description's drives)")
    parser.add_argument('--cycle-hz', type=float, help="drivers: every bus's SYNC cycle "
                        "instead of the file's (virtual_can of more than two drives: "
                        f'{VIRTUAL_CYCLE_HZ:g} Hz)')
    parser.add_argument('--routing', default='', help="cable routing of the description "
                        "(default: the file's own; config/hand.yaml has serial, through_axis)")
    parser.add_argument('--hand-file', type=Path, help='the description file instead '
                        '(as the DESCRIPTION argument)')
    parser.add_argument('--no-object', action='store_true', help='MuJoCo: no object on the '
                        'stand')
    parser.add_argument('--wall-clock', action='store_true',
                        help='sim: run on the wall clock, not on the /clock the plant drives')
    parser.add_argument('--record', action='store_true',
                        help="also record the description's topics into a bag under bags/")
    parser.add_argument('--bag-dir', type=Path,
                        help='with --record: where bags go (default: recorder.yaml, bags/)')
    parser.add_argument('--foxglove', action='store_true', help="also serve the description's "
                        'topics over the Foxglove WebSocket protocol (127.0.0.1)')
    parser.add_argument('--foxglove-port', type=int, metavar='N',
                        help='with --foxglove: the port (default: foxglove_bridge.yaml, 8765)')
    parser.add_argument('--config-dir', type=Path,
                        help='directory with the YAML files (default: the installed config/)')
    return parser


def prepare(argv: list[str]) -> Bringup:
    """Read and check everything a bringup needs: the description (and its mechanism
    files), its plant, the parts of the mode, their nodes and parameter files, the drive
    plan.

    Raises:
        FileNotFoundError, ValueError, ModelError: what is missing or wrong, named.
    """
    from vsa_ros.description.description import description_path, load_description, PLANTS
    ours, extra = (argv[:argv.index('--ros-args')], argv[argv.index('--ros-args') + 1:]) \
        if '--ros-args' in argv else (argv, [])
    named = bool(ours) and ours[0] not in MODE_PARTS and not ours[0].startswith('-')
    name, ours = (ours[0], ours[1:]) if named else ('joint', ours)
    args = _parser('vsa-bringup' + (f' {name}' if named else '')).parse_args(ours)
    if args.foxglove_port is not None and not args.foxglove:
        raise ValueError('--foxglove-port needs --foxglove')
    path = args.hand_file or description_path(name)
    if not path.is_file():
        raise FileNotFoundError(f'{path}: no such description file')
    hand = load_description(path, args.routing)
    plant = args.plant or hand.plant
    if (PLANTS[plant] or len(hand.joint_names)) < len(hand.joint_names):
        raise ValueError(f'{path}: plant={plant} simulates {PLANTS[plant]} joint(s), not '
                         f'{len(hand.joint_names)}: give --plant mujoco')
    args.namespace = '/' + (args.namespace or hand.namespace).strip('/')
    bringup = Bringup(args, name, hand, plant, parts_of(args), [], [])
    if 'drivers' in bringup.parts:
        _drive_plan(bringup)
    bringup.nodes = _nodes(bringup)
    bringup.ros_args = _ros_args(bringup, extra)
    return bringup


def _drive_plan(b: Bringup) -> None:
    """The checked plan (virtual_can's `--only drivers`: the emulated drives and the
    driver alone, no plant moving them)."""
    path = drive_plan_file(b.args.hardware, b.args.config_dir, b.hand)
    b.plan, b.driver_values = checked_plan(path, b.hand, b.args.mode, b.args.fingers)
    b.drives_only = b.args.mode == 'virtual_can' and b.parts == ['drivers']
    if b.args.mode == 'virtual_can' and b.args.cycle_hz is None and not b.drives_only and \
            sum(len(bus.drives) for bus in b.plan) > 2:
        b.args.cycle_hz = VIRTUAL_CYCLE_HZ


def _nodes(b: Bringup) -> list[LaunchNode]:
    """The launch plan's nodes of the chosen parts and the bridge (virtual_can:
    hardware's, and the plant closing the loop)."""
    sim = b.args.mode == 'sim'
    nodes = launch_nodes(b.hand, sim, routing=b.args.routing, sim_time=b.sim_time,
                         plant=b.args.plant or '', foxglove=b.args.foxglove,
                         config_dir=b.args.config_dir)
    if b.args.mode == 'virtual_can':           # the plant first: the analog inputs
        nodes = [n for n in launch_nodes(b.hand, True, routing=b.args.routing,
                                         plant=b.args.plant or '',
                                         config_dir=b.args.config_dir)
                 if n.part == 'plant'] + nodes
    return [n for n in nodes if n.part in (*b.parts, 'foxglove')]


#: Files a --config-dir made before they existed may lack: the installed one is used.
INSTALLED_IF_MISSING = {'robot_state_publisher.yaml'}


def _config(b: Bringup, name: str) -> Path:
    if not b.args.config_dir:
        return config_file(name)
    path = b.args.config_dir / name
    return config_file(name) if name in INSTALLED_IF_MISSING and not path.is_file() else path


def _ros_args(b: Bringup, extra: list[str]) -> list[str]:
    """Every node's parameter files (the drivers take their plan as overrides: a finger's
    driver has a name of its own, which the file's /**/epos4_driver misses)."""
    names = [f for n in b.nodes if n.part != 'drivers' for f in n.files]
    names += ['recorder.yaml'] * b.args.record
    args = ['--ros-args']
    for name in dict.fromkeys(names):
        path = _config(b, name)
        if not path.is_file():
            raise FileNotFoundError(f'{path}: no such configuration file')
        args += ['--params-file', str(path)]
    return args + extra


def node_factories(b: Bringup, *, virtual=None, channels: dict[str, str] | None = None,
                   context=None) -> list[Callable[[], Node]]:
    """Constructors of the bringup's nodes (`virtual`: the emulated buses of virtual_can,
    the plant on their motors; `channels`: bus name -> virtual channel of drives the
    caller emulates, plant and all: no plant node then; `context`: an rclpy Context, for
    tests)."""
    from vsa_ros.nodes.commander import CommanderNode, HandCommanderNode
    from vsa_ros.nodes.plant import HandSimNode, SimPlantNode
    from vsa_ros.nodes.pot_sensor import HandPotsNode, PotSensorNode
    from vsa_ros.nodes.robot_state_publisher import RobotStatePublisherNode
    classes = {'commander': CommanderNode, 'hand_commander': HandCommanderNode,
               'pot_sensor': PotSensorNode, 'hand_pots': HandPotsNode,
               'sim_plant': SimPlantNode, 'hand_sim': HandSimNode,
               'robot_state_publisher': RobotStatePublisherNode}
    ns, args = b.args.namespace, b.args
    own_plant = channels is None
    channels = channels if channels is not None else (virtual.channels if virtual else {})
    interface = virtual.interface if virtual is not None else 'virtual'
    clock = [Parameter('use_sim_time', value=b.sim_time)]
    feed = _volts_feed(b, virtual is not None or not own_plant)
    factories: list[Callable[[], Node]] = []
    for node in b.nodes:
        overrides = [Parameter(k, value=v) for k, v in node.parameters.items()]
        if node.part == 'drivers':
            factories.append(_driver(b, channels, interface, clock, context, feed))
            continue
        if node.part == 'plant' and not own_plant:
            continue                             # (the caller's emulation has it)
        if node.part == 'foxglove':
            # Imported only when asked for: the SDK starts its own runtime.
            from vsa_ros.nodes.foxglove_bridge import FoxgloveBridgeNode
            classes['foxglove_bridge'] = FoxgloveBridgeNode
            if args.foxglove_port is not None:
                overrides.append(Parameter('port', value=int(args.foxglove_port)))
        extra: dict[str, object] = {}
        if node.part == 'pots':
            extra = {'volts_feed': feed}
        if node.part == 'plant':
            overrides += [Parameter('with_object', value=False)] * args.no_object
            if virtual is not None:
                extra = {'motor_source': drive_positions(b.hand, virtual),
                         'pot_sink': analog_inputs(virtual, b.driver_values),
                         'load_sink': motor_loads(b.hand, virtual, b.driver_values)}
            else:
                extra = {'volts_feed': feed}
        cls = classes[node.executable]
        factories.append(lambda cls=cls, o=overrides, e=extra: cls(
            **e, namespace=ns, context=context, parameter_overrides=o))
    if args.record:         # first, so that it is destroyed last: it closes the bag after
        factories.insert(0, _recorder(b, clock, context))    # the others stop publishing
    return factories


def _volts_feed(b: Bringup, drives_read_pots: bool) -> VoltsFeed | None:
    """The in-process hand-off of every pot's volts from the plant (sim) or the drivers'
    analog inputs to the pots node, when both run here (`vsa_ros.sensing.feed`); None when
    the pots or some of their sources run elsewhere (then pot_raw/<channel> carries them)."""
    parts = {n.part for n in b.nodes}
    source = 'drivers' if drives_read_pots or b.args.mode == 'hardware' else 'plant'
    if 'pots' not in parts or source not in parts or (source == 'drivers' and b.args.fingers):
        return None
    if source == 'plant':
        return VoltsFeed(b.hand.pot_channels)
    from vsa_ros.epos4.params import analog_wiring
    return VoltsFeed(list(analog_wiring(b.driver_values)))


def _driver(b: Bringup, channels: dict[str, str], interface: str, clock, context,
            feed: VoltsFeed | None) -> Callable[[], Node]:
    from vsa_ros.nodes.epos4_driver import Epos4DriverNode
    args, values = b.args, dict(b.driver_values)
    values.update({f'bus.{bus}.{key}': value for bus, channel in channels.items()
                   for key, value in (('interface', interface), ('channel', channel))})
    if args.cycle_hz:
        values.update({f'bus.{bus.name}.cycle_hz': float(args.cycle_hz) for bus in b.plan})
    name = 'epos4_driver'
    if args.fingers:
        from vsa_ros.epos4.params import analog_wiring
        values['buses'] = finger_buses(b.plan, args.fingers.split(','), b.hand.finger_of)
        mine = {d.joint for bus in b.plan if bus.name in values['buses'] for d in bus.drives}
        values['analog_channels'] = [ch for ch, (drive, _) in analog_wiring(values).items()
                                     if drive in mine] or ['']
        values['ignore_other_motors'] = True
        name += '_' + '_'.join(args.fingers.split(','))
    overrides = [Parameter(k, value=v) for k, v in values.items()] + clock
    return lambda: Epos4DriverNode(name, namespace=args.namespace, context=context,
                                   parameter_overrides=overrides, volts_feed=feed)


def _recorder(b: Bringup, clock, context) -> Callable[[], Node]:
    from vsa_ros.description.topics import description_topics
    from vsa_ros.nodes.recorder import RecorderNode
    overrides = [*clock, Parameter('topics', value=description_topics(b.hand)),
                 Parameter('experiment', value=Path(b.hand.source).stem)]
    if b.args.bag_dir:
        overrides.append(Parameter('output_dir', value=str(b.args.bag_dir)))
    return lambda: RecorderNode(namespace=b.args.namespace, context=context,
                                parameter_overrides=overrides)


def _summary(b: Bringup) -> None:
    """What starts, and where, on stdout."""
    from vsa_ros.live.layout import layout_file
    hand, ns, args = b.hand, b.args.namespace, b.args
    print(f'vsa-bringup {b.name} {args.mode}: {", ".join(b.parts)} in namespace {ns} '
          f'({len(hand.fingers)} finger(s), {len(hand.joint_names)} joint(s), '
          f'{len(hand.cable_names)} motors, plant {b.plant}: {hand.source})', flush=True)
    if b.drives_only:
        print(f'  (the driver alone, {sum(len(bus.drives) for bus in b.plan)} drives on '
              f'{len(b.plan)} buses, no plant moving them)', flush=True)
    folder = '<joint>/' if hand.labelled else ''
    for node in (n for n in b.nodes if n.part != 'foxglove'):    # (said below)
        key = node.executable if node.executable == 'robot_state_publisher' else node.part
        print(f'  {node.executable:14s} ' + ', '.join(
            t if t.startswith('/') else f'{ns}/{t.format(j=folder)}' for t in TOPICS[key]),
            flush=True)
    if args.record:
        print("  recorder       the description's topics -> bags/ (rosbag2, MCAP)", flush=True)
    if args.foxglove:
        port = args.foxglove_port if args.foxglove_port is not None else 8765
        print(f'  foxglove       ws://127.0.0.1:{port}: Foxglove WebSocket, layout '
              f'config/foxglove/{layout_file(hand)}', flush=True)
    if args.mode == 'sim':
        print('  clock          ' + ('sim time: the plant drives /clock, every node follows '
                                     'it' if b.sim_time else 'the wall clock'), flush=True)
    print('  diagnostics /diagnostics; Ctrl-C to stop', flush=True)


#: How many times a CAN emulator that died is started again before vsa-bringup gives up.
EMULATOR_RESTARTS = 3


def _restarting(virtual) -> Callable[[str], None]:
    """What to do when the emulator process ends under the stack: say so, start it again
    (the drives boot as after a power cycle, their motors where they were; the driver holds
    them, names each bus, and takes them back on drives/clear_faults), up to
    EMULATOR_RESTARTS times. The stack and its recording go on throughout."""
    from vsa_ros.sim.virtual_buses import EmulatorDied
    left = [EMULATOR_RESTARTS]

    def on_exit(how: str) -> None:
        if not left[0]:
            print(f'vsa-bringup: error: {how}: restarted {EMULATOR_RESTARTS} times already; '
                  'the driver holds the motors; restart vsa-bringup to go on',
                  file=sys.stderr, flush=True)
            return
        left[0] -= 1
        print(f'vsa-bringup: error: {how}: the driver holds the motors; starting the '
              'emulator again', file=sys.stderr, flush=True)
        try:
            virtual.start()
        except EmulatorDied as exc:
            print(f'vsa-bringup: error: {exc}; restart vsa-bringup to go on', file=sys.stderr,
                  flush=True)
            return
        print(f'vsa-bringup: the CAN emulator runs again in process {virtual.pid}; its drives '
              'booted: drives/clear_faults takes them back', file=sys.stderr, flush=True)
        virtual.watch(on_exit)
    return on_exit


def main(argv: list[str] | None = None) -> int:
    from vsa_ros.model.errors import ModelError
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        b = prepare(argv)
    except (FileNotFoundError, ValueError, ModelError) as exc:
        named = argv[:1] and argv[0] not in MODE_PARTS and not argv[0].startswith('-')
        print(f'vsa-bringup{" " + argv[0] if named else ""}: error: {exc}', file=sys.stderr)
        return 2
    _summary(b)
    virtual = None
    if b.args.mode == 'virtual_can' and 'drivers' in b.parts:
        from vsa_ros.sim.virtual_buses import EmulatorDied, VirtualBuses
        virtual = VirtualBuses(b.plan, f'vsa_can_{os.getpid()}')
        try:
            virtual.start()
        except EmulatorDied as exc:
            print(f'vsa-bringup: error: {exc}', file=sys.stderr)
            return 1
        virtual.watch(_restarting(virtual))
        print(f'  virtual CAN: {virtual.drive_count} VirtualEpos4 on {len(b.plan)} virtual '
              f'bus(es)' + (f' at {b.args.cycle_hz:g} Hz' if b.args.cycle_hz else '') +
              ('' if b.drives_only else ', the plant on their motors') +
              f', emulated in process {virtual.pid}', flush=True)
    try:
        return run_nodes(node_factories(b, virtual=virtual), args=['vsa-bringup', *b.ros_args])
    finally:
        if virtual is not None:
            virtual.stop()
