"""Which joint an experiment runs on, and what coupling does to a protocol on it."""

import pytest

from vsa_ros.description.description import JointChannels, SINGLE_JOINT
from vsa_ros.experiment import plan_runs, Protocol
from vsa_ros.experiment.protocol import GRAVITY
from vsa_ros.experiment.target import experiment_target

PROTOCOL = Protocol(lever_angles_deg=(20.0, 40.0), joint_angles_deg=(0.0,), repeats=1)


def test_the_single_joint_is_the_default_and_keeps_its_names():
    target = experiment_target('joint')
    assert (target.plant, target.namespace, target.channels) == ('analytic', 'vsa',
                                                                  SINGLE_JOINT)
    assert target.bringup() == [str(target.path), 'sim', '--plant', 'analytic', '--no-object']
    assert target.load_topic == 'sim/external_torque'
    assert 'stiffness_setpoint' in target.topics()
    mujoco = experiment_target('joint', plant='mujoco')          # the same names, MuJoCo
    assert mujoco.load_topic == 'sim/external_torque' and mujoco.bringup()[2:4] == \
        ['--plant', 'mujoco']
    assert experiment_target('finger', 'finger_pip').load_topic == \
        'finger_pip/sim/external_torque'                          # a joint's own topic
    # One joint: nothing couples to it; a load meets what is commanded.
    coupling = mujoco.coupling({})
    assert coupling.met_nm_per_rad(0.3, 0.1) == pytest.approx(0.3, rel=1e-9)


def test_channels_go_into_a_bags_settings_and_come_back():
    channels = experiment_target('finger', 'finger_pip').channels
    assert channels == JointChannels('finger_pip', 'finger_pip_lever_upper',
                                     'finger_pip_lever_lower', 'finger_pip_upper',
                                     'finger_pip_lower', 'finger_pip')
    assert channels.topic('stiffness_setpoint') == 'finger_pip/stiffness_setpoint'
    assert JointChannels.from_settings(channels.settings()) == channels
    assert JointChannels.from_settings({'lever_angle_deg': '10'}) == SINGLE_JOINT


@pytest.mark.parametrize('args, message', [
    (('finger',), "give one of ['finger_mcp', 'finger_pip', 'finger_dip']"),
    (('hand', 'index_x'), '--joint index_x: not a joint of'),
    (('finger', 'finger_dip', 'analytic'), '--plant analytic: simulates 1 joint'),
])
def test_what_it_cannot_run_on_is_refused_naming_it(args, message):
    with pytest.raises(ValueError, match=message.replace('[', r'\[').replace(']', r'\]')):
        experiment_target(*args)
    with pytest.raises(FileNotFoundError, match='nowhere: neither a description file'):
        experiment_target('nowhere')


def test_a_coupled_joint_stands_for_more_and_meets_less():
    target = experiment_target('hand', 'index_pip')
    coupling = target.coupling({'index_mcp': (1.5, 0.0), 'index_dip': (0.3, 0.0)})
    alone = plan_runs(target.model(), PROTOCOL)
    runs = plan_runs(target.model(), PROTOCOL, coupling)
    added = coupling.added_nm_per_rad(0.0)
    assert added > 0.1                          # the dip's cables cross the pip
    for own, run in zip(alone, runs, strict=True):
        assert run.stiffness_nm_per_rad == pytest.approx(own.stiffness_nm_per_rad + added)
        met = coupling.met_nm_per_rad(run.stiffness_nm_per_rad, 0.0)
        assert 0 < met < run.stiffness_nm_per_rad
        # The largest load deflects it by `fill` of its linear range at what it meets.
        load = max(s.mass_kg for s in run.steps) * GRAVITY * max(PROTOCOL.arms_mm) / 1000
        reach = min(-run.linear_range_rad[0], run.linear_range_rad[1]) * PROTOCOL.fill
        assert load / met == pytest.approx(reach)
    with pytest.raises(ValueError, match='no setpoint known for'):
        target.coupling({'index_mcp': (1.5, 0.0)})
    with pytest.raises(ValueError, match='hold them stiffer'):
        target.coupling({'index_mcp': (0.3, 0.0), 'index_dip': (1.0, 0.0)}).added_nm_per_rad(0.0)
