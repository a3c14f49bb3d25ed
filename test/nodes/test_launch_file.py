"""launch/vsa.launch.py cannot run here (no launch_ros): check its text, and the plan it
starts its nodes from (`launch_plan.launch_nodes`, which vsa-bringup's node sets match):
one node set for every description, the nodes its `nodes` names."""

from pathlib import Path

import pytest

from vsa_ros.description.description import description_path, load_description
from vsa_ros.launch_plan import launch_nodes, MODE_PARTS
from vsa_ros.params import node_name

LAUNCH = Path(__file__).resolve().parents[2] / 'launch' / 'vsa.launch.py'
HAND_LAUNCH = LAUNCH.parent / 'hand.launch.py'
CONFIG = LAUNCH.parents[1] / 'config'


def _plan(name, use_sim=True, **kwargs):
    hand = load_description(description_path(name))
    return {n.executable: n for n in launch_nodes(hand, use_sim, **kwargs)}


def test_the_launch_file_takes_a_description_and_starts_the_plan_of_it():
    text = LAUNCH.read_text(encoding='utf-8')
    for argument in ('description', 'use_sim', 'namespace', 'routing', 'plant', 'drivers',
                     'foxglove'):
        assert f"'{argument}': (" in text, argument
    assert "DeclareLaunchArgument('use_sim_time', default_value=LaunchConfiguration('use_sim')" \
        in text
    assert 'launch_nodes(hand, ' in text and 'OpaqueFunction(function=_nodes)' in text


#: The single joint's nodes and parameter files per mode (DESIGN §4).
JOINT_FILES = {'sim': {'sim_plant': ('mechanism.yaml', 'sim.yaml')},
               'hardware': {'epos4_driver': ('hardware.yaml',)}}


@pytest.mark.parametrize('mode', ['sim', 'hardware'])
def test_the_joint_starts_the_bringup_node_set_with_its_files(mode):
    nodes = _plan('joint', mode == 'sim')
    drives = {'sim': 'sim_plant', 'hardware': 'epos4_driver'}[mode]
    # (robot_state_publisher: the URDF and /tf, wherever the commander runs)
    assert set(nodes) == {drives, 'pot_sensor', 'commander', 'robot_state_publisher'}
    assert {n: nodes[n].files for n in nodes} == {
        **JOINT_FILES[mode], 'pot_sensor': ('pot_sensor.yaml',),
        'commander': ('mechanism.yaml', 'commander.yaml'),
        'robot_state_publisher': ('robot_state_publisher.yaml',)}
    joint = str(load_description(description_path('joint')).source)
    assert all(n.parameters['hand_file'] == joint for n in nodes.values()
               if n.executable != 'epos4_driver')


@pytest.mark.parametrize('name', ['finger', 'hand'])
@pytest.mark.parametrize('mode', ['sim', 'hardware'])
def test_a_description_starts_the_parts_of_its_mode_on_its_own_file(name, mode):
    hand = load_description(description_path(name))
    nodes = _plan(name, mode == 'sim', routing='through_axis')
    names = {'plant': 'hand_sim', 'pots': 'hand_pots', 'commander': 'hand_commander',
             'drivers': 'epos4_driver'}
    assert set(nodes) == {names[p] for p in MODE_PARTS[mode]} | {'robot_state_publisher'}
    assert nodes['robot_state_publisher'].parameters['hand_file'] == str(hand.source)
    for part in MODE_PARTS[mode]:
        node = nodes[names[part]]
        assert node.files == ((f'{names[part]}.yaml',) if part != 'drivers' else
                              (hand.drives,))
        assert node_name(node.files[-1]) == names[part] or part == 'drivers'
        if part != 'drivers':
            assert node.parameters['hand_file'] == str(hand.source)
            assert node.parameters['routing'] == 'through_axis'
    assert all((CONFIG / f).is_file() for n in nodes.values() for f in n.files)


def test_drivers_off_and_the_joint_in_mujoco():
    assert 'epos4_driver' not in _plan('hand', False, drivers=False)
    nodes = _plan('joint', plant='mujoco')        # the same nodes, the plant told
    assert set(nodes) == {'sim_plant', 'pot_sensor', 'commander', 'robot_state_publisher'}
    assert nodes['sim_plant'].parameters['plant'] == 'mujoco'
    assert nodes['commander'].parameters['hand_file'].endswith('joint.yaml')


@pytest.mark.parametrize('sim_time', [True, False])
def test_the_simulated_nodes_follow_the_plants_clock(sim_time):
    for name in ('joint', 'hand'):
        nodes = _plan(name, sim_time=sim_time)
        plant = nodes['sim_plant' if name == 'joint' else 'hand_sim']
        assert plant.parameters['publish_clock'] is sim_time
        assert all(n.parameters['use_sim_time'] is sim_time for n in nodes.values())


def test_the_bridge_serves_the_descriptions_topics():
    joint = _plan('joint', foxglove=True)['foxglove_bridge'].parameters
    assert {'stiffness_setpoint', 'torque_estimate', 'sim/stiffness'} <= set(joint['topics'])
    bridge = _plan('hand', foxglove=True)['foxglove_bridge']
    assert 'index_pip/stiffness_estimate' in bridge.parameters['topics']
    assert 'index_pip/stiffness_setpoint' in bridge.parameters['publish_topics']
    assert bridge.files == ('foxglove_bridge.yaml',)


def test_the_hand_launch_file_is_an_alias_of_the_description_launch():
    text = HAND_LAUNCH.read_text(encoding='utf-8')
    assert "'vsa.launch.py'" in text and "{'description': 'hand'}" in text
