"""vsa-zero against the simulated joint: its motor zero is the true one, so it finds 0."""

import re

from harness import JointHarness
from spin_thread import SpinThread

from vsa_ros.cli.zero import main as vsa_zero
from vsa_ros.nodes._ros import events_executor


def test_zero_offsets_from_the_pots_match_the_sim(capsys):
    joint = JointHarness()
    try:
        joint.command_setpoint(0.6, 0.15)                     # levers well deflected
        assert vsa_zero(['--namespace', joint.namespace, '--seconds', '1.0']) == 0
    finally:
        joint.close()
    out = capsys.readouterr().out
    moves = [float(x) for x in re.findall(r'moves our 0 by ([+-][0-9.]+) rad', out)]
    assert len(moves) == 2
    assert all(abs(x) < 0.01 for x in moves), out
    assert re.search(r'motor_upper: \{zero_offset_inc: -?\d+\}', out)


def test_zero_needs_a_running_joint(capsys):
    assert vsa_zero(['--namespace', 'nobody_here', '--seconds', '0.1', '--timeout', '1']) == 2
    assert 'is the joint running' in capsys.readouterr().err


def test_zero_finds_a_wrong_offset_over_canopen(tmp_path, capsys):
    """virtual_can with motor_upper's zero_offset_inc off by 3000 inc: vsa-zero says so."""

    import time

    from can_joint import VirtualCanJoint
    import rclpy
    from std_msgs.msg import Float64
    import yaml

    from vsa_ros.model.params import build_joint, mechanism_values
    from vsa_ros.nodes.bringup import node_factories, prepare
    from vsa_ros.paths import config_file
    from vsa_ros.sim.plant import PlantParams

    hardware = yaml.safe_load(config_file('hardware.yaml').read_text())
    params = hardware['/**/epos4_driver']['ros__parameters']
    params['motor_upper']['zero_offset_inc'] = 3000
    # One process emulates the drives beside the nodes: a GIL stall of their start-up on a
    # busy machine (seen: 0x8130 at 0.4 s) is no lost master; the watch itself is tested in
    # test/epos4 and test/nodes.
    for motor in ('motor_upper', 'motor_lower'):
        params[motor]['master_heartbeat_timeout_ms'] = 2000
    (tmp_path / 'hardware.yaml').write_text(yaml.safe_dump(hardware))
    channel, ns = f'zero_{time.monotonic_ns()}', '/zerocan'
    virtual = VirtualCanJoint(channel, PlantParams(build_joint(mechanism_values(
        config_file('mechanism.yaml')))))
    virtual.upper.position = 3000.0             # the motor sits where the config says 0 is
    virtual.start()
    ctx = rclpy.Context()
    bringup = prepare(['virtual_can', '--namespace', ns, '--hardware',
                       str(tmp_path / 'hardware.yaml')])
    rclpy.init(context=ctx, args=['x', *bringup.ros_args])
    nodes = [f() for f in node_factories(bringup, channels={'can0': channel}, context=ctx)]
    probe = rclpy.create_node('probe', namespace=ns, context=ctx)
    pubs = [probe.create_publisher(Float64, t, 10) for t in ('stiffness_setpoint',
                                                             'position_setpoint')]
    executor = events_executor(ctx)
    for node in nodes + [probe]:
        executor.add_node(node)
    spinner = SpinThread(executor)
    try:
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and any(p.get_subscription_count() == 0 for p in pubs):
            time.sleep(0.05)
        pubs[0].publish(Float64(data=0.6))
        pubs[1].publish(Float64(data=0.0))
        # wound in; the joint sits off 0 (wrong zero). Wait until motors and link are still.
        deadline, still_since = time.monotonic() + 15, None
        while time.monotonic() < deadline:
            moving = abs(virtual.state.velocity_rad_s) > 1e-3 or abs(virtual.upper.velocity) > 1
            still_since = None if moving else (still_since or time.monotonic())
            if still_since and time.monotonic() - still_since > 1.0:
                break
            time.sleep(0.05)
        assert vsa_zero(['--namespace', ns, '--hardware', str(tmp_path / 'hardware.yaml')]) == 0
    finally:
        spinner.stop()
        for node in nodes:
            getattr(node, 'shutdown', lambda: None)()
            node.destroy_node()
        probe.destroy_node()
        rclpy.shutdown(context=ctx)
        virtual.stop()
    out = capsys.readouterr().out
    upper = int(re.search(r'motor_upper: \{zero_offset_inc: (-?\d+)\}', out).group(1))
    lower = int(re.search(r'motor_lower: \{zero_offset_inc: (-?\d+)\}', out).group(1))
    # the 3000 inc error is found to within ±250 inc (±20 mrad of motor angle; seen ≤ 93)
    assert abs(upper) < 250 and abs(lower) < 250, out

