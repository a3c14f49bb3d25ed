"""The recorder's parameters and the single joint's topics it records by default."""

from __future__ import annotations

from vsa_ros.params import float_spec as _f
from vsa_ros.params import ParamSpec

__all__ = ['JOINT_TOPICS', 'RECORDER_PARAMS']


#: The joint's topics, relative to its namespace (what `vsa-bringup --record` records).
JOINT_TOPICS = ['stiffness_setpoint', 'position_setpoint', 'motor_commands', 'motor_states',
                'joint_states', 'stiffness_estimate', 'torque_estimate', 'torque_estimate_band',
                'pot_raw/lever_upper',
                'pot_raw/lever_lower', 'pot_raw/finger_joint', 'sim/external_torque',
                'sim/ground_truth', 'sim/stiffness', 'joint_trajectory', 'trajectory_desired',
                'trajectory_status', 'sim/excitation', '/diagnostics']

RECORDER_PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec('topics', list(JOINT_TOPICS), 'topics to record (relative names: in the namespace)'),
    ParamSpec('output_dir', 'bags', 'directory the bag directories are created in'),
    ParamSpec('storage', 'mcap', 'rosbag2 storage', choices=('mcap', 'sqlite3')),
    ParamSpec('experiment', 'run', 'experiment name, part of the bag name'),
    ParamSpec('metadata', [''], 'key=value pairs stored in the bag metadata (custom_data)'),
    _f('discovery_period_s', 0.5, 'how often to look for topics not seen yet', 's', 0.05, 60.0),
)
