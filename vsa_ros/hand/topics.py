"""The hand's topics, relative to its namespace (msg_docs/hand.md): what the recorder
records and the bringup lists."""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ['hand_topics', 'JOINT_TOPICS_PER_JOINT', 'HAND_WIDE_TOPICS']

#: Under <namespace>/<joint>/.
JOINT_TOPICS_PER_JOINT = ('stiffness_setpoint', 'position_setpoint', 'stiffness_estimate',
                          'torque_estimate')
#: Under <namespace>/ (and /diagnostics).
HAND_WIDE_TOPICS = ('joint_trajectory', 'trajectory_desired', 'trajectory_status',
                    'motor_commands', 'motor_states', 'joint_states',
                    'stiffness_matrix', 'sim/ground_truth', 'sim/contact_forces',
                    'sim/object_pose', 'sim/stiffness', 'sim/joint_torque', 'sim/object_force',
                    '/diagnostics')


def hand_topics(joint_names: Sequence[str], pot_channels: Sequence[str] = ()) -> list[str]:
    """Every topic of a hand with these joints and pots (relative names; the pots' raw
    volts are pot_raw/<channel>)."""
    return [f'{j}/{t}' for j in joint_names for t in JOINT_TOPICS_PER_JOINT] + \
        list(HAND_WIDE_TOPICS) + [f'pot_raw/{ch}' for ch in pot_channels]
