"""The URDF of every description: its tree, limits and inertias as described, and its
forward kinematics the MJCF's (MuJoCo's own kinematics at random angles)."""

import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

from vsa_ros.description.description import description_path, load_description
from vsa_ros.description.mjcf import description_mjcf
from vsa_ros.description.urdf import (
    description_urdf,
    frame_poses,
    kinematic_tree,
    ROOT_LINK,
    tip_frame,
)


@pytest.fixture(params=['joint', 'finger', 'hand'])
def description(request):
    return load_description(description_path(request.param))


def test_every_joint_is_a_revolute_joint_with_its_range_and_its_link(description):
    robot = ET.fromstring(description_urdf(description))
    joints = {j.get('name'): j for j in robot.iter('joint')}
    links = {link.get('name'): link for link in robot.iter('link')}
    assert ROOT_LINK in links
    for finger in description.fingers:
        assert tip_frame(finger.name) in links and f'{finger.name}_base' in links
        for name, joint in zip(finger.joint_names, finger.joints, strict=True):
            element = joints[name]
            assert element.get('type') == 'revolute'
            limit = element.find('limit')
            assert float(limit.get('upper')) == pytest.approx(joint.limit_rad)
            assert float(limit.get('lower')) == pytest.approx(-joint.limit_rad)
            assert element.find('axis').get('xyz') == '0 -1 0'
            inertial = links[f'{name}_link'].find('inertial')
            assert float(inertial.find('mass').get('value')) == pytest.approx(joint.mass_kg)
            assert float(inertial.find('origin').get('xyz').split()[0]) == \
                pytest.approx(joint.com_m)
            # The inertia about the axis, through the parallel-axis theorem, is the one
            # described.
            i_com = float(inertial.find('inertia').get('iyy'))
            assert i_com + joint.mass_kg * joint.com_m ** 2 == \
                pytest.approx(joint.axis_inertia_kg_m2)
    # One parent per link, every parent a link: a tree.
    children = [j.find('child').get('link') for j in joints.values()]
    assert len(children) == len(set(children)) == len(links) - 1
    assert all(j.find('parent').get('link') in links for j in joints.values())


def test_the_forward_kinematics_are_mujocos(description):
    model = mujoco.MjModel.from_xml_string(description_mjcf(description, with_object=False))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(3)
    names = [n for f in description.fingers for n in f.joint_names]
    for _ in range(5):
        angles = {n: float(rng.uniform(-1.2, 1.2)) for n in names}
        for name, q in angles.items():
            data.qpos[model.joint(name).qposadr] = q
        mujoco.mj_kinematics(model, data)
        poses = frame_poses(description, angles)
        for name in names:
            body = model.body(f'{name}_link').id
            np.testing.assert_allclose(poses[f'{name}_link'][:3, 3], data.xpos[body],
                                       atol=1e-12)
            np.testing.assert_allclose(poses[f'{name}_link'][:3, :3],
                                       data.xmat[body].reshape(3, 3), atol=1e-12)


def test_a_tip_is_its_last_link_s_length_out_along_the_link():
    finger = load_description(description_path('finger'))
    angles = {'finger_mcp': 0.3, 'finger_pip': 0.4, 'finger_dip': 0.2}
    poses = frame_poses(finger, angles)
    (f,) = finger.fingers
    last = poses[f'{f.joint_names[-1]}_link']
    tip = poses[tip_frame(f.name)]
    np.testing.assert_allclose(tip[:3, 3], last[:3, 3] + last[:3, 0] * f.joints[-1].length_m)
    # In the finger's vertical plane, positive q lifts the link: the tip rises.
    assert tip[2, 3] > frame_poses(finger, {})[tip_frame(f.name)][2, 3] + 0.01
    assert len(kinematic_tree(finger)) == 1 + 3 + 1


def test_the_closed_form_rotations_are_scipys():
    """`quaternion_matrix` and URDF's roll-pitch-yaw (`quaternion_rpy`) as scipy gives
    them, on random rotations and the turns the descriptions use."""
    from scipy.spatial.transform import Rotation

    from vsa_ros.description.urdf import quaternion_matrix, quaternion_rpy
    quats = np.vstack([np.random.default_rng(3).normal(size=(200, 4)),
                       [[0, 0, 0, 1], [0, 0, 0.7071068, 0.7071068], [0.5, -0.5, 0.5, 0.5]]])
    for q in quats:
        rotation = Rotation.from_quat(q)
        assert np.allclose(quaternion_matrix(q), rotation.as_matrix(), atol=1e-12)
        assert np.allclose(Rotation.from_euler('xyz', quaternion_rpy(q)).as_matrix(),
                           rotation.as_matrix(), atol=1e-9)
