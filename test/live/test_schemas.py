"""ros2msg schemas and JSON -> CDR, without ROS (rclpy only to cross-check the bytes)."""

import math

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Float64
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from vsa_ros.live.schemas import (
    cdr_from_json,
    decode_cdr,
    message_schema,
    SchemaError,
    service_schemas,
)

JOINT_TYPES = ('std_msgs/msg/Float64', 'sensor_msgs/msg/JointState', 'std_msgs/msg/String',
               'trajectory_msgs/msg/JointTrajectory', 'diagnostic_msgs/msg/DiagnosticStatus',
               'diagnostic_msgs/msg/DiagnosticArray')


@pytest.mark.parametrize('msgtype', JOINT_TYPES)
def test_every_joint_type_has_a_full_definition(msgtype):
    schema = message_schema(msgtype)
    assert schema.encoding == 'ros2msg' and schema.name == msgtype
    # Every type it uses follows, in the MSG: sections Foxglove reads.
    for used in ('std_msgs/Header', 'builtin_interfaces/Time'):
        if 'Header header' in schema.text.split('=' * 80)[0]:
            assert f'MSG: {used}' in schema.text


def test_unknown_type_and_service_are_named():
    with pytest.raises(SchemaError, match='vsa_msgs/msg/Nope'):
        message_schema('vsa_msgs/msg/Nope')
    request, response = service_schemas('std_srvs/srv/SetBool')
    assert request.text == 'bool data\n' and 'string message' in response.text
    with pytest.raises(SchemaError, match='std_srvs/srv/Banana'):
        service_schemas('std_srvs/srv/Banana')


def test_json_gives_what_rclpy_gives():
    assert cdr_from_json('std_msgs/msg/Float64', {'data': 0.3}) == \
        bytes(serialize_message(Float64(data=0.3)))
    msg = JointTrajectory(joint_names=['finger_joint', 'finger_joint_stiffness'])
    point = JointTrajectoryPoint(positions=[0.1, 0.5], velocities=[0.0, 0.0])
    point.time_from_start.sec = 2
    msg.points = [point]
    ours = cdr_from_json('trajectory_msgs/msg/JointTrajectory', {
        'joint_names': ['finger_joint', 'finger_joint_stiffness'],
        'points': [{'positions': [0.1, 0.5], 'velocities': [0, 0],
                    'time_from_start': {'sec': 2}}]})
    # (Padding bytes differ between serializers: compare what rclpy reads back.)
    assert deserialize_message(ours, JointTrajectory) == msg


@pytest.mark.parametrize('value,match', [
    ({'dat': 1.0}, 'dat: no such field'),
    ({'data': 'x'}, "data='x': must be a number"),
    ({'data': True}, 'data=True: must be a number'),
    ([1.0], 'must be an object'),
])
def test_json_that_does_not_fit_names_the_field(value, match):
    with pytest.raises(SchemaError, match=match):
        cdr_from_json('std_msgs/msg/Float64', value)


def test_nested_errors_name_the_path():
    with pytest.raises(SchemaError, match=r'points\[0\]\.time_from_start\.sec=1\.5'):
        cdr_from_json('trajectory_msgs/msg/JointTrajectory',
                      {'points': [{'time_from_start': {'sec': 1.5}}]})
    with pytest.raises(SchemaError, match=r'points\[0\]\.positions=0\.1: must be a list'):
        cdr_from_json('trajectory_msgs/msg/JointTrajectory', {'points': [{'positions': 0.1}]})


def test_decode_round_trip_and_garbage():
    data = cdr_from_json('sensor_msgs/msg/JointState', {'name': ['a'], 'position': [math.pi]})
    msg = decode_cdr('sensor_msgs/msg/JointState', data)
    assert msg.name == ['a'] and np.allclose(msg.position, [math.pi])
    with pytest.raises(SchemaError, match='3 bytes are not a valid CDR std_msgs/msg/Float64'):
        decode_cdr('std_msgs/msg/Float64', b'\x00\x01\x00')
