"""The interface packages built by make are the upstream ones on the wire: their type hashes
(RIHS01, over names and field types) are those of control_msgs 5.8.0 (jazzy) and tf2_msgs
0.36.4 (jazzy), computed from the upstream definitions with the same rosidl generator."""

import json
from pathlib import Path
import sys

import pytest

#: Upstream's hashes (the jazzy branches' .msg/.action, built here with rosidl 4.6.6; the
#: TFMessage one is also in public records of a running Jazzy /tf).
UPSTREAM = {
    'control_msgs/action/FollowJointTrajectory':
        'RIHS01_738ebcb7a2d7cfa42f9f1001cc99ce3a4383d1cfe508015d9be8485e4b1c66f6',
    'control_msgs/msg/JointTolerance':
        'RIHS01_c254f9cece0f3b733017b6990fd46d1326e25242d6b8844398c97d9a88e7d648',
    'control_msgs/msg/JointComponentTolerance':
        'RIHS01_739ea7566931944d33830fa10f1bf5e7a7fbdc3172bce7a7eaac642bd6e3ffa4',
    'control_msgs/msg/JointTrajectoryControllerState':
        'RIHS01_51d8dd89cc624cbe9daaeeb4d80d6de9b86168ffdc3be41fefc0953e3c26e480',
    'tf2_msgs/msg/TFMessage':
        'RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087',
}


@pytest.mark.parametrize('type_name', sorted(UPSTREAM))
def test_the_installed_type_has_upstreams_hash(type_name):
    path = Path(sys.prefix) / 'share' / f'{type_name}.json'
    hashes = {h['type_name']: h['hash_string']
              for h in json.loads(path.read_text())['type_hashes']}
    assert hashes[type_name] == UPSTREAM[type_name]


def test_the_python_bindings_import_and_carry_the_fields():
    from control_msgs.action import FollowJointTrajectory
    from control_msgs.msg import JointTrajectoryControllerState
    from tf2_msgs.msg import TFMessage
    goal = FollowJointTrajectory.Goal()
    assert {'trajectory', 'path_tolerance', 'goal_tolerance', 'goal_time_tolerance'} <= \
        set(goal.get_fields_and_field_types())
    assert FollowJointTrajectory.Result.GOAL_TOLERANCE_VIOLATED == -5
    assert 'speed_scaling_factor' in JointTrajectoryControllerState.get_fields_and_field_types()
    assert TFMessage.get_fields_and_field_types() == {
        'transforms': 'sequence<geometry_msgs/TransformStamped>'}
