"""The Foxglove bridge's parameters."""

from __future__ import annotations

from vsa_ros.params import float_spec as _f
from vsa_ros.params import ParamSpec
from vsa_ros.recording.params import JOINT_TOPICS

__all__ = ['FOXGLOVE_BRIDGE_PARAMS', 'MOTION_TOPICS']

#: The robot_state_publisher's topics, for the 3D panel (served, not recorded).
MOTION_TOPICS = ['robot_description', '/tf', '/tf_static']


FOXGLOVE_BRIDGE_PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec('host', '127.0.0.1', 'interface the Foxglove WebSocket server binds; anything '
              'but loopback exposes the joint to the network (a warning is logged)'),
    ParamSpec('port', 8765, 'WebSocket port (0: any free port, logged)', '', 0, 65535),
    ParamSpec('topics', list(JOINT_TOPICS) + MOTION_TOPICS, 'topics served to clients '
              '(relative names: in the namespace)'),
    ParamSpec('publish_topics', ['stiffness_setpoint', 'position_setpoint', 'joint_trajectory'],
              'topics clients may publish to (checked as the commander checks them)'),
    ParamSpec('services', ['clear_faults', 'drives/enable', 'drives/disable',
                           'drives/clear_faults', 'drives/quick_stop', 'recorder/pause',
                           'recorder/split'],
              'services clients may call, once a node offers them (relative names)'),
    _f('discovery_period_s', 0.5, 'how often to look for topics and services not seen yet',
       's', 0.05, 60.0),
    _f('service_timeout_s', 5.0, 'how long a client service call may wait for the node', 's',
       0.1, 120.0),
)
