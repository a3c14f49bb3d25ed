"""What a bringup of a description starts, without ROS: the parts of each mode, the
buses of chosen fingers, the drive plan (checked against the description), and where the
emulated drives of virtual_can meet the simulated hand (motor positions in, pot volts out).
"""

from __future__ import annotations

from collections.abc import Callable
import dataclasses
from pathlib import Path

import numpy as np

from vsa_ros.description.description import check_drive_plan, Description
from vsa_ros.params import node_name

__all__ = ['MODE_PARTS', 'LaunchNode', 'launch_nodes', 'parts_of',
           'finger_buses', 'drive_plan_file', 'checked_plan', 'drive_positions',
           'analog_inputs', 'motor_loads']

#: The parts each mode starts, for every description: in simulation the plant stands in
#: for the drives, and the pots' volts go through the pots node as on hardware.
MODE_PARTS = {'sim': ('plant', 'pots', 'commander'),
              'virtual_can': ('plant', 'drivers', 'pots', 'commander'),
              'hardware': ('drivers', 'pots', 'commander')}


@dataclasses.dataclass(frozen=True)
class LaunchNode:
    """One node of a launch: its executable (also its name), its parameter files (under
    config/, in order), the parameters set on top, and the part it is (`MODE_PARTS`; the
    URDF's: 'commander' too; the bridge: 'foxglove')."""

    executable: str
    files: tuple[str, ...]
    parameters: dict[str, object]
    part: str = ''


def launch_nodes(hand: Description, use_sim: bool, *, drivers: bool = True,
                 routing: str = '', sim_time: bool = False, plant: str = '',
                 foxglove: bool = False, config_dir: Path | None = None) -> list[LaunchNode]:
    """What `ros2 launch vsa_ros vsa.launch.py description:=...` starts: the nodes of the
    description's parts in sim (`use_sim`) or on its drives, as vsa-bringup does, under
    the names of the parameter files its `nodes` gives.

    `hand.source` is given to every node as `hand_file`. `drivers` False leaves the
    drivers to another process; `sim_time`: the plant publishes /clock and every node runs
    on it; `plant` replaces the description's (the joint in MuJoCo: 'mujoco'); `foxglove`
    adds the bridge over the description's topics.
    """
    from vsa_ros.description.topics import client_publish_topics, description_topics
    from vsa_ros.live.params import MOTION_TOPICS
    clock: dict[str, object] = {'use_sim_time': sim_time}
    shared = {**clock, 'hand_file': str(hand.source), 'routing': routing}
    nodes = []
    for part in MODE_PARTS['sim' if use_sim else 'hardware']:
        if part == 'drivers':
            if drivers:
                nodes.append(LaunchNode('epos4_driver', (hand.drives,), clock, part))
            continue
        extra = {'publish_clock': sim_time, 'plant': plant} if part == 'plant' else {}
        files = tuple(hand.nodes[part])
        nodes.append(LaunchNode(node_name(files[-1], config_dir), files, {**shared, **extra},
                                part))
        if part == 'commander':      # the URDF and /tf go wherever the commander runs
            nodes.append(LaunchNode('robot_state_publisher', ('robot_state_publisher.yaml',),
                                    {**clock, 'hand_file': str(hand.source)}, part))
    if foxglove:
        nodes.append(LaunchNode('foxglove_bridge', ('foxglove_bridge.yaml',), {
            **clock, 'topics': description_topics(hand) + MOTION_TOPICS,
            'publish_topics': client_publish_topics(hand)}, 'foxglove'))
    return nodes


def parts_of(args) -> list[str]:
    """The parts this process runs (`args`: mode, only, fingers as vsa-bringup takes them;
    virtual_can: the plant takes the drivers with it).

    Raises:
        ValueError: a part the mode does not have, or --fingers where it cannot apply.
    """
    parts = list(MODE_PARTS[args.mode])
    if args.only:
        if args.only not in parts:
            raise ValueError(f'{args.mode} has no {args.only} (it has {parts})')
        parts = [args.only]
        if args.mode == 'virtual_can' and args.only == 'plant':   # (on the drives' motors)
            parts = ['plant', 'drivers']
    if args.fingers and (args.mode != 'hardware' or 'drivers' not in parts):
        raise ValueError('--fingers applies to the drivers of hardware mode (virtual_can '
                         'emulates the whole hand in one process)')
    return parts


def finger_buses(plan, fingers: list[str], finger_of: Callable[[str], str]) -> list[str]:
    """The buses carrying only drives of these fingers.

    Raises:
        ValueError: a finger with no bus, or a bus shared with another finger.
    """
    chosen = []
    for bus in plan:
        owners = {finger_of(d.joint) for d in bus.drives}
        if owners & set(fingers):
            if not owners <= set(fingers):
                raise ValueError(f'bus {bus.name} also carries {sorted(owners - set(fingers))}')
            chosen.append(bus.name)
    carried = {finger_of(d.joint) for b in plan if b.name in chosen for d in b.drives}
    missing = [f for f in fingers if f not in carried]
    if missing:
        raise ValueError(f'no bus of the plan carries {missing or fingers}')
    return chosen


def drive_positions(hand, virtual) -> Callable[[], np.ndarray]:
    """Where the emulated drives have the hand's motors [rad at the output]."""
    drives = [virtual.drive(name) for name in hand.cable_names]
    gears = [virtual.gear_ratio(name) for name in hand.cable_names]
    return lambda: np.array([d.position_rad(g) for d, g in zip(drives, gears, strict=True)])


def analog_inputs(virtual, driver_values) -> Callable[[dict[str, float]], None]:
    """Where the sim's pot volts go: the emulated drives' analog inputs they are wired to
    (the driver file's `analog.<channel>`; an unwired pot is not read)."""
    from vsa_ros.epos4.params import analog_wiring
    inputs = {ch: (virtual.drive(drive), number)
              for ch, (drive, number) in analog_wiring(driver_values).items()}

    def sink(volts: dict[str, float]) -> None:
        for ch, value in volts.items():
            if ch in inputs:
                drive, number = inputs[ch]
                drive.set_analog_input(number, value)
    return sink


def motor_loads(hand, virtual, driver_values) -> Callable[[np.ndarray], None]:
    """Where the sim's cable tensions [N] go: each emulated drive's motor shaft, through
    the plan's pulley and gearhead (`MotorLoad`), so that the drives measure the current
    that holds them."""
    from vsa_ros.epos4.motor_load import MotorLoad
    drives = [virtual.drive(name) for name in hand.cable_names]
    loads = [MotorLoad(0.0, float(driver_values[f'{n}.gear_ratio']),
                       float(driver_values[f'{n}.gear_efficiency']),
                       float(driver_values[f'{n}.pulley_radius_m'])) for n in hand.cable_names]

    def sink(tension_n: np.ndarray) -> None:
        for drive, load, tension in zip(drives, loads, tension_n, strict=True):
            drive.set_load(load.shaft_torque_nm(float(tension)))
    return sink


def drive_plan_file(hardware: Path | None, config_dir: Path | None,
                    hand: Description) -> Path:
    """--hardware, else the description's drive plan (under config/, or `config_dir`).

    Raises:
        ValueError: the description names none.
        FileNotFoundError: it is not in config/.
    """
    from vsa_ros.paths import config_file
    if hardware:
        return hardware
    if not hand.drives:
        raise ValueError(f'{hand.source}: drives: the description names no drive plan '
                         '(give --hardware FILE)')
    return config_dir / hand.drives if config_dir else config_file(hand.drives)


def checked_plan(path: Path, hand: Description, mode: str, fingers: str = ''):
    """(the bus plan, the driver values) of a drive plan file, refused unless it drives
    every motor of the description (and, in virtual_can, reads every pot on an analog
    input) and, with `fingers`, has buses of their own for them."""
    from vsa_ros.epos4.params import analog_wiring, build_bus_configs, epos4_driver_values
    values = epos4_driver_values(path)
    plan = build_bus_configs(values)
    check_drive_plan(hand, [d.joint for b in plan for d in b.drives],
                     list(analog_wiring(values)) if mode == 'virtual_can' else None,
                     str(path))
    if fingers:
        finger_buses(plan, fingers.split(','), hand.finger_of)
    return plan, values
