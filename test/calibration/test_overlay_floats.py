"""Every float an overlay writes stays a float: ROS refuses an integer literal for a DOUBLE
parameter (``angle_b_rad: 1`` stopped a calibrated bringup), PyYAML reads ``1e-07`` as a
string."""

import math

import numpy as np
import pytest
import rclpy
import yaml

from vsa_ros.calibration.fit import Calibration
from vsa_ros.calibration.overlay import float_literal, overlay_text
from vsa_ros.paths import config_file

VALUES = (1.0, 2.0, 1e-7, -3.0, 0.5, 123456789.0, 1.5e12)


@pytest.mark.parametrize('value', VALUES)
def test_a_float_literal_is_a_float_to_pyyaml(value):
    text = float_literal(value)
    read = yaml.safe_load(f'x: {text}')['x']
    assert isinstance(read, float) and read == pytest.approx(value, rel=1e-5), text


def _calibration(fitted):
    return Calibration(values={}, prior={}, fitted=fitted, bootstrap_std={}, unidentifiable={},
                       correlation=np.eye(len(fitted)), condition_number=1.0,
                       rms_before={}, rms_after={}, noise={})


def test_overlays_of_round_values_load_through_params_file(tmp_path):
    from rclpy.node import Node
    fitted = {'scale.spring_rate_n_per_mm': (2.0, 0.01), 'joint.radius_m': (1e-7, 1e-9),
              'mechanism.pretension': (1.0, 0.1),
              # an offset that leaves lever_upper's angle_b_rad at exactly 1.0 rad
              'pot.lever_upper_offset_rad': (0.0, 1e-4)}
    pots = yaml.safe_load(config_file('pot_sensor.yaml').read_text())
    block = next(iter(pots.values()))['ros__parameters']
    fitted['pot.lever_upper_offset_rad'] = (float(block['lever_upper']['angle_b_rad']) - 1.0,
                                            1e-4)
    path = tmp_path / 'calibrated.yaml'
    path.write_text(overlay_text(_calibration(fitted), 'test', config_file('pot_sensor.yaml')))
    assert 'angle_b_rad: 1.0}' in path.read_text()
    context = rclpy.Context()
    rclpy.init(context=context, args=['--ros-args', '--params-file', str(path)])
    try:
        for name, keys in (('commander', ('scale.spring_rate_n_per_mm', 'joint.radius_m',
                                          'mechanism.pretension')),
                           ('pot_sensor', ('lever_upper.angle_b_rad',
                                           'lever_upper.angle_a_rad'))):
            node = Node(name, context=context)
            for key in keys:                      # declared DOUBLE: an INTEGER would raise
                value = node.declare_parameter(key, 0.5).value
                assert isinstance(value, float) and math.isfinite(value), (key, value)
            node.destroy_node()
    finally:
        rclpy.shutdown(context=context)
