"""launch/vsa.launch.py cannot run here (no launch_ros): check its text, and the plan it
starts its nodes from (`bringup_plan.launch_nodes`, which vsa-bringup's node sets match)."""

from pathlib import Path

import pytest

from vsa_ros.description.description import description_path, load_description
from vsa_ros.launch_plan import launch_nodes, MODE_PARTS, NODES, PARTS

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


@pytest.mark.parametrize('mode', ['sim', 'hardware'])
def test_the_joint_starts_the_bringup_node_set_with_its_files(mode):
    from vsa_ros.nodes.bringup import CONFIG_FILES
    nodes = _plan('joint', mode == 'sim')
    drives = {'sim': 'sim_plant', 'hardware': 'epos4_driver'}[mode]
    # (robot_state_publisher: the URDF and /tf, wherever the commander runs)
    assert set(nodes) == {drives, 'pot_sensor', 'commander', 'robot_state_publisher'}
    assert {f for n in nodes.values() for f in n.files} == set(CONFIG_FILES[mode])
    assert all('hand_file' not in n.parameters for n in nodes.values())


@pytest.mark.parametrize('name', ['finger', 'hand'])
@pytest.mark.parametrize('mode', ['sim', 'hardware'])
def test_a_description_starts_the_parts_of_its_mode_on_its_own_file(name, mode):
    hand = load_description(description_path(name))
    nodes = _plan(name, mode == 'sim', routing='through_axis')
    assert set(nodes) == {NODES['mujoco'][p] for p in MODE_PARTS[mode]} | \
        {'robot_state_publisher'}
    assert nodes['robot_state_publisher'].parameters['hand_file'] == str(hand.source)
    for part in MODE_PARTS[mode]:
        node = nodes[NODES['mujoco'][part]]
        assert node.files == ((PARTS[part],) if PARTS[part] else (hand.drives,))
        if part != 'drivers':
            assert node.parameters['hand_file'] == str(hand.source)
            assert node.parameters['routing'] == 'through_axis'
    assert all((CONFIG / f).is_file() for n in nodes.values() for f in n.files)


def test_drivers_off_and_the_joint_in_mujoco():
    assert 'epos4_driver' not in _plan('hand', False, drivers=False)
    nodes = _plan('joint', plant='mujoco')
    assert set(nodes) == {'hand_sim', 'hand_commander', 'robot_state_publisher'}
    assert nodes['hand_commander'].parameters['hand_file'].endswith('joint.yaml')


@pytest.mark.parametrize('sim_time', [True, False])
def test_the_simulated_nodes_follow_the_plants_clock(sim_time):
    for name in ('joint', 'hand'):
        nodes = _plan(name, sim_time=sim_time)
        plant = nodes['sim_plant' if name == 'joint' else 'hand_sim']
        assert plant.parameters['publish_clock'] is sim_time
        assert all(n.parameters['use_sim_time'] is sim_time for n in nodes.values())


def test_the_bridge_serves_the_descriptions_topics():
    assert _plan('joint', foxglove=True)['foxglove_bridge'].parameters == {
        'use_sim_time': False}                  # the joint: foxglove_bridge.yaml's topics
    bridge = _plan('hand', foxglove=True)['foxglove_bridge']
    assert 'index_pip/stiffness_estimate' in bridge.parameters['topics']
    assert 'index_pip/stiffness_setpoint' in bridge.parameters['publish_topics']
    assert bridge.files == ('foxglove_bridge.yaml',)


def test_the_hand_launch_file_is_an_alias_of_the_description_launch():
    text = HAND_LAUNCH.read_text(encoding='utf-8')
    assert "'vsa.launch.py'" in text and "{'description': 'hand'}" in text
