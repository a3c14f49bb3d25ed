"""One epos4_driver per finger (vsa-bringup hand hardware --only drivers --fingers F, here on
emulated buses): each takes its finger's motors out of the hand's 18-name motor_commands
and publishes only its own motor_states."""

import os
import time

import numpy as np
import rclpy
from sensor_msgs.msg import JointState
from spin_thread import SpinThread
from system.stack_cli import starved_drive_plan

from vsa_ros.epos4.params import build_bus_configs, epos4_driver_values
from vsa_ros.nodes import bringup
from vsa_ros.nodes._ros import events_executor
from vsa_ros.sim.virtual_buses import VirtualBuses

MOTORS = [f'{f}_{j}_{s}' for f in ('index', 'middle', 'thumb') for j in ('mcp', 'pip', 'dip')
          for s in ('upper', 'lower')]


def test_finger_drivers_take_their_own_motors_from_the_hands_commands(tmp_path):
    # (a starved emulation's watchdogs: a loaded machine delayed the master's heartbeat
    # past the default 0.1 s at start, and every drive of a finger faulted 0x8130)
    drives = starved_drive_plan(tmp_path, 'presets/hand_drives.yaml')
    plan = build_bus_configs(epos4_driver_values(drives))
    virtual = VirtualBuses(plan, f'hand_drivers_{os.getpid()}_{time.monotonic_ns()}')
    virtual.start()
    context = rclpy.Context()
    rclpy.init(context=context)
    nodes = []
    for finger in ('index', 'thumb'):
        b = bringup.prepare(['hand', 'hardware', '--only', 'drivers', '--fingers', finger,
                             '--namespace', '/fingers', '--hardware', str(drives)])
        (factory,) = bringup.node_factories(b, virtual=virtual, context=context)
        nodes.append(factory())
    probe = rclpy.create_node('probe', namespace='/fingers', context=context)
    states: dict[str, set] = {}
    probe.create_subscription(
        JointState, 'motor_states',
        lambda m: states.setdefault(tuple(sorted(m.name))[0].split('_')[0], set()).update(
            m.name), 20)
    commands = probe.create_publisher(JointState, 'motor_commands', 10)
    executor = events_executor(context)
    for node in (*nodes, probe):
        executor.add_node(node)
    spinner = SpinThread(executor)
    try:
        assert [n.get_name() for n in nodes] == ['epos4_driver_index', 'epos4_driver_thumb']
        targets = np.linspace(0.1, 0.6, len(MOTORS))
        deadline = time.monotonic() + 30            # (a wall deadline for a starved box)
        while time.monotonic() < deadline:
            msg = JointState(name=MOTORS, position=targets.tolist())
            commands.publish(msg)
            moved = [abs(virtual.drive(m).position_rad(150.0) - t) < 1e-3
                     for m, t in zip(MOTORS, targets, strict=True)]
            if all(moved[:6]) and all(moved[12:]):
                break
            time.sleep(0.05)
        assert all(moved[:6]) and all(moved[12:]), moved
        assert not any(moved[6:12])              # no driver for the middle finger here
        # Each driver publishes the pots on its own drives' analog inputs, no others.
        for node, finger in zip(nodes, ('index', 'thumb'), strict=True):
            pots = sorted(t.rsplit('/', 1)[1] for t, _ in
                          probe.get_publisher_names_and_types_by_node(node.get_name(),
                                                                      '/fingers')
                          if '/pot_raw/' in t)
            assert len(pots) == 9 and all(p.startswith(f'{finger}_') for p in pots), pots
        assert states['index'] == set(MOTORS[:6]) and states['thumb'] == set(MOTORS[12:])
    finally:
        spinner.stop()
        for node in nodes:
            node.shutdown()
            node.destroy_node()
        probe.destroy_node()
        rclpy.shutdown(context=context)
        virtual.stop()


def test_bringup_refuses_parts_a_mode_does_not_have(capsys):
    assert bringup.main(['hand', 'sim', '--fingers', 'index']) == 2
    assert '--fingers applies to the drivers of hardware mode' in capsys.readouterr().err
    assert bringup.main(['hand', 'hardware', '--only', 'plant']) == 2
    assert 'hardware has no plant' in capsys.readouterr().err
    assert bringup.main(['hand', 'hardware', '--only', 'drivers', '--fingers', 'pinky']) == 2
    assert "no bus of the plan carries ['pinky']" in capsys.readouterr().err
