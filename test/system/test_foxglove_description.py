"""The Foxglove bridge over a description (vsa-bringup finger sim --foxglove, its own
process): a client sees the finger's channels, moves one joint's stiffness, and a bad
setpoint to a joint's own topic is refused with the commander's rule."""

from pathlib import Path
import signal
import subprocess
import sys
import time

from foxglove_ws import connect_when_listening, free_port
import pytest

from vsa_ros.live.schemas import cdr_from_json, decode_cdr

PREFIX = Path(sys.prefix)
NS = 'fgfinger'


def _stop(proc, client) -> None:
    """Close the client, stop the bringup: it must exit 0, without a traceback."""
    if client is not None:
        client.close()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 0, out
    assert 'Traceback' not in out, out


def _latest(client, sub, wait_s=0.3) -> float:
    deadline, value = time.monotonic() + wait_s, None
    while time.monotonic() < deadline or value is None:
        value = decode_cdr('std_msgs/msg/Float64', client.next_message(sub)[1]).data
    return value


def test_a_client_drives_one_joint_of_the_finger_and_is_refused_a_bad_setpoint():
    port = free_port()
    proc = subprocess.Popen([str(PREFIX / 'bin/vsa-bringup'), 'finger', 'sim', '--namespace',
                             NS, '--no-object', '--foxglove', '--foxglove-port', str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    client = None
    try:
        client = connect_when_listening(port)
        assert client is not None, 'the bridge never listened'
        estimate_topic = f'/{NS}/finger_dip/stiffness_estimate'
        assert client.wait_for(lambda c: estimate_topic in c.channels
                               and f'/{NS}/trajectory_desired' in c.channels
                               and f'/{NS}/clear_faults' in c.services, 30), client.channels
        assert f'/{NS}/stiffness_estimate' not in client.channels    # no single-joint names
        estimate = client.subscribe(estimate_topic)
        setpoint = client.advertise(f'/{NS}/finger_dip/stiffness_setpoint', 'cdr',
                                    'std_msgs/msg/Float64')
        time.sleep(0.2)
        client.publish(setpoint, cdr_from_json('std_msgs/msg/Float64', {'data': 0.15}))
        deadline = time.monotonic() + 15
        while _latest(client, estimate, 0.1) != pytest.approx(0.15, rel=0.05):
            assert time.monotonic() < deadline, 'the dip never reached 0.15 N*m/rad'
        client.publish(setpoint, cdr_from_json('std_msgs/msg/Float64', {'data': -1.0}))
        status = client.status_containing('stiffness_setpoint=-1.0 rejected')
        assert status is not None and status['level'] == 2, client.statuses
        time.sleep(1.0)
        assert _latest(client, estimate) == pytest.approx(0.15, rel=0.05)   # did not move
    finally:
        _stop(proc, client)


def test_the_3d_panel_gets_the_urdf_and_the_frames_of_the_finger():
    """What the layout's 3D panel subscribes to: robot_description and /tf_static (latched:
    a client that comes later still gets them) and /tf, moving with the joints."""
    from vsa_ros.description.description import description_path, load_description
    from vsa_ros.description.urdf import description_urdf
    port = free_port()
    proc = subprocess.Popen([str(PREFIX / 'bin/vsa-bringup'), 'finger', 'sim', '--namespace',
                             'fg3d', '--no-object', '--foxglove', '--foxglove-port', str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    client = None
    try:
        client = connect_when_listening(port)
        assert client is not None, 'the bridge never listened'
        topics = ('/fg3d/robot_description', '/tf_static', '/tf')
        assert client.wait_for(lambda c: all(t in c.channels for t in topics), 30), \
            client.channels
        time.sleep(1.0)                     # well after they were published
        urdf = decode_cdr('std_msgs/msg/String',
                          client.next_message(client.subscribe(topics[0]), 10)[1]).data
        assert urdf == description_urdf(load_description(description_path('finger')))
        static = decode_cdr('tf2_msgs/msg/TFMessage',
                            client.next_message(client.subscribe(topics[1]), 10)[1])
        assert {t.child_frame_id for t in static.transforms} == {'finger_base', 'finger_tip'}
        tf = client.subscribe(topics[2])
        moving = decode_cdr('tf2_msgs/msg/TFMessage', client.next_message(tf, 10)[1])
        assert {t.child_frame_id for t in moving.transforms} == \
            {'finger_mcp_link', 'finger_pip_link', 'finger_dip_link'}
    finally:
        _stop(proc, client)
