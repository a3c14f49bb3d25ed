"""The URDF of a description, its kinematic tree and forward kinematics, without ROS.

From the same description as the MJCF (`vsa_ros.description.mjcf`): a root link `base_link`; per
finger a fixed joint to `<finger>_base` (the finger's base position and orientation), then
per joint a revolute joint about −y (positive q lifts the link, DESIGN §3) at the previous
link's end, its limits the description's range, and a link with the described mass, centre
of mass and inertia; a fixed `<finger>_tip` frame at the last link's end. The cables,
pulleys and levers are not kinematic and are not in it; the stiffness "joints" of the
trajectory interface are not joints of the tree.

`joint_transforms` gives every joint's parent → child transform at given angles, vectorised,
as robot_state_publisher computes /tf; `frame_poses` chains them into each link's pose in
`base_link` (what a TF listener looks up).
"""

from __future__ import annotations

from collections.abc import Mapping
import dataclasses
import math
import xml.etree.ElementTree as ET

import numpy as np

from vsa_ros.description.description import Description
from vsa_ros.description.mjcf import base_quaternion

__all__ = ['ROOT_LINK', 'TreeJoint', 'kinematic_tree', 'description_urdf', 'joint_transforms',
           'frame_poses', 'tip_frame']

ROOT_LINK = 'base_link'
#: The joint axis in its link's frame (the MJCF's hinge axis).
AXIS = (0.0, -1.0, 0.0)
#: URDF wants an effort and a velocity limit on every revolute joint; the commander
#: enforces neither (its limits are the motors' and the cables'): these say "not limiting".
_EFFORT_NM, _VELOCITY_RAD_S = 10.0, 100.0


@dataclasses.dataclass(frozen=True)
class TreeJoint:
    """One joint of the tree: parent → child at `xyz_m` / `quat_xyzw` (and, if revolute,
    rotated by q about `AXIS`)."""

    name: str
    parent: str
    child: str
    xyz_m: tuple[float, float, float]
    quat_xyzw: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    revolute: bool = False
    limit_rad: float = 0.0


def tip_frame(finger_name: str) -> str:
    return f'{finger_name}_tip'


def kinematic_tree(description: Description) -> list[TreeJoint]:
    """Every joint of the tree, parents before children."""
    joints = []
    for finger in description.fingers:
        w, x, y, z = base_quaternion(finger)
        base = f'{finger.name}_base'
        joints.append(TreeJoint(f'{base}_joint', ROOT_LINK, base, finger.base_xyz_m,
                                (x, y, z, w)))
        parent, offset = base, 0.0
        for name, joint in zip(finger.joint_names, finger.joints, strict=True):
            child = f'{name}_link'
            joints.append(TreeJoint(name, parent, child, (offset, 0.0, 0.0), revolute=True,
                                    limit_rad=joint.limit_rad))
            parent, offset = child, joint.length_m
        joints.append(TreeJoint(f'{tip_frame(finger.name)}_joint', parent,
                                tip_frame(finger.name), (offset, 0.0, 0.0)))
    return joints


def _f(*values: float) -> str:
    return ' '.join(f'{v:.9g}' for v in values)


def description_urdf(description: Description, name: str = 'vsa_hand') -> str:
    """URDF text of the description."""
    robot = ET.Element('robot', name=name)
    ET.SubElement(robot, 'material', name='link').append(
        ET.Element('color', rgba='0.55 0.6 0.7 1'))
    ET.SubElement(robot, 'link', name=ROOT_LINK)
    links = {f'{n}_link': (finger, j) for finger in description.fingers
             for n, j in zip(finger.joint_names, finger.joints, strict=True)}
    width = description.sim.link_width_m
    for joint in kinematic_tree(description):
        link = ET.SubElement(robot, 'link', name=joint.child)
        if joint.child in links:
            _link_body(link, links[joint.child][1], width)
        element = ET.SubElement(robot, 'joint', name=joint.name,
                                type='revolute' if joint.revolute else 'fixed')
        ET.SubElement(element, 'parent', link=joint.parent)
        ET.SubElement(element, 'child', link=joint.child)
        rpy = quaternion_rpy(joint.quat_xyzw)
        ET.SubElement(element, 'origin', xyz=_f(*joint.xyz_m), rpy=_f(*rpy))
        if joint.revolute:
            ET.SubElement(element, 'axis', xyz=_f(*AXIS))
            ET.SubElement(element, 'limit', lower=_f(-joint.limit_rad),
                          upper=_f(joint.limit_rad), effort=_f(_EFFORT_NM),
                          velocity=_f(_VELOCITY_RAD_S))
    ET.indent(robot)
    return '<?xml version="1.0"?>\n' + ET.tostring(robot, encoding='unicode') + '\n'


def _link_body(link: ET.Element, joint, width_m: float) -> None:
    """Inertial (about the centre of mass, as the MJCF's) and a rod along x."""
    inertial = ET.SubElement(link, 'inertial')
    ET.SubElement(inertial, 'origin', xyz=_f(joint.com_m, 0, 0), rpy='0 0 0')
    ET.SubElement(inertial, 'mass', value=_f(joint.mass_kg))
    i_com = max(joint.axis_inertia_kg_m2 - joint.mass_kg * joint.com_m ** 2, 1e-12)
    ET.SubElement(inertial, 'inertia', ixx=_f(i_com), ixy='0', ixz='0', iyy=_f(i_com),
                  iyz='0', izz=_f(i_com))
    for tag in ('visual', 'collision'):
        part = ET.SubElement(link, tag)
        ET.SubElement(part, 'origin', xyz=_f(joint.length_m / 2, 0, 0),
                      rpy=_f(0, math.pi / 2, 0))
        ET.SubElement(ET.SubElement(part, 'geometry'), 'cylinder', radius=_f(width_m / 2),
                      length=_f(joint.length_m))
        if tag == 'visual':
            ET.SubElement(part, 'material', name='link')


def quaternion_matrix(quat_xyzw) -> np.ndarray:
    """The 3 × 3 rotation of a quaternion (x, y, z, w; normalised here). Closed forms
    here and in `quaternion_rpy`: scipy's Rotation costs robot_state_publisher a third of
    a second of imports at every start."""
    x, y, z, w = np.asarray(quat_xyzw, float) / np.linalg.norm(quat_xyzw)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def quaternion_rpy(quat_xyzw) -> tuple[float, float, float]:
    """URDF's roll, pitch, yaw [rad] of a quaternion (x, y, z, w): turns about the fixed
    x, then y, then z axes (R = Rz(yaw) Ry(pitch) Rx(roll))."""
    m = quaternion_matrix(quat_xyzw)
    pitch = math.asin(min(max(-m[2, 0], -1.0), 1.0))
    if math.hypot(m[2, 1], m[2, 2]) < 1e-9:         # pitched ±90°: roll and yaw one turn
        return 0.0, pitch, math.atan2(-m[0, 1], m[1, 1])
    return math.atan2(m[2, 1], m[2, 2]), pitch, math.atan2(m[1, 0], m[0, 0])


def _quaternion_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton products a ⊗ b of quaternions (x, y, z, w), row by row."""
    ax, ay, az, aw = a.T
    bx, by, bz, bw = b.T
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], axis=-1)


def joint_transforms(joints: list[TreeJoint], angles_rad: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    """(translations (n, 3) [m], rotations as quaternions x, y, z, w (n, 4)) of `joints`'
    parent → child transforms, a revolute joint at its angle in `angles_rad` (one per
    joint; ignored for fixed ones). Closed form (a turn about `AXIS`): /tf at 100 Hz."""
    xyz = np.array([j.xyz_m for j in joints], float)
    origin = np.array([j.quat_xyzw for j in joints], float)
    half = 0.5 * np.where([j.revolute for j in joints], np.asarray(angles_rad, float), 0.0)
    turn = np.zeros((len(joints), 4))
    turn[:, :3] = np.outer(np.sin(half), AXIS)
    turn[:, 3] = np.cos(half)
    return xyz, _quaternion_product(origin, turn)


def frame_poses(description: Description, angles_rad: Mapping[str, float]
                ) -> dict[str, np.ndarray]:
    """Every link's pose in `base_link` (4 × 4) at the given joint angles (0 if not given)."""
    joints = kinematic_tree(description)
    xyz, quat = joint_transforms(joints, np.array([angles_rad.get(j.name, 0.0)
                                                   for j in joints]))
    poses = {ROOT_LINK: np.eye(4)}
    for joint, t, r in zip(joints, xyz, quat, strict=True):
        local = np.eye(4)
        local[:3, :3], local[:3, 3] = quaternion_matrix(r), t
        poses[joint.child] = poses[joint.parent] @ local
    return poses
