"""One joint on a full ROS 2 install: ``ros2 launch vsa_ros vsa.launch.py [use_sim:=true]``.

The same node set as ``vsa-bringup`` (which this environment uses, having no launch_ros):
use_sim:=true starts sim_plant in place of the drives; commander and pot_sensor are the
same either way. ``namespace`` puts the joint's topics under /<namespace>; foxglove:=true
adds the Foxglove WebSocket bridge (127.0.0.1:8765). ``use_sim_time`` (default: use_sim)
runs every node on the /clock the simulated plant drives (msg_docs/sim.md).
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
    sim_time = LaunchConfiguration('use_sim_time')

    def node(executable, files, extra=(), **kwargs):
        return Node(package='vsa_ros', executable=executable, name=executable,
                    namespace=namespace, output='screen',
                    parameters=[mechanism] + [os.path.join(config, f) for f in files]
                    + [{'use_sim_time': sim_time}] + list(extra), **kwargs)

    return LaunchDescription([
        DeclareLaunchArgument('use_sim', default_value='true',
                              description='true: simulated plant; false: EPOS4 hardware'),
        DeclareLaunchArgument('namespace', default_value='vsa',
                              description='namespace of this joint'),
        DeclareLaunchArgument('foxglove', default_value='false',
                              description='true: also serve the joint to Foxglove'),
        DeclareLaunchArgument('use_sim_time', default_value=use_sim,
                              description='true: every node on the /clock the plant drives'),
        node('sim_plant', ['sim.yaml'], [{'publish_clock': sim_time}],
             condition=IfCondition(use_sim)),
        node('epos4_driver', ['hardware.yaml'], condition=UnlessCondition(use_sim)),
        node('pot_sensor', ['pot_sensor.yaml']),
        node('commander', ['commander.yaml']),
        node('foxglove_bridge', ['foxglove_bridge.yaml'],
             condition=IfCondition(LaunchConfiguration('foxglove'))),
    ])
