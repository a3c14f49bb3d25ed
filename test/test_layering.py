"""The pure core must not import ROS: only vsa_ros/nodes may (the nodes, and the clients
through which the command-line programs of vsa_ros/cli talk to them)."""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / 'vsa_ros'
ROS_MODULES = ('rclpy', 'std_msgs', 'sensor_msgs', 'std_srvs', 'diagnostic_msgs',
               'rosgraph_msgs', 'rcl_interfaces', 'builtin_interfaces', 'geometry_msgs',
               'trajectory_msgs')


def _imports(path: Path):
    tree = ast.parse(path.read_text(encoding='utf-8'))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            yield node.module


def test_no_ros_imports_outside_nodes():
    leaks = []
    for path in PACKAGE.rglob('*.py'):
        if 'nodes' in path.relative_to(PACKAGE).parts:
            continue
        for name in _imports(path):
            if name.split('.')[0] in ROS_MODULES:
                leaks.append(f'{path.relative_to(PACKAGE)} imports {name}')
    assert not leaks, leaks


def test_the_check_would_see_a_leak(tmp_path):
    bad = tmp_path / 'bad.py'
    bad.write_text('from rclpy.node import Node\n')
    assert 'rclpy.node' in list(_imports(bad))
