"""The hand on a full ROS 2 install: ``ros2 launch vsa_ros hand.launch.py [use_sim:=true]``.

The node set of ``vsa-bringup hand sim|hardware`` (which this environment uses, having no
launch_ros): use_sim:=true starts hand_sim (MuJoCo) in place of the drives and the pots'
front end; use_sim:=false starts one epos4_driver for all 18 drives on the 9 buses of
config/presets/hand_drives.yaml (the pots on their analog inputs) and hand_pots.
hand_commander is the same either way. ``namespace`` puts the hand's topics under
/<namespace>; ``routing`` picks a cable routing of config/hand.yaml (serial, through_axis).
To run each finger's drivers in a process (or on a machine) of its own, use
``vsa-bringup hand hardware --only drivers --fingers index`` there and launch with
drivers:=false here. ``use_sim_time`` (default: use_sim) runs every node on the /clock
hand_sim drives (msg_docs/sim.md).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node


def generate_launch_description():
    config = os.path.join(get_package_share_directory('vsa_ros'), 'config')
    namespace = LaunchConfiguration('namespace')
    use_sim = LaunchConfiguration('use_sim')
    sim_time = LaunchConfiguration('use_sim_time')
    routing = {'routing': LaunchConfiguration('routing'), 'use_sim_time': sim_time}
    hardware = PythonExpression(["'", use_sim, "' != 'true'"])
    drivers = PythonExpression(["'", use_sim, "' != 'true' and '",
                                LaunchConfiguration('drivers'), "' == 'true'"])

    def node(executable, files, extra=(), **kwargs):
        return Node(package='vsa_ros', executable=executable, name=executable,
                    namespace=namespace, output='screen',
                    parameters=[os.path.join(config, f) for f in files] + list(extra),
                    **kwargs)

    return LaunchDescription([
        DeclareLaunchArgument('use_sim', default_value='true',
                              description='true: the MuJoCo hand; false: EPOS4 hardware'),
        DeclareLaunchArgument('namespace', default_value='hand',
                              description='namespace of the hand'),
        DeclareLaunchArgument('routing', default_value='',
                              description="cable routing of hand.yaml ('': the file's own)"),
        DeclareLaunchArgument('drivers', default_value='true',
                              description='hardware: also start the drivers of all fingers'),
        DeclareLaunchArgument('use_sim_time', default_value=use_sim,
                              description='true: every node on the /clock hand_sim drives'),
        node('hand_sim', ['hand_sim.yaml'], [routing, {'publish_clock': sim_time}],
             condition=IfCondition(use_sim)),
        node('epos4_driver', ['presets/hand_drives.yaml'], condition=IfCondition(drivers)),
        node('hand_pots', ['hand_pots.yaml'], [routing], condition=IfCondition(hardware)),
        node('hand_commander', ['hand_commander.yaml'], [routing]),
    ])
