"""The hand on a full ROS 2 install: ``ros2 launch vsa_ros hand.launch.py [use_sim:=true]``.

An alias of ``vsa.launch.py description:=hand`` (its arguments: use_sim, namespace, routing,
drivers, use_sim_time).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import IncludeLaunchDescription
from launch.launch_description_sources import PythonLaunchDescriptionSource

from launch import LaunchDescription


def generate_launch_description():
    launch = os.path.join(get_package_share_directory('vsa_ros'), 'launch', 'vsa.launch.py')
    return LaunchDescription([IncludeLaunchDescription(
        PythonLaunchDescriptionSource(launch), launch_arguments={'description': 'hand'}.items())])
