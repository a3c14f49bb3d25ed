"""launch/vsa.launch.py cannot run here (no launch_ros); check what can be checked."""

import ast
from pathlib import Path

LAUNCH = Path(__file__).resolve().parents[2] / 'launch' / 'vsa.launch.py'
CONFIG = LAUNCH.parents[1] / 'config'


def _calls():
    tree = ast.parse(LAUNCH.read_text(encoding='utf-8'))
    return [n for n in ast.walk(tree) if isinstance(n, ast.Call)
            and getattr(n.func, 'id', '') == 'node']


def test_launch_starts_the_bringup_node_set_with_a_use_sim_switch():
    from vsa_ros.nodes.bringup import CONFIG_FILES
    text = LAUNCH.read_text(encoding='utf-8')
    assert "DeclareLaunchArgument('use_sim'" in text and "'namespace'" in text
    started = {c.args[0].value: [e.value for e in c.args[1].elts] for c in _calls()}
    assert {'sim_plant', 'pot_sensor', 'commander'} <= set(started)
    sim_files = {'mechanism.yaml'} | {f for node in ('sim_plant', 'pot_sensor', 'commander')
                                      for f in started[node]}
    assert sim_files == set(CONFIG_FILES['sim'])
    for files in (started['sim_plant'], started['pot_sensor'], started['commander']):
        assert all((CONFIG / f).is_file() for f in files)


HAND_LAUNCH = LAUNCH.parent / 'hand.launch.py'


def test_hand_launch_starts_the_hand_bringup_node_sets():
    from vsa_ros.nodes.hand_bringup import HAND_DRIVES, MODE_PARTS, PARTS
    text = HAND_LAUNCH.read_text(encoding='utf-8')
    for argument in ('use_sim', 'namespace', 'routing', 'drivers'):
        assert f"DeclareLaunchArgument('{argument}'" in text
    tree = ast.parse(text)
    calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call)
             and getattr(n.func, 'id', '') == 'node']
    started = {c.args[0].value: [e.value for e in c.args[1].elts] for c in calls}
    node_of = {'plant': 'hand_sim', 'commander': 'hand_commander', 'pots': 'hand_pots',
               'drivers': 'epos4_driver'}
    for mode in ('sim', 'hardware'):
        nodes = {node_of[p] for p in MODE_PARTS[mode]}
        assert nodes <= set(started), (mode, nodes)
        for part in MODE_PARTS[mode]:
            want = [PARTS[part] or HAND_DRIVES]
            assert started[node_of[part]] == want, (part, started[node_of[part]])
    for files in started.values():
        assert all((CONFIG / f).is_file() for f in files)


def test_both_launch_files_put_the_simulated_nodes_on_sim_time():
    for path in (LAUNCH, HAND_LAUNCH):
        text = path.read_text(encoding='utf-8')
        assert "DeclareLaunchArgument('use_sim_time', default_value=use_sim" in text, path
        assert "{'publish_clock': sim_time}" in text and "'use_sim_time': sim_time" in text
