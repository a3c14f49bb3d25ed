"""The plant factory: which plants there are, the parameters each takes, and the plant,
its pots' ADC and what its truth differs in, built from a node's parameter values. The one
place that knows the plants apart (the node over them does not). No ROS.

- ``analytic``: the single joint's own physics (`sim.plant`), N = 1 only; its mechanism
  parameters (mechanism.yaml) with the truth.* changes, its dynamics, each pot's gain and
  offset (sim.yaml).
- ``mujoco``: MuJoCo (`sim.mujoco_plant`), any description; its truth a description of
  the same joints and motors (truth_file), the object on its stand.
"""

from __future__ import annotations

from collections.abc import Mapping
import dataclasses

from vsa_ros.description.description import Description, PLANTS
from vsa_ros.params import float_spec as _f
from vsa_ros.params import ParamSpec, Value
from vsa_ros.sensing.params import pot_offsets, POT_VOLTS_PER_RAD
from vsa_ros.sim.params import (
    ANALYTIC_PARAMS,
    build_dynamics,
    build_motor_params,
    MUJOCO_PARAMS,
    TRUTH_PARAMS,
)
from vsa_ros.sim.plant_interface import Plant
from vsa_ros.sim.pots import PotAdc

__all__ = ['BuiltPlant', 'plant_specs', 'build_plant', 'true_model']


@dataclasses.dataclass(frozen=True)
class BuiltPlant:
    """A plant, its pots' ADC, and how its truth differs from what is believed (words)."""

    plant: Plant
    adc: PotAdc
    model_error: str = ''


def plant_specs(kind: str, description: Description) -> tuple[ParamSpec, ...]:
    """The parameters of a plant node of `kind` beside the common ones
    (`sim.params.PLANT_PARAMS`): its own, each pot's gain and offset, the faults."""
    from vsa_ros.sim.params import fault_specs
    pots = tuple(spec for ch, offset in zip(description.pot_channels, pot_offsets(description),
                                            strict=True) for spec in (
        _f(f'pot.{ch}.volts_per_rad', POT_VOLTS_PER_RAD, f'{ch} pot gain', 'V/rad', -100.0,
           100.0),
        _f(f'pot.{ch}.offset_v', offset, f'{ch} pot output at angle 0', 'V', -100.0, 100.0)))
    if kind == 'analytic':
        from vsa_ros.model.build import mechanism_specs
        own = ANALYTIC_PARAMS + mechanism_specs(description)
    else:
        own = MUJOCO_PARAMS
    return own + pots + fault_specs(description)


def build_plant(kind: str, description: Description, values: Mapping[str, Value]
                ) -> BuiltPlant:
    """The plant of a node's values.

    Raises:
        ParameterError: naming the parameter (or hand_file, truth_file) that is wrong.
    """
    most = PLANTS[kind]
    if most is not None and len(description.joint_names) > most:
        from vsa_ros.params import ParameterError
        raise ParameterError('plant', kind, f'simulates {most} joint(s), not '
                             f'{len(description.joint_names)} ({description.source}): '
                             'give plant:=mujoco')
    motors = build_motor_params(values)
    channels = description.pot_channels
    adc = PotAdc(channels, [float(values[f'pot.{ch}.volts_per_rad']) for ch in channels],
                 [float(values[f'pot.{ch}.offset_v']) for ch in channels],
                 noise_std_v=float(values['pot.noise_std_v']),
                 adc_bits=int(values['pot.adc_bits']),
                 adc_range_v=float(values['pot.adc_range_v']), seed=int(values['seed']))
    if kind == 'analytic':
        return _analytic(description, values, motors, adc)
    from vsa_ros.model.build import build_true_model
    from vsa_ros.sim.mujoco_plant import MujocoPlant
    truth = build_true_model(description, str(values['truth_file']))
    return BuiltPlant(MujocoPlant(truth, motors, with_object=bool(values['with_object'])), adc,
                      f'the true mechanisms of {values["truth_file"]}' if values['truth_file']
                      else '')


def _analytic(description, values, motors, adc: PotAdc) -> BuiltPlant:
    """The one joint with its true mechanism (its own values with the truth.* changes)."""
    from vsa_ros.model.build import joint_values, one_joint_model
    from vsa_ros.model.params import build_joint
    from vsa_ros.sim.params import true_mechanism_values
    from vsa_ros.sim.plant import AnalyticPlant, PlantParams
    believed = joint_values(description, values, description.joint_names[0])
    true = build_joint(true_mechanism_values(believed, values))
    dynamics = build_dynamics(values, true.joint_limit_rad)
    params = PlantParams(true, dynamics, motors, float(values['step_s']),
                         float(values['dynamics.slot_friction']))
    changed = ', '.join(f'{s.name}={values[s.name]}' for s in TRUTH_PARAMS
                        if values[s.name] != s.default)
    return BuiltPlant(
        AnalyticPlant(params, one_joint_model(description, true, dynamics.inertia_kg_m2)),
        adc, changed)


def true_model(kind: str, description: Description, param_files=()):
    """The coupled model a plant of `kind` would run with these parameter files (after its
    node's own, in ``--params-file`` order), without starting it: the truth an offline
    experiment reads."""
    from vsa_ros.params import node_file_values, node_name
    from vsa_ros.paths import config_file
    from vsa_ros.sim.params import PLANT_PARAMS
    node = node_name(description.nodes['plant'][-1])
    values = {s.name: s.default for s in PLANT_PARAMS + plant_specs(kind, description)}
    for path in (*map(config_file, description.nodes['plant']), *param_files):
        values.update({k: v for k, v in node_file_values(path, ('**', node)).items()
                       if k in values})
    return build_plant(kind, description, values).plant.truth
