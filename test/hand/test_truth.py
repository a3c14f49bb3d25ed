"""A true hand that differs from the believed one (hand_sim's truth_file): written from a
description with per-joint changes, built, refused when it is another hand."""

import pytest

from vsa_ros.description.description import load_description
from vsa_ros.model.build import build_model, build_true_model
from vsa_ros.params import ParameterError
from vsa_ros.paths import config_file
from vsa_ros.sim.mujoco_plant import MujocoPlant
from vsa_ros.sim.truth import write_truth_description

FINGER = load_description(config_file('finger.yaml'))


def test_a_perturbed_joint_is_stiffer_in_the_true_plant_only(tmp_path):
    truth = write_truth_description(tmp_path, 'finger', {
        'finger_dip': {'spring_rate_scale': 1.2, 'joint_radius_scale': 0.95,
                       'pretension_offset_mm': 0.5}})
    believed = build_model(FINGER)
    true = build_true_model(FINGER, str(truth))
    assert build_true_model(FINGER).joint_names == believed.joint_names
    dip, pip = (believed.joint_names.index(j) for j in ('finger_dip', 'finger_pip'))
    assert true.joints[dip].joint_radius_m == pytest.approx(0.95 * believed.joints[dip]
                                                            .joint_radius_m)
    assert true.joints[pip].joint_radius_m == believed.joints[pip].joint_radius_m
    assert true.joints[dip].curve.geometry.pretension > believed.joints[dip].curve.geometry \
        .pretension
    # The same motors hold the joint stiffer where its spring is: MuJoCo measures it.
    setpoint = believed.solve([0.0, 0.0, 0.0], [1.0, 0.6, 0.2])
    k = {}
    for name, hand in (('believed', believed), ('true', true)):
        plant = MujocoPlant(hand, with_object=False)
        plant.set_state(setpoint.position_rad, setpoint.motor_rad)
        k[name] = plant.restoring_stiffness()
    assert k['believed'][dip, dip] == pytest.approx(0.2, rel=0.03)
    assert k['true'][dip, dip] > 1.08 * k['believed'][dip, dip]
    assert k['true'][0, 0] == pytest.approx(k['believed'][0, 0], rel=0.03)


def test_another_hand_as_truth_or_an_unknown_joint_is_refused(tmp_path):
    with pytest.raises(ParameterError, match=r'truth_file=.*hand\.yaml.*joint_names'):
        build_true_model(FINGER, str(config_file('hand.yaml')))
    with pytest.raises(ParameterError, match='truth_file'):
        build_true_model(FINGER, str(tmp_path / 'none.yaml'))
    with pytest.raises(ValueError, match="'finger_tip' is not a joint of"):
        write_truth_description(tmp_path, 'finger', {'finger_tip': {}})
    with pytest.raises(ValueError, match=r"changes.finger_dip: \['spring'\] unknown"):
        write_truth_description(tmp_path, 'finger', {'finger_dip': {'spring': 1.1}})
