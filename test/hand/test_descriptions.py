"""The three shipped descriptions (joint, finger, hand) in one format; the single joint's
names from joint.yaml; bad descriptions and drive plans refused naming file, key, value."""

import math

from joint_solve import solve_joint
import numpy as np
import pytest
import yaml

from vsa_ros.client.trajectory_csv import read_trajectory_csv, TrajectoryFileError
from vsa_ros.description.description import (
    check_drive_plan,
    description_path,
    DescriptionError,
    load_description,
)
from vsa_ros.description.topics import description_topics
from vsa_ros.epos4.params import analog_wiring, epos4_driver_values
from vsa_ros.model.build import build_model
from vsa_ros.model.params import joint_from_yaml
from vsa_ros.paths import config_file


def test_joint_yaml_names_the_single_joints_contract():
    joint = load_description(description_path('joint'))
    assert (joint.namespace, joint.plant) == ('vsa', 'analytic')
    assert joint.joint_names == ['finger_joint']
    assert joint.cable_names == ['motor_upper', 'motor_lower']
    assert joint.pot_channels == ['lever_upper', 'lever_lower', 'finger_joint']
    assert joint.joint_topic('finger_joint', 'stiffness_setpoint') == 'stiffness_setpoint'
    topics = description_topics(joint)
    assert {'stiffness_setpoint', 'position_setpoint', 'stiffness_estimate',
            'pot_raw/lever_upper', 'joint_trajectory'} <= set(topics)


def test_joint_yaml_is_the_single_joints_model():
    single = joint_from_yaml()
    hand = build_model(load_description(description_path('joint')))
    for k, q in ((0.3, 0.0), (0.8, 0.25), (1.5, -0.4)):
        s = solve_joint(single, k, q)
        h = hand.solve(np.array([q]), np.array([k]))
        np.testing.assert_allclose(h.motor_rad, [s.motor_upper_rad, s.motor_lower_rad],
                                   atol=1e-9)


def test_finger_yaml_is_one_vertical_finger_of_three_coupled_joints():
    finger = load_description(description_path('finger'))
    (only,) = finger.fingers
    assert only.plane == 'vertical' and finger.namespace == 'finger'
    assert finger.joint_names == ['finger_mcp', 'finger_pip', 'finger_dip']
    assert len(finger.cable_names) == 6 and finger.lever_names[0] == 'finger_mcp_lever_upper'
    assert only.routing[4, 0] != 0                      # the dip cables cross the mcp
    torque = build_model(finger).chain.torque(np.zeros(3))
    assert np.all(torque < 0)                           # its weight loads every joint
    assert torque[0] < torque[1] < torque[2]            # the mcp carries the most


def test_the_hand_keeps_its_names():
    hand = load_description(description_path('hand'))
    assert hand.namespace == 'hand' and hand.joint_names[0] == 'index_mcp'
    assert hand.cable_names[:2] == ['index_mcp_upper', 'index_mcp_lower']
    assert hand.lever_names[0] == 'index_mcp_lever_upper'
    assert hand.joint_topic('thumb_dip', 'stiffness_setpoint') == 'thumb_dip/stiffness_setpoint'
    assert hand.finger_of('middle_pip_lower') == 'middle'


def test_an_unknown_description_is_named():
    with pytest.raises(FileNotFoundError, match='palm'):
        description_path('palm')


def _write(tmp_path, text, name='bad.yaml'):
    path = tmp_path / name
    path.write_text(text)
    return path


def _finger(tmp_path, change):
    data = yaml.safe_load(config_file('finger.yaml').read_text())
    data['mechanisms'] = {'lever_built': str(config_file('mechanism.yaml'))}
    change(data)
    return _write(tmp_path, yaml.safe_dump(data))


@pytest.mark.parametrize('change, field, value', [
    (lambda d: d['routings']['serial']['pip']['upper'][0].update(side='left'),
     'routings.serial.pip.upper[0].side', 'left'),
    (lambda d: d['routings']['serial']['pip']['upper'][0].update(joint='dip'),
     'routings.serial.pip.upper[0].joint', 'dip'),
    (lambda d: d.update(mechanisms={'lever_built': 'no_such_mechanism.yaml'}),
     'mechanisms.lever_built', 'no_such_mechanism.yaml'),
    (lambda d: d['fingers']['finger']['joints'][2].pop('mechanism'),
     'fingers.finger.joints[2].mechanism', ''),
    (lambda d: d['fingers']['finger']['joints'][2].update(name='pip'),
     'fingers.finger.joints', ['mcp', 'pip', 'pip']),
    (lambda d: d.update(names={'motor': 'motor_{side}'}), 'names.motor',
     ['motor_lower', 'motor_upper']),
    (lambda d: d.update(names={'topics': ''}), 'names.topics', ''),
    (lambda d: d.update(names={'joints': 'x'}), 'names.joints', 'x'),
    (lambda d: d.update(names={'joint': '{finger}-{joint}'}), 'names.joint',
     '{finger}-{joint}'),
    (lambda d: d.update(plant='analytic'), 'plant', 'analytic'),
    (lambda d: d.update(plant='bullet'), 'plant', 'bullet'),
])
def test_a_bad_description_is_refused_naming_file_key_and_value(tmp_path, change, field,
                                                                value):
    path = _finger(tmp_path, change)
    with pytest.raises(DescriptionError) as caught:
        load_description(path)
    assert caught.value.field == field and caught.value.value == value
    assert str(path) in str(caught.value) and field in str(caught.value)


def test_a_name_given_twice_is_refused_not_dropped(tmp_path):
    text = config_file('finger.yaml').read_text().replace(
        'mechanisms:\n  lever_built: mechanism.yaml',
        f'mechanisms:\n  lever_built: {config_file("mechanism.yaml")}')
    body = text[text.index('  finger:\n'):text.index('\nrouting:')]
    path = _write(tmp_path, text.replace(body, body + '\n' + body))
    with pytest.raises(DescriptionError, match='finger.*given twice') as caught:
        load_description(path)
    assert str(path) in str(caught.value)


def test_a_drive_plan_must_drive_every_motor_and_read_every_pot():
    finger = load_description(description_path('finger'))
    plan = config_file('presets/finger_drives.yaml')
    values = epos4_driver_values(plan)
    drives = [d for b in values['buses'] for d in values[f'bus.{b}.drives']]
    check_drive_plan(finger, drives, list(analog_wiring(values)), str(plan))
    hand_plan = config_file('presets/hand_drives.yaml')
    hand_values = epos4_driver_values(hand_plan)
    with pytest.raises(DescriptionError) as caught:
        check_drive_plan(finger, [d for b in hand_values['buses']
                                  for d in hand_values[f'bus.{b}.drives']], None,
                         str(hand_plan))
    assert caught.value.field == 'buses' and 'finger_mcp_upper' in str(caught.value)
    assert str(hand_plan) in str(caught.value)
    with pytest.raises(DescriptionError, match='finger_dip_lever_lower') as caught:
        check_drive_plan(finger, drives, list(analog_wiring(values))[:-1], str(plan))
    assert caught.value.field == 'analog_channels'
    joint = load_description(description_path('joint'))
    hardware = epos4_driver_values(config_file('hardware.yaml'))
    check_drive_plan(joint, hardware['bus.can0.drives'], list(analog_wiring(hardware)),
                     'hardware.yaml')


def test_trajectory_csv_columns_per_joint(tmp_path):
    path = _write(tmp_path, 'time_s,finger_mcp.position_rad,finger_pip.stiffness_nm_per_rad\n'
                  '1.0,0.3,0.4\n2.0,0.5,0.5\n', 'move.csv')
    joints = ['finger_mcp', 'finger_pip', 'finger_dip']
    traj = read_trajectory_csv(path, joints)
    assert traj.positions == {'finger_mcp': [0.3, 0.5], 'finger_pip_stiffness': [0.4, 0.5]}
    assert traj.velocities is None
    bad = _write(tmp_path, 'time_s,finger_tip.position_rad\n1.0,0.3\n', 'bad.csv')
    with pytest.raises(TrajectoryFileError, match='finger_tip.position_rad'):
        read_trajectory_csv(bad, joints)
    single = _write(tmp_path, 'time_s,position_rad\n1.0,0.3\n', 'single.csv')
    assert read_trajectory_csv(single).positions == {'finger_joint': [0.3]}
    assert math.isclose(read_trajectory_csv(single, ['finger_joint']).times_s[0], 1.0)
