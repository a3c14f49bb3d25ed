"""The Foxglove bridge against the simulated joint (vsa-bringup sim --foxglove, its own
process), seen through a WebSocket client that speaks the protocol itself."""

import json
import math
from pathlib import Path
import signal
import struct
import subprocess
import sys
import time

from foxglove_ws import connect_when_listening, free_port
import pytest
import rclpy
from rclpy.serialization import serialize_message
from rosbags.typesys import get_types_from_msg, get_typestore, Stores
from std_msgs.msg import Float64

from vsa_ros.live.schemas import cdr_from_json, decode_cdr

PREFIX = Path(sys.prefix)
NS = 'fgtest'


@pytest.fixture(scope='module')
def bridge(tmp_path_factory):
    port = free_port()
    proc = subprocess.Popen([str(PREFIX / 'bin/vsa-bringup'), 'sim', '--namespace', NS,
                             '--foxglove', '--foxglove-port', str(port), '--record',
                             '--bag-dir', str(tmp_path_factory.mktemp('fg_bags'))],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    client = connect_when_listening(port)
    assert client is not None, 'the bridge never listened'
    assert client.wait_for(lambda c: f'/{NS}/stiffness_estimate' in c.channels
                           and f'/{NS}/clear_faults' in c.services
                           and f'/{NS}/recorder/pause' in c.services, 20)
    yield client
    client.close()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 0, out
    assert 'Traceback' not in out and 'Failed to publish log message' not in out, out


def _float(payload: bytes) -> float:
    return decode_cdr('std_msgs/msg/Float64', payload).data


def _latest(client, sub, wait_s=0.3) -> float:
    """The newest value on a subscription after `wait_s` of messages."""
    deadline, value = time.monotonic() + wait_s, None
    while time.monotonic() < deadline or value is None:
        value = _float(client.next_message(sub)[1])
    return value


def _settled(client, sub, target: float, rel: float, timeout_s: float = 30.0) -> float:
    """The newest value once it is within `rel` of `target` and moved less than 0.5 % in
    the last 0.5 s (the wall it takes depends on the machine's load; the deadline only
    stops a value that never gets there); the newest value at the deadline otherwise."""
    deadline, last = time.monotonic() + timeout_s, None
    while True:
        value = _latest(client, sub, 0.5)
        if last is not None and value == pytest.approx(target, rel=rel) and \
                value == pytest.approx(last, rel=0.005):
            return value
        if time.monotonic() > deadline:
            return value
        last = value


def test_channels_with_ros2msg_schemas_and_capabilities(bridge):
    info = bridge.server_info
    assert {'clientPublish', 'services'} <= set(info['capabilities'])
    assert info['supportedEncodings'][0] == 'cdr'
    js = bridge.channels[f'/{NS}/joint_states']
    assert js['encoding'] == 'cdr' and js['schemaEncoding'] == 'ros2msg'
    assert js['schemaName'] == 'sensor_msgs/msg/JointState'
    assert 'float64[] position' in js['schema'] and 'MSG: std_msgs/Header' in js['schema']
    assert bridge.channels['/diagnostics']['schemaName'] == 'diagnostic_msgs/msg/DiagnosticArray'
    service = bridge.services[f'/{NS}/clear_faults']
    assert service['type'] == 'std_srvs/srv/Trigger'


def test_cdr_passes_through_unchanged(bridge):
    sub = bridge.subscribe(f'/{NS}/joint_states')
    _, payload = bridge.next_message(sub, timeout=10)
    msg = decode_cdr('sensor_msgs/msg/JointState', payload)
    assert list(msg.name) == ['lever_upper', 'lever_lower', 'finger_joint']
    bridge.unsubscribe(sub)
    # A message we publish over DDS arrives byte for byte as rclpy serialised it.
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('fg_probe', namespace=f'/{NS}', context=context)
    pub = node.create_publisher(Float64, 'sim/external_torque', 10)
    sub = bridge.subscribe(f'/{NS}/sim/external_torque')
    sent = Float64(data=0.0)
    try:
        deadline = time.monotonic() + 10
        got = None
        while got is None and time.monotonic() < deadline:
            pub.publish(sent)
            try:
                got = bridge.next_message(sub, timeout=0.3)[1]
            except Exception:       # noqa: BLE001 - queue.Empty: discovery not done yet
                pass
        assert got == bytes(serialize_message(sent))
    finally:
        bridge.unsubscribe(sub)
        node.destroy_node()
        rclpy.shutdown(context=context)


def test_client_publish_moves_the_stiffness_and_bad_ones_do_not(bridge):
    estimate = bridge.subscribe(f'/{NS}/stiffness_estimate')
    setpoint = bridge.advertise(f'/{NS}/stiffness_setpoint', 'cdr', 'std_msgs/msg/Float64')
    time.sleep(0.2)
    bridge.publish(setpoint, cdr_from_json('std_msgs/msg/Float64', {'data': 0.8}))
    deadline = time.monotonic() + 10
    while _latest(bridge, estimate, 0.1) == pytest.approx(0.3, rel=0.1):
        assert time.monotonic() < deadline
    before = _settled(bridge, estimate, 0.8, rel=0.05)
    assert before == pytest.approx(0.8, rel=0.05)
    bad = ((b'\x00\x01\x00', 'not a valid CDR std_msgs/msg/Float64'),
           (cdr_from_json('std_msgs/msg/Float64', {'data': -1.0}),
            'stiffness_setpoint=-1.0 rejected'),
           (b'\x00\x01\x00\x00' + struct.pack('<d', math.nan), 'stiffness_setpoint=nan'))
    for payload, reason in bad:
        bridge.publish(setpoint, payload)
        status = bridge.status_containing(reason)
        assert status is not None and status['level'] == 2, (reason, bridge.statuses)
    # JSON, as a simple client sends it: same rule.
    as_json = bridge.advertise(f'/{NS}/stiffness_setpoint', 'json', 'std_msgs/Float64')
    time.sleep(0.2)
    bridge.publish(as_json, json.dumps({'data': 'stiff'}).encode())
    assert bridge.status_containing("data='stiff': must be a number") is not None
    time.sleep(1.0)
    assert _latest(bridge, estimate) == pytest.approx(before, rel=0.02)   # did not move
    # A topic clients may not write to is refused at advertise time.
    bridge.advertise(f'/{NS}/motor_commands', 'cdr', 'sensor_msgs/msg/JointState')
    assert bridge.status_containing(f"publish to '/{NS}/motor_commands' refused") is not None
    bridge.unsubscribe(estimate)


def test_a_rejected_trajectory_comes_back_with_the_commanders_reason(bridge):
    channel = bridge.advertise(f'/{NS}/joint_trajectory', 'json',
                               'trajectory_msgs/msg/JointTrajectory')
    time.sleep(0.2)
    bridge.publish(channel, json.dumps({'joint_names': ['elbow'], 'points': [
        {'positions': [0.1], 'time_from_start': {'sec': 1}}]}).encode())
    status = bridge.status_containing("['elbow'] unknown")
    assert status is not None and status['level'] == 1, bridge.statuses


def test_services_through_the_bridge(bridge):
    kind, body = bridge.call_service(f'/{NS}/clear_faults', b'', call_id=7)
    assert kind == 'ok', body
    # Decoded with the response schema the bridge advertised, and nothing else.
    advertised = bridge.services[f'/{NS}/clear_faults']['response']
    store = get_typestore(Stores.EMPTY)
    types = get_types_from_msg(advertised['schema'], advertised['schemaName'])
    store.register(types)
    response = store.deserialize_cdr(body, next(iter(types)))
    assert response.success is False and response.message == 'no fault (running)'
    # The services speak CDR, as they advertise; JSON is refused by the server.
    kind, body = bridge.call_service(f'/{NS}/clear_faults', b'{}', encoding='json', call_id=8)
    assert kind == 'failure' and 'encoding' in body.lower()
    # SetBool through the bridge: the recorder pauses and resumes; garbage is refused.
    pause = f'/{NS}/recorder/pause'
    for call_id, data, expected in ((9, True, 'paused'), (10, False, 'recording')):
        kind, body = bridge.call_service(pause, cdr_from_json('std_msgs/msg/Bool',
                                                              {'data': data}), call_id=call_id)
        assert kind == 'ok', body
        assert expected.encode() in body
    kind, body = bridge.call_service(pause, b'\x00', call_id=11)
    assert kind == 'failure' and 'not a CDR SetBool request' in body, body
