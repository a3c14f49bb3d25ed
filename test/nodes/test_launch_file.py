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
