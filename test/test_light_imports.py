"""What a client loads: the programs that talk to a running stack (vsa-ctl and its joint
and hand clients) start without scipy, the planner or rosbags, which cost a client a
second of CPU each time it starts; the package exports are still all there."""

import importlib
import subprocess
import sys

import pytest

HEAVY = ('scipy', 'rosbags', 'vsa_ros.control.commander', 'vsa_ros.model.antagonistic')


@pytest.mark.parametrize('module', ['vsa_ros.nodes.joint_client', 'vsa_ros.nodes.hand_client',
                                    'vsa_ros.description.description', 'vsa_ros.cli.ctl'])
def test_a_client_module_loads_nothing_heavy(module):
    run = subprocess.run([sys.executable, '-c', f'import sys, {module}; print(sorted('
                          f'{{m for m in sys.modules if m.split(".")[0] in ("scipy", "rosbags")'
                          f' or m in {HEAVY!r}}}))'],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == '[]', run.stdout


@pytest.mark.parametrize('package', ['model', 'control', 'recording', 'experiment',
                                     'calibration', 'epos4', 'analysis', 'sensing'])
def test_every_name_a_package_exports_is_there_when_asked(package):
    module = importlib.import_module(f'vsa_ros.{package}')
    assert module.__all__ and sorted(dir(module)) == sorted(module.__all__)
    for name in module.__all__:
        assert getattr(module, name) is not None
    with pytest.raises(AttributeError, match=f"'vsa_ros.{package}' has no attribute 'nope'"):
        _ = module.nope


@pytest.mark.parametrize('module', ['vsa_ros.nodes.commander', 'vsa_ros.nodes.plant',
                                    'vsa_ros.nodes.pot_sensor', 'vsa_ros.nodes.epos4_driver',
                                    'vsa_ros.nodes.robot_state_publisher'])
def test_a_stack_node_builds_its_model_without_scipy(module):
    """The model's splines and root finder are its own (scipy's import was most of a
    second of CPU at every stack start); the fits and the design search keep scipy."""
    run = subprocess.run([sys.executable, '-c', f'import sys, {module}\n'
                          'from vsa_ros.model.build import model_from_file\n'
                          'from vsa_ros.paths import config_file\n'
                          'hand = model_from_file(config_file("hand.yaml"))\n'
                          'hand.solve([0.2] * hand.size, [0.5] * hand.size)\n'
                          'print(sorted({m.split(".")[0] for m in sys.modules} & {"scipy"}))'],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == '[]', run.stdout
