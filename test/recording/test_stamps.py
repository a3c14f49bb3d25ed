"""Header stamps read from serialized messages, as the recorder sees them."""

from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from vsa_ros.recording.stamps import has_header, header_stamp_ns


def test_the_stamp_of_a_serialized_joint_state():
    msg = JointState(name=['finger_joint'], position=[0.1])
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 345_000_000
    assert header_stamp_ns(serialize_message(msg)) == 12_345_000_000
    big_endian = b'\x00\x00\x00\x00' + (12).to_bytes(4, 'big') + (5).to_bytes(4, 'big')
    assert header_stamp_ns(big_endian) == 12_000_000_005


def test_which_types_have_a_header():
    assert has_header('sensor_msgs/msg/JointState')
    assert not has_header('std_msgs/msg/String') and not has_header('no_such/msg/Type')
    assert len(serialize_message(String(data=''))) < 12      # why the check matters
