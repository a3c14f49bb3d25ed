"""The plant node's parameters: those of every plant (rates, clock, motors, the ADC, the
stiffness probes, faults over the description's names) and each plant's own
(`plant_specs`: the analytic joint's true mechanism and dynamics, MuJoCo's truth
description and object), and the true mechanism of the analytic joint's truth.* changes."""

from __future__ import annotations

from collections.abc import Mapping

from vsa_ros.description.params import DESCRIPTION_PARAMS
from vsa_ros.model.params import mechanism_values
from vsa_ros.params import check_known, node_file_values, ParameterError, ParamSpec, Value
from vsa_ros.params import float_spec as _f
from vsa_ros.sim.motors import MotorParams
from vsa_ros.sim.plant import JointDynamics

__all__ = ['TRUTH_PARAMS', 'MOTOR_PARAMS', 'PLANT_PARAMS', 'ANALYTIC_PARAMS', 'MUJOCO_PARAMS',
           'FAULT_PARAMS', 'fault_specs', 'true_mechanism_values', 'sim_truth_values',
           'build_motor_params', 'build_dynamics']


#: The analytic joint's "true" mechanism, relative to the one it is told (mechanism.yaml,
#: the one the commander and the analysis believe): how model error is simulated (truth.*
#: neutral: the same). Friction and potentiometers have their own keys (dynamics.*, pot.*).
TRUTH_PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec('truth_file', '', "a mechanism file (like mechanism.yaml) of the true "
              "mechanism; '' = the believed one. The truth.* changes apply on top"),
    _f('truth.spring_rate_scale', 1.0, 'true spring rate / believed', '', 0.2, 5.0),
    _f('truth.pretension_offset_mm', 0.0, 'true pretension - believed', 'mm', -20.0, 20.0),
    _f('truth.cable_constant_scale', 1.0, 'true cable constant / believed', '', 0.05, 20.0),
    _f('truth.joint_radius_scale', 1.0, 'true joint cable radius / believed', '', 0.2, 5.0),
)

#: The simulated EPOS4s' motors (every plant's).
MOTOR_PARAMS: tuple[ParamSpec, ...] = (
    _f('motor.profile_velocity_rad_s', 3.0, 'EPOS4 profile velocity at the output', 'rad/s',
       0.01, 50.0),
    _f('motor.profile_acceleration_rad_s2', 30.0, 'EPOS4 profile acceleration at the output',
       'rad/s^2', 0.1, 1e4),
    _f('motor.gear_ratio', 150.0, 'planetary gearhead ratio', '', 1.0, 1e4),
    ParamSpec('motor.encoder_counts_per_rev', 2048, 'quantisation counts per motor turn', '', 4,
              10 ** 7),
)

#: Every plant node's, whatever its plant.
PLANT_PARAMS: tuple[ParamSpec, ...] = DESCRIPTION_PARAMS + (
    ParamSpec('plant', '', "the simulation: analytic (the single joint's own physics) or "
              "mujoco ('': the description's)", choices=('', 'analytic', 'mujoco')),
    _f('publish_rate_hz', 100.0, 'rate of motor_states, pot_raw and ground truth', 'Hz', 1.0,
       1000.0),
    _f('realtime_factor', 1.0, 'simulated seconds per wall second', '', 0.1, 100.0),
    ParamSpec('publish_clock', False, 'publish /clock (run the others with use_sim_time)'),
    ParamSpec('seed', 0, 'noise seed', '', 0, 2 ** 31 - 1),
    *MOTOR_PARAMS,
    _f('pot.noise_std_v', 0.001, 'ADC input noise (1 sigma)', 'V', 0.0, 1.0),
    ParamSpec('pot.adc_bits', 12, 'ADC resolution', 'bit', 4, 24),
    _f('pot.adc_range_v', 5.0, 'ADC full scale', 'V', 0.1, 100.0),
    _f('stiffness_probe_nm', 0.005, 'torque of the sim/measure_stiffness pushes', 'N*m', 1e-5,
       1.0),
    _f('stiffness_probe_rad', 0.001, 'joint displacement of the sim/restoring_stiffness probe',
       'rad', 1e-6, 0.05),
    ParamSpec('fault.drop_motor_feedback', False, 'stop publishing motor_states'),
)

#: The analytic joint's own: its truth, its step and dynamics (its mechanism parameters
#: are declared per joint: `model.params.mechanism_specs`).
ANALYTIC_PARAMS: tuple[ParamSpec, ...] = TRUTH_PARAMS + (
    _f('step_s', 0.001, 'physics step', 's', 1e-4, 0.01),
    _f('dynamics.inertia_kg_m2', 2.0e-5, 'link and joint pulley inertia', 'kg*m^2', 1e-8, 1.0),
    _f('dynamics.viscous_nm_s_per_rad', 1.0e-3, 'viscous joint friction', 'N*m*s/rad', 0.0, 10.0),
    _f('dynamics.coulomb_nm', 1.0e-4, 'dry joint friction', 'N*m', 0.0, 10.0),
    _f('dynamics.hard_limit_rad', 1.45, 'mechanical stop', 'rad', 0.1, 3.1),
    _f('dynamics.slot_friction', 0.0, 'friction of the spring-pulley rollers as a fraction of '
       'the cable tension (the slot prototype bound and jammed)', '', 0.0, 1.0),
)

#: MuJoCo's own: its truth, the object.
MUJOCO_PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec('truth_file', '', "a description of the same joints and motors whose "
              "mechanisms, radii and links are the true ones (model error; "
              "vsa_ros.sim.truth.write_truth_description); '' = hand_file itself"),
    ParamSpec('with_object', True, 'put the object to grasp on its stand'),
)

#: Switchable at run time (ros2 param set).
FAULT_PARAMS = ('fault.freeze_pot', 'fault.drop_motor_feedback', 'fault.stall_motor',
                'fault.drop_finger')


def fault_specs(description) -> tuple[ParamSpec, ...]:
    """The faults over a description's names: a frozen pot, a stalled motor, a finger whose
    motor_states and pots go silent ('' = none)."""
    return (
        ParamSpec('fault.freeze_pot', '', 'channel whose ADC value freezes', '',
                  choices=('', *description.pot_channels)),
        ParamSpec('fault.stall_motor', '', 'motor that stops following', '',
                  choices=('', *description.cable_names)),
        ParamSpec('fault.drop_finger', '', 'finger whose motor_states and pots stop', '',
                  choices=('', *(f.name for f in description.fingers))))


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


def build_dynamics(values: Mapping[str, Value], joint_limit_rad: float) -> JointDynamics:
    """The analytic joint's link dynamics (`dynamics.*`).

    Raises:
        ParameterError: the mechanical stop inside the joint's range.
    """
    if values['dynamics.hard_limit_rad'] < joint_limit_rad:
        raise ParameterError('dynamics.hard_limit_rad', values['dynamics.hard_limit_rad'],
                             f'the stop must lie beyond joint.limit_rad={joint_limit_rad}')
    return JointDynamics(float(values['dynamics.inertia_kg_m2']),
                         float(values['dynamics.viscous_nm_s_per_rad']),
                         float(values['dynamics.coulomb_nm']),
                         float(values['dynamics.hard_limit_rad']))
