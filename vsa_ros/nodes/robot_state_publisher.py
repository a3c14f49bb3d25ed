"""robot_state_publisher: the description's URDF on `robot_description`, its frames on /tf.

What ROS 2's robot_state_publisher does, for a vsa_ros description (the single joint by
default; `hand_file` names another) without a URDF file to write by hand: the URDF
(`vsa_ros.description.urdf`, generated from the same description as the MJCF) as the read-only
parameter `robot_description` and on the topic `robot_description` (std_msgs/String,
transient local: a late subscriber gets it); the fixed frames (each finger's base and tip)
once on /tf_static (transient local); and on /tf, for every `joint_states` message, the
transforms of the joints it names (the pots' measured angles; lever channels and names
the tree does not have are passed over), stamped with the message's stamp, at most
`publish_frequency_hz` per second (while anyone subscribes to /tf). A joint state with a
non-finite angle is not published (its frame keeps the last good one), said once per joint.
"""

from __future__ import annotations

import math

from geometry_msgs.msg import TransformStamped
import numpy as np
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage

from vsa_ros.description.params import description_of_values, DESCRIPTION_PARAMS
from vsa_ros.description.urdf import description_urdf, joint_transforms, kinematic_tree
from vsa_ros.nodes._ros import declare_parameters, subscription
from vsa_ros.params import float_spec, ParamSpec

__all__ = ['RobotStatePublisherNode']

STATE_PUBLISHER_PARAMS: tuple[ParamSpec, ...] = DESCRIPTION_PARAMS + (
    float_spec('publish_frequency_hz', 100.0, 'most /tf messages per second (one per '
               'joint_states message up to this)', 'Hz', 1.0, 1000.0),
    ParamSpec('frame_prefix', '', 'put before every frame id (several robots on one /tf)'),
)
_LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL,
                      reliability=ReliabilityPolicy.RELIABLE)
#: /tf: as tf2_ros' TransformBroadcaster (reliable, volatile, depth 100).
_TF_DEPTH = 100


class RobotStatePublisherNode(Node):
    def __init__(self, **kwargs) -> None:
        super().__init__('robot_state_publisher', **kwargs)
        v = declare_parameters(self, STATE_PUBLISHER_PARAMS)
        description = description_of_values(v, 'joint.yaml')
        urdf = description_urdf(description)
        self.declare_parameter('robot_description', urdf, ParameterDescriptor(
            description='the URDF generated from the description (read-only)',
            read_only=True))
        prefix = str(v['frame_prefix'])
        tree = kinematic_tree(description)
        self._moving = [j for j in tree if j.revolute]
        self._index = {j.name: i for i, j in enumerate(self._moving)}
        self._parents = [prefix + j.parent for j in self._moving]
        self._children = [prefix + j.child for j in self._moving]
        self._min_period_ns = int(1e9 / float(v['publish_frequency_hz']))
        self._last_ns = -self._min_period_ns
        self._warned: set[str] = set()
        self.create_publisher(String, 'robot_description', _LATCHED).publish(String(data=urdf))
        self._tf = self.create_publisher(TFMessage, '/tf', _TF_DEPTH)
        self._static = self.create_publisher(TFMessage, '/tf_static', _LATCHED)
        fixed = [j for j in tree if not j.revolute]
        self._static.publish(self._message(
            self.get_clock().now().to_msg(), [prefix + j.parent for j in fixed],
            [prefix + j.child for j in fixed], *joint_transforms(fixed, np.zeros(len(fixed)))))
        subscription(self, JointState, 'joint_states', self._on_joint_states)
        self.get_logger().info(
            f'{len(self._moving)} joints, {len(fixed)} fixed frames of '
            f'{description.source or "the description"}: robot_description, /tf_static, '
            '/tf from joint_states')

    @staticmethod
    def _message(stamp, parents: list[str], children: list[str], xyz: np.ndarray,
                 quat: np.ndarray) -> TFMessage:
        message = TFMessage()
        for parent, child, t, r in zip(parents, children, xyz.tolist(), quat.tolist(),
                                       strict=True):
            tf = TransformStamped()
            tf.header.stamp, tf.header.frame_id, tf.child_frame_id = stamp, parent, child
            tr, rot = tf.transform.translation, tf.transform.rotation
            tr.x, tr.y, tr.z = t
            rot.x, rot.y, rot.z, rot.w = r
            message.transforms.append(tf)
        return message

    def _on_joint_states(self, msg: JointState) -> None:
        stamp_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        if len(msg.name) != len(msg.position) or \
                stamp_ns - self._last_ns < self._min_period_ns and stamp_ns >= self._last_ns:
            return
        if self._tf.get_subscription_count() == 0:     # nobody listens: the next one will do
            return
        rows, angles = [], []
        for name, angle in zip(msg.name, msg.position, strict=True):
            i = self._index.get(name)
            if i is None:
                continue
            if not math.isfinite(angle):
                if name not in self._warned:
                    self._warned.add(name)
                    self.get_logger().warning(f'joint_states {name} position={angle!r}: its '
                                              'frame keeps its last good angle')
                continue
            rows.append(i)
            angles.append(angle)
        if not rows:
            return
        self._last_ns = stamp_ns
        joints = [self._moving[i] for i in rows]
        self._tf.publish(self._message(msg.header.stamp, [self._parents[i] for i in rows],
                                       [self._children[i] for i in rows],
                                       *joint_transforms(joints, np.array(angles))))
