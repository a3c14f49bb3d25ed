"""What clients may publish: topics, encodings, schemas, and the commander's rules."""

import json
import struct

import pytest

from vsa_ros.control.setpoints import SETPOINT_RULES
from vsa_ros.live.client_publish import ClientPublishGate, ClientPublishRejected, normalize_type
from vsa_ros.live.schemas import cdr_from_json

FLOAT = 'std_msgs/msg/Float64'
TRAJ = 'trajectory_msgs/msg/JointTrajectory'


@pytest.fixture
def gate():
    return ClientPublishGate(
        {'/vsa/stiffness_setpoint': FLOAT, '/vsa/position_setpoint': FLOAT,
         '/vsa/joint_trajectory': TRAJ},
        {f'/vsa/{t}': (lambda m, r=r: r(m.data)) for t, r in SETPOINT_RULES.items()})


def _float(value):
    return b'\x00\x01\x00\x00' + struct.pack('<d', value)


def test_a_valid_setpoint_goes_on_unchanged(gate):
    gate.advertise(1, 5, '/vsa/stiffness_setpoint', 'cdr', 'std_msgs/msg/Float64')
    assert gate.accept(1, 5, _float(0.4)) == ('/vsa/stiffness_setpoint', _float(0.4))
    gate.advertise(1, 6, '/vsa/position_setpoint', 'json', 'std_msgs/Float64')
    assert gate.accept(1, 6, b'{"data": -0.2}') == ('/vsa/position_setpoint', _float(-0.2))


@pytest.mark.parametrize('topic,encoding,schema,match', [
    ('/vsa/motor_commands', 'cdr', 'sensor_msgs/msg/JointState', 'may publish only to'),
    ('/vsa/stiffness_setpoint', 'protobuf', FLOAT, "encoding 'protobuf' not supported"),
    ('/vsa/stiffness_setpoint', 'cdr', 'std_msgs/msg/Int32', 'the topic is std_msgs/msg/Float64'),
])
def test_advertisements_refused_with_the_reason(gate, topic, encoding, schema, match):
    with pytest.raises(ClientPublishRejected, match=match):
        gate.advertise(1, 1, topic, encoding, schema)


@pytest.mark.parametrize('payload,match', [
    (_float(-1.0), r'stiffness_setpoint=-1\.0 rejected: must be a finite number > 0'),
    (_float(float('nan')), 'stiffness_setpoint=nan rejected'),
    (_float(float('inf')), 'stiffness_setpoint=inf rejected'),
    (b'\x00\x01', 'not a valid CDR'),
])
def test_bad_setpoints_are_not_forwarded(gate, payload, match):
    gate.advertise(2, 1, '/vsa/stiffness_setpoint', 'cdr', FLOAT)
    with pytest.raises(ClientPublishRejected, match=match) as info:
        gate.accept(2, 1, payload)
    assert str(info.value).startswith('/vsa/stiffness_setpoint: ')
    assert str(info.value).endswith('not forwarded')


def test_json_problems_and_unknown_channels(gate):
    gate.advertise(3, 1, '/vsa/position_setpoint', 'json', FLOAT)
    with pytest.raises(ClientPublishRejected, match='position_setpoint=nan rejected'):
        gate.accept(3, 1, b'{"data": NaN}')
    with pytest.raises(ClientPublishRejected, match='not a JSON object'):
        gate.accept(3, 1, b'{data: 1')
    with pytest.raises(ClientPublishRejected, match='client 3 channel 2: not advertised'):
        gate.accept(3, 2, _float(0.1))
    gate.unadvertise(3, 1)
    with pytest.raises(ClientPublishRejected, match='not advertised'):
        gate.accept(3, 1, b'{"data": 0.1}')


def test_trajectories_are_decoded_and_left_to_the_commander(gate):
    gate.advertise(4, 1, '/vsa/joint_trajectory', 'json', TRAJ)
    body = {'joint_names': ['elbow'], 'points': [{'positions': [0.1],
                                                  'time_from_start': {'sec': 1}}]}
    topic, cdr = gate.accept(4, 1, json.dumps(body).encode())
    assert topic == '/vsa/joint_trajectory' and cdr == cdr_from_json(TRAJ, body)
    with pytest.raises(ClientPublishRejected, match='no such field'):
        gate.accept(4, 1, b'{"joints": []}')


def test_type_names_in_either_form():
    assert normalize_type('std_msgs/Float64') == 'std_msgs/msg/Float64'
    assert normalize_type(' std_msgs/msg/Float64') == 'std_msgs/msg/Float64'
