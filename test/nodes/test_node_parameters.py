"""Parameters are declared with descriptors and rejected at start-up, naming the parameter."""

import pytest
import rclpy
from rclpy.exceptions import InvalidParameterValueException
from rclpy.parameter import Parameter

from vsa_ros.control.params import COMMANDER_PARAMS
from vsa_ros.nodes.commander import CommanderNode
from vsa_ros.nodes.plant import SimPlantNode
from vsa_ros.nodes.pot_sensor import PotSensorNode
from vsa_ros.params import ParameterError


@pytest.fixture
def context():
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    yield ctx
    rclpy.shutdown(context=ctx)


def _make(cls, context, **values):
    return cls(context=context, namespace='/params_test',
               parameter_overrides=[Parameter(k, value=v) for k, v in values.items()])


@pytest.mark.parametrize('cls, name, value', [
    (CommanderNode, 'joint.radius_m', -0.01),
    (CommanderNode, 'rate_hz', 0.0),
    (CommanderNode, 'mechanism.theta_i_deg', float('nan')),
    (SimPlantNode, 'step_s', 0.5),
    (SimPlantNode, 'pot.adc_bits', 40),
    (PotSensorNode, 'median_window', 0),
])
def test_out_of_range_is_rejected_at_declare_time(context, cls, name, value):
    with pytest.raises(InvalidParameterValueException, match=name.replace('.', r'\.')):
        _make(cls, context, **{name: value})


@pytest.mark.parametrize('cls, name, value, text', [
    (CommanderNode, 'mechanism.lever_length', 0.3, 'overlap'),
    (CommanderNode, 'joint.max_lever_angle_deg', 119.0, 'travel'),
    (SimPlantNode, 'fault.stall_motor', 'motor_left', 'one of'),
    (SimPlantNode, 'dynamics.hard_limit_rad', 1.0, 'beyond joint.limit_rad'),
    (PotSensorNode, 'lever_upper.volts_b', 0.5, 'differ'),
    (PotSensorNode, 'median_window', 4, 'odd'),
    (PotSensorNode, 'source', 'spi', 'one of'),
])
def test_cross_field_rules_name_the_parameter(context, cls, name, value, text):
    with pytest.raises(ParameterError, match=text) as info:
        _make(cls, context, **{name: value})
    assert info.value.name == name


def test_descriptors_carry_description_unit_and_range(context):
    node = _make(CommanderNode, context)
    try:
        d = node.describe_parameter('max_motor_speed_rad_s')
        assert 'rad/s' in d.description and d.read_only
        spec = next(s for s in COMMANDER_PARAMS if s.name == 'max_motor_speed_rad_s')
        assert d.floating_point_range[0].from_value == spec.low
        assert d.floating_point_range[0].to_value == spec.high
    finally:
        node.destroy_node()


def test_iio_source_without_device_fails_clearly(context, tmp_path):
    with pytest.raises(FileNotFoundError, match='iio_device'):
        _make(PotSensorNode, context, source='iio', iio_device=str(tmp_path / 'nope'))


@pytest.mark.parametrize('cls, name, closest', [
    (CommanderNode, 'max_motor_speed_rad_ss', 'max_motor_speed_rad_s'),
    (CommanderNode, 'scale.spring_rate_n_per_mmm', 'scale.spring_rate_n_per_mm'),
    (SimPlantNode, 'motor.profile_velocity_rad', 'motor.profile_velocity_rad_s'),
    (PotSensorNode, 'lever_upper.volts_bb', 'lever_upper.volts_b'),
])
def test_a_misspelt_override_is_refused_naming_the_closest(context, cls, name, closest):
    from vsa_ros.nodes._ros import refuse_misspelt_overrides
    node = _make(cls, context, **{name: 1.0})
    try:
        with pytest.raises(ParameterError, match=f'did you mean {closest}') as info:
            refuse_misspelt_overrides(node)
        assert info.value.name == name and node.get_name() in str(info.value)
    finally:
        node.destroy_node()


def test_overrides_meant_for_other_nodes_pass(context):
    """The wildcard block gives every node the mechanism; the pots declare none of it."""
    from vsa_ros.nodes._ros import refuse_misspelt_overrides
    node = _make(PotSensorNode, context, **{'scale.spring_rate_n_per_mm': 2.0,
                                            'max_motor_speed_rad_s': 3.0})
    try:
        refuse_misspelt_overrides(node)
    finally:
        node.destroy_node()


def test_a_misspelt_parameter_file_stops_the_bringup(tmp_path, capfd):
    """Through the real start-up path (run_nodes): exit 1 and one line naming it."""
    from vsa_ros.nodes._ros import run_nodes
    from vsa_ros.paths import config_file
    bad = tmp_path / 'calibrated.yaml'
    bad.write_text('/**:\n  ros__parameters:\n    joint:\n      radius_mm: 0.02\n')
    code = run_nodes([lambda: CommanderNode(namespace='/misspelt')],
                     ['--ros-args', '--params-file', str(config_file('mechanism.yaml')),
                      '--params-file', str(config_file('commander.yaml')),
                      '--params-file', str(bad)])
    assert code == 1
    err = capfd.readouterr().err
    assert 'cannot start: parameter joint.radius_mm=0.02' in err and 'did you mean' in err
