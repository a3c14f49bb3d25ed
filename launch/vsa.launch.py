"""Any description on a full ROS 2 install:
``ros2 launch vsa_ros vsa.launch.py [description:=joint|finger|hand|FILE] [use_sim:=true]``.

The node set of ``vsa-bringup DESCRIPTION sim|hardware`` (which this environment uses,
having no launch_ros), from the same plan (`vsa_ros.launch_plan.launch_nodes`): the
same parts for every description: the plant (or, with use_sim:=false, the drivers of its
drive plan), the pots node and the commander, named as its `nodes` files say (the joint's
sim_plant, pot_sensor, commander; a finger's and the hand's hand_sim, hand_pots,
hand_commander).
``namespace`` ('': the description's own, /vsa for the joint) puts the topics under it;
``routing`` picks a cable routing of the description; ``plant:=mujoco`` runs the joint in
MuJoCo; ``drivers:=false`` leaves the drivers to another process (``vsa-bringup hand
hardware --only drivers --fingers index``); ``foxglove:=true`` adds the Foxglove WebSocket
bridge (127.0.0.1:8765; layouts in config/foxglove/). ``use_sim_time`` (default: use_sim)
runs every node on the /clock the simulated plant drives (msg_docs/sim.md).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from launch import LaunchDescription

ARGUMENTS = {
    'description': ('joint', 'joint, finger, hand (config/<name>.yaml) or a description file'),
    'use_sim': ('true', 'true: the simulated plant; false: the EPOS4 drives'),
    'namespace': ('', "namespace of the topics ('': the description's, vsa for the joint)"),
    'routing': ('', "cable routing of the description ('': the file's own)"),
    'plant': ('', "'' (the description's), analytic (the joint) or mujoco"),
    'drivers': ('true', 'hardware: also start the drivers of the whole description'),
    'foxglove': ('false', "true: also serve the description's topics to Foxglove"),
}


def _nodes(context):
    from vsa_ros.description.description import description_path, load_description
    from vsa_ros.launch_plan import launch_nodes

    def arg(name):
        return LaunchConfiguration(name).perform(context)
    config = os.path.join(get_package_share_directory('vsa_ros'), 'config')
    hand = load_description(description_path(arg('description')), arg('routing'))
    namespace = arg('namespace') or hand.namespace
    return [Node(package='vsa_ros', executable=n.executable, name=n.executable,
                 namespace=namespace, output='screen',
                 parameters=[os.path.join(config, f) for f in n.files] + [n.parameters])
            for n in launch_nodes(hand, arg('use_sim') == 'true',
                                  drivers=arg('drivers') == 'true', routing=arg('routing'),
                                  sim_time=arg('use_sim_time') == 'true', plant=arg('plant'),
                                  foxglove=arg('foxglove') == 'true')]


def generate_launch_description():
    return LaunchDescription([
        *(DeclareLaunchArgument(name, default_value=default, description=text)
          for name, (default, text) in ARGUMENTS.items()),
        DeclareLaunchArgument('use_sim_time', default_value=LaunchConfiguration('use_sim'),
                              description='true: every node on the /clock the plant drives'),
        OpaqueFunction(function=_nodes),
    ])
