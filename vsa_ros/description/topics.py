"""The hand's topics, relative to its namespace (msg_docs/hand.md): what the recorder
records and the bringup lists."""

from __future__ import annotations

from vsa_ros.description.description import Description

__all__ = ['description_topics', 'client_publish_topics', 'JOINT_TOPICS_PER_JOINT',
           'HAND_WIDE_TOPICS']

#: Under <namespace>/<joint>/ (the single joint's: the namespace's own).
JOINT_TOPICS_PER_JOINT = ('stiffness_setpoint', 'position_setpoint', 'stiffness_estimate',
                          'torque_estimate', 'torque_estimate_band', 'sim/stiffness',
                          'sim/external_torque')
#: Under <namespace>/ (and /diagnostics).
HAND_WIDE_TOPICS = ('joint_trajectory', 'trajectory_desired', 'trajectory_status',
                    'motor_commands', 'motor_states', 'joint_states',
                    'stiffness_matrix', 'sim/ground_truth', 'sim/contact_forces',
                    'sim/object_pose', 'sim/stiffness_matrix', 'sim/joint_torque',
                    'sim/object_force', 'sim/excitation', '/diagnostics')


def description_topics(description: Description) -> list[str]:
    """Every topic of a description's nodes (relative names; its joints' own topics where
    its `names.topics` puts them, the pots' raw volts on pot_raw/<channel>)."""
    return [description.joint_topic(j, t) for j in description.joint_names
            for t in JOINT_TOPICS_PER_JOINT] + list(HAND_WIDE_TOPICS) + \
        [f'pot_raw/{ch}' for ch in description.pot_channels]


def client_publish_topics(description: Description) -> list[str]:
    """What a Foxglove client may publish to: each joint's setpoints, joint_trajectory."""
    return [description.joint_topic(j, t) for j in description.joint_names
            for t in ('stiffness_setpoint', 'position_setpoint')] + ['joint_trajectory']
