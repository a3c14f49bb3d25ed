"""The whole joint with CAN: commander + pot_sensor + epos4_driver against two VirtualEpos4,
the plant physics closing the loop (what `vsa-bringup virtual_can` starts)."""

import itertools
import time

from can_joint import VirtualCanJoint
import pytest
import rclpy
from sensor_msgs.msg import JointState
from spin_thread import SpinThread
from stack_cli import starved_config
from std_msgs.msg import Float64

from vsa_ros.model.params import build_joint, mechanism_values
from vsa_ros.nodes._ros import events_executor
from vsa_ros.nodes.bringup import node_factories, prepare
from vsa_ros.paths import config_file
from vsa_ros.sim.plant import PlantParams, readout

_n = itertools.count()


#: The commander's tracking timeout for an emulation starved of CPU: on a loaded 2-core
#: machine the emulated drives, the plant and the nodes in this one process lag a motor
#: behind its target for more than 1 s at times (seen: a tracking fault, latched, the joint
#: never reaching 0.3 rad). This test is about the setpoints reaching the joint over
#: CANopen; the fault has tests of its own.
STARVED_TRACKING = {'commander.yaml': {'tracking_timeout_s': 5.0}}


def test_setpoints_reach_the_joint_through_canopen(tmp_path):
    channel, ns = f'sys_can_{next(_n)}_{time.monotonic_ns()}', '/vcan'
    plant = PlantParams(build_joint(mechanism_values(config_file('mechanism.yaml'))))
    virtual = VirtualCanJoint(channel, plant)
    virtual.start()
    ctx = rclpy.Context()
    bringup = prepare(['virtual_can', '--namespace', ns, '--config-dir',
                       str(starved_config(tmp_path, STARVED_TRACKING))])
    rclpy.init(context=ctx, args=['x', *bringup.ros_args])
    nodes = []
    try:
        # the bringup's own node set and overrides for virtual_can, in this context
        for factory in node_factories(bringup, channels={'can0': channel}, context=ctx):
            nodes.append(factory())
        probe = rclpy.create_node('probe', namespace=ns, context=ctx)
        seen = {}
        probe.create_subscription(JointState, 'joint_states',
                                  lambda m: seen.__setitem__('q', m.position[2]), 10)
        probe.create_subscription(JointState, 'motor_states',
                                  lambda m: seen.__setitem__('effort', tuple(m.effort)), 10)
        probe.create_subscription(Float64, 'stiffness_estimate',
                                  lambda m: seen.__setitem__('k', m.data), 10)
        pubs = {t: probe.create_publisher(Float64, t, 10)
                for t in ('stiffness_setpoint', 'position_setpoint')}
        executor = events_executor(ctx)
        for node in nodes + [probe]:
            executor.add_node(node)
        spinner = SpinThread(executor)
        deadline = time.monotonic() + 30          # events, with wall deadlines for a slow box
        while time.monotonic() < deadline and (
                'k' not in seen or any(p.get_subscription_count() == 0 for p in pubs.values())):
            time.sleep(0.05)
        assert 'k' in seen, 'no stiffness_estimate: the CAN joint did not come up'
        deadline, sent = time.monotonic() + 40, -1.0
        while time.monotonic() < deadline and abs(virtual.state.position_rad - 0.3) > 2e-3:
            if time.monotonic() - sent > 2.0:   # again, until taken (setpoints are volatile)
                pubs['stiffness_setpoint'].publish(Float64(data=0.5))
                pubs['position_setpoint'].publish(Float64(data=0.3))
                sent = time.monotonic()
            time.sleep(0.05)
        time.sleep(1.0)
        assert virtual.state.position_rad == pytest.approx(0.3, abs=0.01)
        assert seen['q'] == pytest.approx(0.3, abs=0.01)        # measured via the drives' AIs
        assert seen['k'] == pytest.approx(0.5, rel=0.05)
        # the drives' motor currents (TPDO3) as the cables' torque on the motor pulleys
        truth, r_m = readout(plant, virtual.state), plant.joint.motor_radius_m
        assert seen['effort'] == pytest.approx(
            (truth.tension_upper_n * r_m, truth.tension_lower_n * r_m), rel=0.03)
        spinner.stop()
    finally:
        for node in nodes:
            getattr(node, 'shutdown', lambda: None)()
            node.destroy_node()
        rclpy.shutdown(context=ctx)
        virtual.stop()
