"""sim_plant's parameters (its true mechanism, physics, pots, faults; the simulated
motors the hand's sim shares) and the plant built from them."""

from __future__ import annotations

from collections.abc import Mapping
import math

from vsa_ros.model.antagonistic import AntagonisticJoint
from vsa_ros.model.params import mechanism_values
from vsa_ros.params import check_known, node_file_values, ParameterError, ParamSpec, Value
from vsa_ros.params import float_spec as _f
from vsa_ros.sim.plant import (
    Faults,
    JointDynamics,
    MotorParams,
    MOTORS,
    PlantParams,
    POT_CHANNELS,
    PotChannel,
    PotParams,
)

__all__ = ['TRUTH_PARAMS', 'MOTOR_PARAMS', 'SIM_PARAMS', 'true_mechanism_values',
           'sim_truth_values', 'build_motor_params', 'build_plant', 'build_faults']


#: sim_plant's "true" mechanism, relative to the one mechanism.yaml describes (the one the
#: commander and the analysis believe): how model error is simulated (truth.* neutral: the
#: same). Friction and potentiometers have their own sim keys (dynamics.*, pot.*).
TRUTH_PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec('truth_file', '', "a mechanism file (like mechanism.yaml) of the true "
              "mechanism; '' = the believed one. The truth.* changes apply on top"),
    _f('truth.spring_rate_scale', 1.0, 'true spring rate / believed', '', 0.2, 5.0),
    _f('truth.pretension_offset_mm', 0.0, 'true pretension - believed', 'mm', -20.0, 20.0),
    _f('truth.cable_constant_scale', 1.0, 'true cable constant / believed', '', 0.05, 20.0),
    _f('truth.joint_radius_scale', 1.0, 'true joint cable radius / believed', '', 0.2, 5.0),
)

#: The simulated EPOS4s' motors (the joint's sim and the hand's).
MOTOR_PARAMS: tuple[ParamSpec, ...] = (
    _f('motor.profile_velocity_rad_s', 3.0, 'EPOS4 profile velocity at the output', 'rad/s',
       0.01, 50.0),
    _f('motor.profile_acceleration_rad_s2', 30.0, 'EPOS4 profile acceleration at the output',
       'rad/s^2', 0.1, 1e4),
    _f('motor.gear_ratio', 150.0, 'planetary gearhead ratio', '', 1.0, 1e4),
    ParamSpec('motor.encoder_counts_per_rev', 2048, 'quadrature counts per motor turn', '', 4,
              10 ** 7),
)

SIM_PARAMS: tuple[ParamSpec, ...] = TRUTH_PARAMS + (
    _f('step_s', 0.001, 'physics step', 's', 1e-4, 0.01),
    _f('publish_rate_hz', 100.0, 'rate of motor_states, pot_raw and ground truth', 'Hz', 1.0,
       1000.0),
    _f('realtime_factor', 1.0, 'simulated seconds per wall second', '', 0.1, 100.0),
    ParamSpec('publish_clock', False, 'publish /clock (run the others with use_sim_time)'),
    ParamSpec('seed', 0, 'noise seed', '', 0, 2 ** 31 - 1),
    *MOTOR_PARAMS,
    _f('dynamics.inertia_kg_m2', 2.0e-5, 'link and joint pulley inertia', 'kg*m^2', 1e-8, 1.0),
    _f('dynamics.viscous_nm_s_per_rad', 1.0e-3, 'viscous joint friction', 'N*m*s/rad', 0.0, 10.0),
    _f('dynamics.coulomb_nm', 1.0e-4, 'dry joint friction', 'N*m', 0.0, 10.0),
    _f('dynamics.hard_limit_rad', 1.45, 'mechanical stop', 'rad', 0.1, 3.1),
    _f('dynamics.slot_friction', 0.0, 'friction of the spring-pulley rollers as a fraction of '
       'the cable tension (the slot prototype bound and jammed)', '', 0.0, 1.0),
    _f('pot.noise_std_v', 0.001, 'ADC input noise (1 sigma)', 'V', 0.0, 1.0),
    ParamSpec('pot.adc_bits', 12, 'ADC resolution', 'bit', 4, 24),
    _f('pot.adc_range_v', 5.0, 'ADC full scale', 'V', 0.1, 100.0),
    *(spec for ch in POT_CHANNELS for spec in (
        _f(f'pot.{ch}.volts_per_rad', 5.0 / math.radians(300.0), f'{ch} pot gain', 'V/rad',
           -100.0, 100.0),
        _f(f'pot.{ch}.offset_v', 2.5 if ch == 'finger_joint' else 0.5,
           f'{ch} pot output at angle 0', 'V', -100.0, 100.0))),
    ParamSpec('fault.freeze_pot', '', 'channel whose ADC value freezes', '',
              choices=('',) + POT_CHANNELS),
    ParamSpec('fault.drop_motor_feedback', False, 'stop publishing motor_states'),
    ParamSpec('fault.stall_motor', '', 'motor that stops following', '', choices=('',) + MOTORS),
)


def true_mechanism_values(values: Mapping[str, Value], truth: Mapping[str, Value]
                          ) -> dict[str, Value]:
    """The sim's true mechanism: `values` (believed), or truth_file's when it names one,
    with the truth.* changes applied."""
    out = dict(values)
    if truth.get('truth_file'):
        try:
            out = mechanism_values(str(truth['truth_file']))
        except OSError as exc:
            raise ParameterError('truth_file', truth['truth_file'], str(exc)) from exc
    for key, factor in (('scale.spring_rate_n_per_mm', 'truth.spring_rate_scale'),
                        ('mechanism.cable_constant', 'truth.cable_constant_scale'),
                        ('joint.radius_m', 'truth.joint_radius_scale')):
        out[key] = float(out[key]) * float(truth[factor])
    out['mechanism.pretension'] = float(out['mechanism.pretension']) + \
        float(truth['truth.pretension_offset_mm']) / float(out['scale.unit_length_mm'])
    return out


def sim_truth_values(*param_files) -> dict[str, Value]:
    """The sim's true mechanism as sim_plant would build it from the installed
    mechanism.yaml and sim.yaml followed by `param_files` (``--params-file`` order)."""
    from vsa_ros.paths import config_file
    files = [config_file('mechanism.yaml'), config_file('sim.yaml'), *param_files]
    truth: dict[str, Value] = {s.name: s.default for s in TRUTH_PARAMS}
    for file in files:
        flat = node_file_values(file, ('**', 'sim_plant'))
        check_known(file, flat, list(truth), ('truth',))
        truth.update({k: v for k, v in flat.items() if k in truth})
    return true_mechanism_values(mechanism_values(*files), truth)


def build_motor_params(values: Mapping[str, Value]) -> MotorParams:
    """The simulated motors of MOTOR_PARAMS values."""
    return MotorParams(float(values['motor.profile_velocity_rad_s']),
                       float(values['motor.profile_acceleration_rad_s2']),
                       float(values['motor.gear_ratio']),
                       int(values['motor.encoder_counts_per_rev']))


def build_plant(joint: AntagonisticJoint, values: Mapping[str, Value]) -> PlantParams:
    if values['dynamics.hard_limit_rad'] < joint.joint_limit_rad:
        raise ParameterError('dynamics.hard_limit_rad', values['dynamics.hard_limit_rad'],
                             f'the stop must lie beyond joint.limit_rad={joint.joint_limit_rad}')
    pots = PotParams(
        **{ch: PotChannel(float(values[f'pot.{ch}.volts_per_rad']),
                          float(values[f'pot.{ch}.offset_v'])) for ch in POT_CHANNELS},
        noise_std_v=float(values['pot.noise_std_v']), adc_bits=int(values['pot.adc_bits']),
        adc_range_v=float(values['pot.adc_range_v']))
    return PlantParams(
        joint=joint,
        dynamics=JointDynamics(float(values['dynamics.inertia_kg_m2']),
                               float(values['dynamics.viscous_nm_s_per_rad']),
                               float(values['dynamics.coulomb_nm']),
                               float(values['dynamics.hard_limit_rad'])),
        motors=build_motor_params(values),
        pots=pots, step_s=float(values['step_s']),
        slot_friction=float(values['dynamics.slot_friction']))


def build_faults(values: Mapping[str, Value]) -> Faults:
    return Faults(str(values['fault.freeze_pot']), bool(values['fault.drop_motor_feedback']),
                  str(values['fault.stall_motor']))
