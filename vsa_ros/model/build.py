"""The coupled hand model from its description: one mechanism curve per mechanism file."""

from __future__ import annotations

from collections.abc import Mapping
import dataclasses
import functools

from vsa_ros.description.description import Description, load_description, mechanism_file
from vsa_ros.model.antagonistic import AntagonisticJoint, LinkParams
from vsa_ros.model.coupled import CoupledModel
from vsa_ros.model.errors import ModelError

__all__ = ['build_model', 'model_from_file', 'build_description',
           'build_model_of_values', 'build_true_model', 'one_joint_model', 'joint_model',
           'build_commander_model']


def build_model(description: Description, gravity_m_per_s2: float = 9.81) -> CoupledModel:
    """Each hand joint gets its mechanism's curve and lever limit with its own radius,
    range and link.

    Raises:
        ModelError / ParameterError: a mechanism file is missing or inconsistent.
    """
    from vsa_ros.model.params import build_joint, mechanism_values
    base: dict[str, AntagonisticJoint] = {}
    joints = []
    for finger in description.fingers:
        for j in finger.joints:
            if j.mechanism not in base:
                base[j.mechanism] = build_joint(mechanism_values(
                    mechanism_file(description, j.mechanism)))
            model = base[j.mechanism]
            joints.append(AntagonisticJoint(
                model.curve, joint_radius_m=j.radius_m,
                link=LinkParams(j.mass_kg, j.com_m, gravity_m_per_s2),
                joint_limit_rad=j.limit_rad, max_lever_angle_rad=model.max_lever_angle_rad,
                friction=model.friction))
    return CoupledModel(description, joints, gravity_m_per_s2)


def one_joint_model(description: Description, joint: AntagonisticJoint,
                    inertia_kg_m2: float) -> CoupledModel:
    """A one-joint description driven by a single-joint model: the model's radius, range
    and link (mass, centre of mass, gravity) stand for the description's, and its link
    inertia is `inertia_kg_m2` (the single joint's parameters, which a calibrated.yaml
    overlays, are what the commander believes)."""
    finger = description.fingers[0]
    link = joint.link
    spec = dataclasses.replace(finger.joints[0], mass_kg=link.mass_kg, com_m=link.com_m,
                               radius_m=joint.joint_radius_m, limit_rad=joint.joint_limit_rad,
                               inertia_kg_m2=inertia_kg_m2)
    finger = dataclasses.replace(finger, joints=(spec,))
    return CoupledModel(dataclasses.replace(description, fingers=(finger,)), [joint],
                        link.gravity_m_per_s2)


@functools.lru_cache(maxsize=64)
def joint_model(joint: AntagonisticJoint, inertia_kg_m2: float = 2.0e-5) -> CoupledModel:
    """A single-joint model as the description of config/joint.yaml (N = 1, its names):
    what any code holding one mechanism solves and estimates with (kept per model)."""
    from vsa_ros.paths import config_file
    return one_joint_model(load_description(config_file('joint.yaml')), joint, inertia_kg_m2)


def build_commander_model(description: Description, values: Mapping[str, object]
                         ) -> CoupledModel:
    """What a commander believes: a one-joint description from its node's mechanism
    parameters (`hand.params.mechanism_specs`, with `motion.inertia_kg_m2`), any other
    from its mechanism files.

    Raises:
        ParameterError: naming the parameter, or hand_file and the entry that is wrong.
    """
    from vsa_ros.model.params import build_joint
    from vsa_ros.params import ParameterError
    if len(description.joint_names) == 1:
        return one_joint_model(description, build_joint(values),
                              float(values['motion.inertia_kg_m2']))
    try:
        return build_model(description)
    except ModelError as exc:
        raise ParameterError('hand_file', description.source, str(exc)) from exc


def model_from_file(path, routing: str = '', fingers: list[str] | None = None) -> CoupledModel:
    """`build_model(load_description(path, routing, fingers=fingers))`."""
    return build_model(load_description(path, routing, fingers=fingers))


def build_description(values: Mapping[str, object], default: str = 'hand.yaml'
                           ) -> Description:
    """The description of HAND_PARAMS values (what a node needs that only names the
    parts; hand_file '': `default` in config/).

    Raises:
        ParameterError: naming hand_file/routing and the entry that is wrong.
    """
    from vsa_ros.description.params import hand_file_values
    from vsa_ros.params import ParameterError
    path, routing = hand_file_values(values, default)
    try:
        return load_description(path, routing)
    except ModelError as exc:
        name = 'routing' if exc.field == 'routing' else 'hand_file'
        raise ParameterError(name, values[name] or str(path), str(exc)) from exc


def build_model_of_values(values: Mapping[str, object]) -> CoupledModel:
    """The coupled hand model of HAND_PARAMS values.

    Raises:
        ParameterError: naming hand_file/routing and the entry that is wrong.
    """
    from vsa_ros.params import ParameterError
    description = build_description(values)
    try:
        return build_model(description)
    except ModelError as exc:
        raise ParameterError('hand_file', values['hand_file'] or description.source,
                             str(exc)) from exc


def build_true_model(values: Mapping[str, object]) -> CoupledModel:
    """The hand a simulation runs: `truth_file`'s when HAND_SIM_PARAMS name one (the same
    joints and motors, other mechanisms), else hand_file's.

    Raises:
        ParameterError: naming hand_file/routing, or truth_file and what differs.
    """
    from vsa_ros.params import ParameterError
    if not values.get('truth_file'):
        return build_model_of_values(values)
    believed = build_description(values)       # its names only: no curves built
    try:
        truth = build_model_of_values({**values, 'hand_file': values['truth_file']})
    except ParameterError as exc:
        raise ParameterError('truth_file', values['truth_file'], str(exc)) from exc
    for what in ('joint_names', 'cable_names'):
        if getattr(truth, what) != getattr(believed, what):
            raise ParameterError('truth_file', values['truth_file'],
                                 f'its {what} {getattr(truth, what)} are not those of '
                                 f'hand_file ({getattr(believed, what)})')
    return truth
