"""The MuJoCo model (MJCF) of a hand, generated from its description.

Per finger a chain of bodies on hinge joints (axis −y in the finger frame: positive q
lifts the link, DESIGN §3), each link's mass, centre of mass and inertia about its axis
as described; per joint a pulley, and per cable one spatial tendon following the
routing: over a wrapping cylinder of the given radius on the given side at every joint it
crosses (through a site on the axis where the routing says 'axis'), ending on its own
link. MuJoCo then computes the lengths L(q) and moment arms ∂L/∂q of the cables
(R = −∂L/∂q: a cable that shortens as q rises pulls q positive). Each tendon has a motor
actuator of gear −1 whose control is the cable tension [N] (`vsa_ros.sim.mujoco_plant`).
An object to grasp (a cylinder standing on a stand) and a floor complete it.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

from vsa_ros.description.description import Description, FingerDescription, SIDES

__all__ = ['description_mjcf', 'tendon_name', 'joint_name', 'OBJECT_BODY', 'base_quaternion']

OBJECT_BODY = 'object'
# Contact pairs (MuJoCo: a pair collides when contype of one & conaffinity of the other):
# the fingers touch the object only (not each other, the floor or the stand; their limits
# are the joints' ranges), the object touches the fingers, the stand and the floor.
_FINGER_CONTACT = {'contype': '1', 'conaffinity': '0'}
_OBJECT_CONTACT = {'contype': '2', 'conaffinity': '1'}
_SUPPORT_CONTACT = {'contype': '0', 'conaffinity': '2'}
#: Distance of a cable's sites from the pulley axis, in pulley radii.
_SITE = math.sqrt(2.0)


def joint_name(finger: FingerDescription, index: int) -> str:
    return finger.joint_names[index]


def tendon_name(finger: FingerDescription, cable: int) -> str:
    return finger.cable_names[cable]


def _f(*values: float) -> str:
    return ' '.join(f'{v:.9g}' for v in values)


def description_mjcf(description: Description, *, with_object: bool = True,
              gravity_m_per_s2: float = 9.81) -> str:
    """MJCF text of the hand (and the object, when the description has one)."""
    sim = description.sim
    root = ET.Element('mujoco', model='vsa_hand')
    ET.SubElement(root, 'compiler', angle='radian', autolimits='true')
    # Joint damping implicit (implicitfast): explicit damping of the light distal links is
    # unstable at 1 kHz once the joint's dry friction is off (b·dt/I = 0.6 at a fingertip,
    # more in the chain's fast modes). It adds dt·b to the inertia: the single joint's
    # natural frequency comes out 1.3 % below the single-joint sim's.
    ET.SubElement(root, 'option', timestep=_f(sim.timestep_s), integrator='implicitfast',
                  gravity=_f(0, 0, -gravity_m_per_s2), cone='elliptic')
    visual = ET.SubElement(root, 'visual')
    ET.SubElement(visual, 'global', offwidth='960', offheight='720')
    asset = ET.SubElement(root, 'asset')
    ET.SubElement(asset, 'material', name='link', rgba='0.55 0.6 0.7 1')
    ET.SubElement(asset, 'material', name='pulley', rgba='0.85 0.65 0.2 1')
    ET.SubElement(asset, 'material', name='object', rgba='0.8 0.25 0.2 1')
    ET.SubElement(asset, 'texture', name='grid', type='2d', builtin='checker', width='256',
                  height='256', rgb1='0.9 0.9 0.9', rgb2='0.75 0.75 0.75')
    ET.SubElement(asset, 'material', name='floor', texture='grid', texrepeat='8 8')
    default = ET.SubElement(root, 'default')
    ET.SubElement(default, 'joint', type='hinge', axis='0 -1 0', damping=_f(
        sim.damping_nm_s_per_rad), frictionloss=_f(sim.frictionloss_nm),
        armature=_f(sim.armature_kg_m2), range=_f(-sim.hard_limit_rad, sim.hard_limit_rad))
    ET.SubElement(default, 'site', size='0.0015', rgba='0.2 0.2 0.2 0.6')
    ET.SubElement(default, 'tendon', width='0.0008', rgba='0.1 0.1 0.1 1')
    world = ET.SubElement(root, 'worldbody')
    ET.SubElement(world, 'light', pos='0 -0.3 0.5', dir='0 0.5 -1', directional='true')
    ET.SubElement(world, 'geom', name='floor', type='plane', size='0.3 0.3 0.01',
                  material='floor', **_SUPPORT_CONTACT)
    ET.SubElement(world, 'camera', name='overview', pos='0.0 -0.3 0.3',
                  xyaxes='1 0 0 0 0.7 0.714')
    ET.SubElement(world, 'camera', name='top', pos='0 0 0.4', xyaxes='1 0 0 0 1 0')
    tendons = ET.SubElement(root, 'tendon')
    actuators = ET.SubElement(root, 'actuator')
    for finger in description.fingers:
        _finger(world, tendons, actuators, finger, sim.link_width_m)
    if with_object and sim.object is not None:
        _object(world, sim.object)
    ET.indent(root)
    return ET.tostring(root, encoding='unicode')


def _finger(world: ET.Element, tendons: ET.Element, actuators: ET.Element,
            finger: FingerDescription, width: float) -> None:
    base = ET.SubElement(world, 'body', name=f'{finger.name}_base', pos=_f(*finger.base_xyz_m),
                         quat=_f(*base_quaternion(finger)))
    ET.SubElement(base, 'geom', type='box', size=_f(0.012, width / 2, 0.012),
                  pos=_f(-0.014, 0, 0), material='link', contype='0', conaffinity='0')
    # Where each cable leaves the palm toward the first joint.
    parent = base
    bodies = []
    for i, joint in enumerate(finger.joints):
        pos = (0.0, 0.0, 0.0) if i == 0 else (finger.joints[i - 1].length_m, 0.0, 0.0)
        body = ET.SubElement(parent, 'body', name=f'{joint_name(finger, i)}_link', pos=_f(*pos))
        ET.SubElement(body, 'joint', name=joint_name(finger, i))
        i_com = joint.axis_inertia_kg_m2 - joint.mass_kg * joint.com_m ** 2
        ET.SubElement(body, 'inertial', pos=_f(joint.com_m, 0, 0), mass=_f(joint.mass_kg),
                      diaginertia=_f(max(i_com, 1e-12), max(i_com, 1e-12), max(i_com, 1e-12)))
        ET.SubElement(body, 'geom', name=f'{joint_name(finger, i)}_geom', type='capsule',
                      fromto=_f(joint.radius_m * 0.6, 0, 0, joint.length_m, 0, 0),
                      size=_f(width / 2), material='link', mass='0', friction='1 0.01 0.001',
                      **_FINGER_CONTACT)
        bodies.append(body)
        parent = body
    for c, cable in enumerate(finger.cables):
        _tendon(finger, c, cable, [base, *bodies], tendons, actuators)


def base_quaternion(finger: FingerDescription) -> tuple[float, float, float, float]:
    """Yaw about z, after (for a horizontal finger) a quarter turn about the finger's x:
    its joint axes (−y) then point down, positive q turning it clockwise seen from above."""
    yaw = finger.base_yaw_rad
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    if finger.plane == 'vertical':
        return cy, 0.0, 0.0, sy
    c, s = math.cos(math.pi / 4), math.sin(math.pi / 4)
    return cy * c, cy * s, sy * s, sy * c          # (cy, 0, 0, sy) ⊗ (c, s, 0, 0)


def _tendon(finger: FingerDescription, c: int, cable, bodies: list[ET.Element],
            tendons: ET.Element, actuators: ET.Element) -> None:
    """Sites before and after every joint the cable crosses, a wrapping cylinder between
    them (or a site on the axis), ending on its own link."""
    name = tendon_name(finger, c)
    names = [j.name for j in finger.joints]
    spatial = ET.SubElement(tendons, 'spatial', name=name)
    for crossing in cable.crossings:
        i = names.index(crossing.joint)
        before, after = bodies[i], bodies[i + 1]
        offset = (finger.joints[i - 1].length_m if i > 0 else 0.0)   # joint i in `before`
        tag = f'{name}_{crossing.joint}'
        if SIDES[crossing.side] == 0.0:
            ET.SubElement(before, 'site', name=f'{tag}_axis', pos=_f(offset, 0, 0))
            ET.SubElement(spatial, 'site', site=f'{tag}_axis')
            continue
        rho, sign = crossing.radius_m, SIDES[crossing.side]
        # Sites on the centre line √2 radii before and after the axis: the cable wraps a
        # quarter of the pulley at q = 0, so its length stays linear in q over ±90°.
        ET.SubElement(before, 'site', name=f'{tag}_in', pos=_f(offset - _SITE * rho, 0, 0))
        ET.SubElement(spatial, 'site', site=f'{tag}_in')
        pulley = f'{tag}_pulley'
        ET.SubElement(after, 'geom', name=pulley, type='cylinder', size=_f(rho, 0.002),
                      euler=_f(math.pi / 2, 0, 0), contype='0', conaffinity='0', mass='0',
                      material='pulley', group='1')
        ET.SubElement(before, 'site', name=f'{tag}_side', pos=_f(offset, 0, sign * 3 * rho),
                      size='0.0005', rgba='0 0 0 0')
        ET.SubElement(spatial, 'geom', geom=pulley, sidesite=f'{tag}_side')
        ET.SubElement(after, 'site', name=f'{tag}_out', pos=_f(_SITE * rho, 0, 0))
        ET.SubElement(spatial, 'site', site=f'{tag}_out')
    ET.SubElement(actuators, 'motor', name=name, tendon=name, gear='-1',
                  ctrlrange='0 1000')


def _object(world: ET.Element, obj) -> None:
    x, y, z = obj.xyz_m
    body = ET.SubElement(world, 'body', name=OBJECT_BODY, pos=_f(x, y, z))
    ET.SubElement(body, 'freejoint', name=f'{OBJECT_BODY}_free')
    ET.SubElement(body, 'geom', name=f'{OBJECT_BODY}_geom', type='cylinder',
                  size=_f(obj.radius_m, obj.length_m / 2), mass=_f(obj.mass_kg),
                  material='object', friction=_f(obj.friction, 0.01, 0.001), **_OBJECT_CONTACT)
    bottom = z - obj.length_m / 2
    if bottom > 0:
        ET.SubElement(world, 'geom', name='stand', type='box',
                      size=_f(obj.radius_m * 0.8, obj.radius_m * 0.8, bottom / 2),
                      pos=_f(x, y, bottom / 2), rgba='0.4 0.4 0.4 1', **_SUPPORT_CONTACT)
