"""The hand nodes' parameters (which description; the hand's sim, pots and commander)
and what is built from them beside the hand's models (`hand.build`)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from vsa_ros.control.params import build_motion_limits, COMMANDER_PARAMS
from vsa_ros.control.trajectory import MotionLimits
from vsa_ros.description.description import Description
from vsa_ros.params import float_spec as _f
from vsa_ros.params import node_file_values, ParameterError, ParamSpec, Value
from vsa_ros.sensing.params import (
    calibration_specs,
    HAND_POT_OFFSET_V,
    POT_SENSOR_PARAMS,
    POT_VOLTS_PER_RAD,
)
from vsa_ros.sim.params import MOTOR_PARAMS

__all__ = ['HAND_PARAMS', 'HAND_SIM_PARAMS', 'POTS_PARAMS', 'pot_channel_specs',
           'HAND_COMMANDER_PARAMS', 'mechanism_specs', 'hand_file_values',
           'hand_motion_limits']


#: Which hand the hand nodes build (config/hand.yaml; msg_docs/hand.md).
HAND_PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec('hand_file', '', "the hand description ('': the installed config/hand.yaml)"),
    ParamSpec('routing', '', "cable routing of hand_file to use ('': the file's own)"),
)

HAND_SIM_PARAMS: tuple[ParamSpec, ...] = HAND_PARAMS + (
    ParamSpec('truth_file', '', "a description of the same joints and motors whose "
              "mechanisms, radii and links are the true ones (model error; "
              "vsa_ros.sim.truth.write_truth_description); '' = hand_file itself"),
    _f('publish_rate_hz', 100.0, 'rate of motor_states, joint_states and ground truth', 'Hz',
       1.0, 1000.0),
    _f('realtime_factor', 1.0, 'simulated seconds per wall second', '', 0.1, 100.0),
    ParamSpec('publish_clock', False, 'publish /clock from the physics (run the others with '
              'use_sim_time)'),
    ParamSpec('with_object', True, 'put the object to grasp on its stand'),
    ParamSpec('seed', 0, 'sensor noise seed', '', 0, 2 ** 31 - 1),
    *MOTOR_PARAMS,
    _f('pot.noise_std_v', 0.001, 'ADC input noise of every pot (1 sigma)', 'V', 0.0, 1.0),
    ParamSpec('pot.adc_bits', 12, 'ADC resolution', 'bit', 4, 24),
    _f('pot.volts_per_rad', POT_VOLTS_PER_RAD, 'gain of every pot', 'V/rad', 0.01, 100.0),
    _f('stiffness_probe_nm', 0.005, 'torque of the sim/measure_stiffness pushes', 'N*m', 1e-5,
       1.0),
    _f('stiffness_probe_rad', 0.001, 'joint displacement of the sim/restoring_stiffness probe',
       'rad', 1e-6, 0.05),
    ParamSpec('fault.stall_motor', '', "motor that stops following ('' = none; a motor name "
              "such as index_pip_upper)"),
    ParamSpec('fault.drop_finger', '', "finger whose motor_states and joint_states stop "
              "('' = none)"),
)

#: pot_sensor / hand_pots without the channels' calibrations (`pot_channel_specs`).
POTS_PARAMS: tuple[ParamSpec, ...] = HAND_PARAMS + tuple(
    s for s in POT_SENSOR_PARAMS if '.' not in s.name)


def pot_channel_specs(description: Description, analytic: bool
                      ) -> tuple[ParamSpec, ...]:
    """Every channel's calibration (`<channel>.volts_a` ...), with the defaults of the sim
    that feeds it: the single joint's own (`analytic`: 0.5 V at lever angle 0, 2.5 V at
    q = 0) or MuJoCo's (2.5 V at 0 rad); 300° across 5 V; a joint's angle band its limit
    plus 0.1 rad (the single joint's ±1.5 rad), a lever's -0.05 ... 2 rad; IIO channel
    numbers in order."""
    limits = {name: j.limit_rad for f in description.fingers
              for j, name in zip(f.joints, f.joint_names, strict=True)}
    specs: list[ParamSpec] = []
    for index, ch in enumerate(description.pot_channels):
        if analytic:
            specs += calibration_specs(ch, 2.5 if ch in limits else 0.5,
                                       *((-1.5, 1.5) if ch in limits else (-0.05, 2.0)),
                                       iio_index=index)
            continue
        band = (-limits[ch] - 0.1, limits[ch] + 0.1) if ch in limits else (-0.05, 2.0)
        specs += calibration_specs(ch, HAND_POT_OFFSET_V, *band, iio_index=index)
    return tuple(specs)


#: Every commander's: which description, then how it commands (`mechanism_specs` adds
#: the single joint's mechanism for a one-joint description).
HAND_COMMANDER_PARAMS: tuple[ParamSpec, ...] = HAND_PARAMS + COMMANDER_PARAMS


def mechanism_specs(description: Description) -> tuple[ParamSpec, ...]:
    """For a one-joint description, the single joint's mechanism parameters
    (MECHANISM_PARAMS), their defaults its mechanism file's and its joint's radius, range
    and link, so that a node's parameter files (mechanism.yaml, calibrated.yaml) override
    them as they do on the single joint; none for more joints (their mechanism files)."""
    import dataclasses

    from vsa_ros.description.description import mechanism_file, PLANES
    from vsa_ros.model.params import MECHANISM_PARAMS, mechanism_values
    if len(description.joint_names) != 1:
        return ()
    finger = description.fingers[0]
    joint = finger.joints[0]
    values = {**mechanism_values(mechanism_file(description, joint.mechanism)),
              'joint.radius_m': joint.radius_m, 'joint.limit_rad': joint.limit_rad,
              'link.mass_kg': joint.mass_kg, 'link.com_m': joint.com_m,
              'link.gravity_m_per_s2': 9.81 * PLANES[finger.plane]}
    return tuple(dataclasses.replace(s, default=type(s.default)(values[s.name]))
                 for s in MECHANISM_PARAMS)


def hand_file_values(values: Mapping[str, Value], default: str = 'hand.yaml'
                     ) -> tuple[Path, str]:
    """(description path, routing) of HAND_PARAMS values (hand_file '': `default` of the
    installed config/).

    Raises:
        ParameterError: hand_file does not exist.
    """
    from vsa_ros.paths import config_file
    name = str(values['hand_file'])
    path = Path(name) if name else config_file(default)
    if not path.is_file():
        raise ParameterError('hand_file', name, 'no such file')
    return path, str(values['routing'])


def hand_motion_limits(path=None) -> MotionLimits:
    """`build_motion_limits` of a hand_commander parameter file (default: the
    installed config/hand_commander.yaml): what a client plans with so that the
    commander accepts its motions."""
    from vsa_ros.paths import config_file
    flat = node_file_values(path or config_file('hand_commander.yaml'), ('hand_commander',))
    return build_motion_limits({s.name: flat.get(s.name, s.default)
                                for s in HAND_COMMANDER_PARAMS})
