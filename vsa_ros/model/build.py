"""The coupled hand model from its description: one mechanism curve per mechanism file."""

from __future__ import annotations

from collections.abc import Mapping
import dataclasses
import functools

from vsa_ros.description.description import Description, load_description, mechanism_file
from vsa_ros.model.antagonistic import AntagonisticJoint, LinkParams
from vsa_ros.model.coupled import CoupledModel
from vsa_ros.model.errors import ModelError

__all__ = ['build_model', 'model_from_file', 'believed_model', 'build_true_model',
           'mechanism_specs', 'joint_prefixes', 'joint_values', 'INERTIA_PARAM',
           'one_joint_model', 'joint_model', 'model_of_values']


def build_model(description: Description, gravity_m_per_s2: float = 9.81) -> CoupledModel:
    """Each hand joint gets its mechanism's curve and lever limit with its own radius,
    range and link.

    Raises:
        ModelError / ParameterError: a mechanism file is missing or inconsistent.
    """
    from vsa_ros.description.description import PLANES
    from vsa_ros.model.params import build_joint, mechanism_values
    base: dict[str, AntagonisticJoint] = {}
    joints = []
    for finger in description.fingers:
        g = gravity_m_per_s2 * PLANES[finger.plane]
        for j in finger.joints:
            if j.mechanism not in base:
                base[j.mechanism] = build_joint(mechanism_values(
                    mechanism_file(description, j.mechanism)))
            model = base[j.mechanism]
            joints.append(AntagonisticJoint(
                model.curve, joint_radius_m=j.radius_m,
                link=LinkParams(j.mass_kg, j.com_m, g),
                joint_limit_rad=j.limit_rad, max_lever_angle_rad=model.max_lever_angle_rad,
                friction=model.friction))
    return CoupledModel(description, joints)


def one_joint_model(description: Description, joint: AntagonisticJoint,
                    inertia_kg_m2: float) -> CoupledModel:
    """A one-joint description driven by a single-joint model: the model's radius, range
    and link (mass, centre of mass, gravity) stand for the description's, and its link
    inertia is `inertia_kg_m2` (the single joint's parameters, which a calibrated.yaml
    overlays, are what the commander believes)."""
    finger = description.fingers[0]
    finger = dataclasses.replace(finger, joints=(_standing_for(finger.joints[0], joint,
                                                               inertia_kg_m2),))
    return CoupledModel(dataclasses.replace(description, fingers=(finger,)), [joint])


def _standing_for(spec, joint: AntagonisticJoint, inertia_kg_m2: float):
    """A description's joint entry with a built model's radius, range and link (and the
    link's inertia [kg·m²]) in place of its own."""
    return dataclasses.replace(spec, mass_kg=joint.link.mass_kg, com_m=joint.link.com_m,
                               radius_m=joint.joint_radius_m, limit_rad=joint.joint_limit_rad,
                               inertia_kg_m2=inertia_kg_m2)


@functools.lru_cache(maxsize=64)
def joint_model(joint: AntagonisticJoint, inertia_kg_m2: float = 2.0e-5) -> CoupledModel:
    """A single-joint model as the description of config/joint.yaml (N = 1, its names):
    what any code holding one mechanism solves and estimates with (kept per model)."""
    from vsa_ros.paths import config_file
    return one_joint_model(load_description(config_file('joint.yaml')), joint, inertia_kg_m2)


#: Per joint beside its mechanism: the inertia of its link about the axis [kg·m²].
INERTIA_PARAM = 'motion.inertia_kg_m2'


def joint_prefixes(description) -> dict[str, str]:
    """Each joint's prefix of its own parameters: its topic folder and a dot ('' where
    the joint's topics are the namespace's: the single joint's plain `scale.*`)."""
    return {name: f'{folder}.' if (folder := description.joint_topic(name, '').strip('/'))
            else '' for name in description.joint_names}


def mechanism_specs(description):
    """Every joint's mechanism parameters (MECHANISM_PARAMS and its link inertia) under
    its prefix (`joint_prefixes`), defaults its mechanism file's and the description's
    radius, range, link: a node's parameter files (mechanism.yaml, calibrated.yaml)
    override them, for any description as for the single joint."""
    from vsa_ros.description.description import PLANES
    from vsa_ros.model.params import MECHANISM_PARAMS, mechanism_values
    from vsa_ros.params import float_spec
    prefixes, specs = joint_prefixes(description), []
    for finger in description.fingers:
        for joint, name in zip(finger.joints, finger.joint_names, strict=True):
            values = {**mechanism_values(mechanism_file(description, joint.mechanism)),
                      'joint.radius_m': joint.radius_m, 'joint.limit_rad': joint.limit_rad,
                      'link.mass_kg': joint.mass_kg, 'link.com_m': joint.com_m,
                      'link.gravity_m_per_s2': 9.81 * PLANES[finger.plane]}
            specs += [dataclasses.replace(s, name=prefixes[name] + s.name,
                                          default=type(s.default)(values[s.name]))
                      for s in MECHANISM_PARAMS]
            specs.append(float_spec(prefixes[name] + INERTIA_PARAM, joint.axis_inertia_kg_m2,
                            f'{name}: link inertia about its axis', 'kg*m^2', 1e-9, 1.0))
    return tuple(specs)


def joint_values(description, values: Mapping[str, object], joint: str) -> dict[str, object]:
    """One joint's mechanism values (unprefixed) from a node's `mechanism_specs` values."""
    from vsa_ros.model.params import MECHANISM_PARAMS
    prefix = joint_prefixes(description)[joint]
    return {s.name: values[prefix + s.name] for s in MECHANISM_PARAMS} | \
        {INERTIA_PARAM: values[prefix + INERTIA_PARAM]}


def model_of_values(description: Description, values: Mapping[str, object]) -> CoupledModel:
    """What a node believes: every joint built from its mechanism parameters
    (`model.params.mechanism_specs` values: its mechanism, radius, range, link, inertia),
    the description's routing and names.

    Raises:
        ParameterError: naming the (prefixed) parameter that is wrong.
    """
    from vsa_ros.model.params import build_joint
    from vsa_ros.params import ParameterError
    prefixes, joints, fingers = joint_prefixes(description), [], []
    for finger in description.fingers:
        specs = []
        for spec, name in zip(finger.joints, finger.joint_names, strict=True):
            values_j = joint_values(description, values, name)
            try:
                model = build_joint(values_j)
            except ParameterError as exc:
                raise ParameterError(prefixes[name] + exc.name, exc.value,
                                     str(exc).split(': ', 1)[1]) from exc
            joints.append(model)
            specs.append(_standing_for(spec, model, float(values_j[INERTIA_PARAM])))
        fingers.append(dataclasses.replace(finger, joints=tuple(specs)))
    return CoupledModel(dataclasses.replace(description, fingers=tuple(fingers)), joints)


def model_from_file(path, routing: str = '', fingers: list[str] | None = None) -> CoupledModel:
    """`build_model(load_description(path, routing, fingers=fingers))`."""
    return build_model(load_description(path, routing, fingers=fingers))


@functools.lru_cache(maxsize=8)
def believed_model(path: str, routing: str = '', fingers: tuple[str, ...] | None = None,
                   param_files: tuple[str, ...] = ()) -> CoupledModel:
    """A description (its `fingers` only, when named) as its commander believes it: its
    mechanism files' curves, the description's radii, links and limits, then each
    parameter file (mechanism.yaml, a calibrated.yaml) on top, as the commander reads
    them.

    Raises:
        FileNotFoundError, DescriptionError, ParameterError: naming what is wrong.
    """
    from vsa_ros.params import node_file_values, node_name
    description = load_description(path, routing, fingers=fingers and list(fingers))
    values = {s.name: s.default for s in mechanism_specs(description)}
    node = node_name(description.nodes['commander'][-1])
    for file in param_files:
        values.update({k: v for k, v in node_file_values(file, ('**', node)).items()
                       if k in values})
    return model_of_values(description, values)


def build_true_model(description: Description, truth_file: str = '') -> CoupledModel:
    """The model a simulation runs: `truth_file`'s when one is named (the same joints and
    motors, other mechanisms), else the description's own.

    Raises:
        ParameterError: naming truth_file and what is wrong or differs.
    """
    from vsa_ros.params import ParameterError
    if not truth_file:
        return build_model(description)
    try:
        truth = build_model(load_description(truth_file, description.routing_name))
    except (ModelError, OSError) as exc:
        raise ParameterError('truth_file', truth_file, str(exc)) from exc
    for what in ('joint_names', 'cable_names'):
        if getattr(truth, what) != getattr(description, what):
            raise ParameterError('truth_file', truth_file,
                                 f'its {what} {getattr(truth, what)} are not those of '
                                 f'{description.source} ({getattr(description, what)})')
    return truth
