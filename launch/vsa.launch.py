"""One joint on a full ROS 2 install: ``ros2 launch vsa_ros vsa.launch.py [use_sim:=true]``.

The same node set as ``vsa-bringup`` (which this environment uses, having no launch_ros):
use_sim:=true starts sim_plant in place of the drives; commander and pot_sensor are the
same either way. ``namespace`` puts the joint's topics under /<namespace>; foxglove:=true
adds the Foxglove WebSocket bridge (127.0.0.1:8765).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition, UnlessCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    config = os.path.join(get_package_share_directory('vsa_ros'), 'config')
    namespace = LaunchConfiguration('namespace')
    use_sim = LaunchConfiguration('use_sim')
    mechanism = os.path.join(config, 'mechanism.yaml')

    def node(executable, files, **kwargs):
        return Node(package='vsa_ros', executable=executable, name=executable,
                    namespace=namespace, output='screen',
                    parameters=[mechanism] + [os.path.join(config, f) for f in files], **kwargs)

    return LaunchDescription([
        DeclareLaunchArgument('use_sim', default_value='true',
                              description='true: simulated plant; false: EPOS4 hardware'),
        DeclareLaunchArgument('namespace', default_value='vsa',
                              description='namespace of this joint'),
        DeclareLaunchArgument('foxglove', default_value='false',
                              description='true: also serve the joint to Foxglove'),
        node('sim_plant', ['sim.yaml'], condition=IfCondition(use_sim)),
        node('epos4_driver', ['hardware.yaml'], condition=UnlessCondition(use_sim)),
        node('pot_sensor', ['pot_sensor.yaml']),
        node('commander', ['commander.yaml']),
        node('foxglove_bridge', ['foxglove_bridge.yaml'],
             condition=IfCondition(LaunchConfiguration('foxglove'))),
    ])
