"""pot_sensor reading a Linux IIO device (a sysfs directory made here) into joint_states."""

import math
import time

import pytest
import rclpy
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from spin_thread import SpinThread

from vsa_ros.nodes._ros import events_executor
from vsa_ros.nodes.pot_sensor import PotSensorNode

VOLTS_PER_RAD = 5.0 / math.radians(300.0)


def _write(dev, index, volts, scale_mv=1.0):
    (dev / f'in_voltage{index}_raw').write_text(f'{round(volts * 1000 / scale_mv)}\n')


def test_iio_source_publishes_calibrated_angles_and_flags_a_bad_channel(tmp_path):
    dev = tmp_path / 'iio:device0'
    dev.mkdir()
    (dev / 'in_voltage_scale').write_text('1.0\n')          # 1 mV per count
    _write(dev, 0, 0.5 + 0.4 * VOLTS_PER_RAD)             # lever_upper 0.4 rad
    _write(dev, 1, 0.5 + 0.1 * VOLTS_PER_RAD)             # lever_lower 0.1 rad
    _write(dev, 2, 2.5 - 0.2 * VOLTS_PER_RAD)             # finger_joint -0.2 rad
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = PotSensorNode(context=ctx, namespace='/iio_test', parameter_overrides=[
        Parameter('source', value='iio'), Parameter('iio_device', value=str(dev)),
        Parameter('freeze_timeout_s', value=0.0)])
    got = []
    listener = rclpy.create_node('listener', namespace='/iio_test', context=ctx)
    listener.create_subscription(JointState, 'joint_states', got.append, 10)
    executor = events_executor(ctx)
    executor.add_node(node)
    executor.add_node(listener)
    spinner = SpinThread(executor)
    try:
        deadline = time.monotonic() + 10
        while len(got) < 20 and time.monotonic() < deadline:
            time.sleep(0.05)
        msg = got[-1]
        assert list(msg.name) == ['lever_upper', 'lever_lower', 'finger_joint']
        assert msg.position == pytest.approx([0.4, 0.1, -0.2], abs=2e-3)
        _write(dev, 1, 0.0)                                   # wiper open: 0 V
        deadline = time.monotonic() + 5
        while not math.isnan(got[-1].position[1]) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert math.isnan(got[-1].position[1]) and not math.isnan(got[-1].position[0])
    finally:
        spinner.stop()
        node.destroy_node()
        listener.destroy_node()
        rclpy.shutdown(context=ctx)
