"""Node parameters as data: name, default, range, unit, description; plus builders.

`nodes/_ros.py` turns each `ParamSpec` into a ROS parameter declaration with a
descriptor (rclpy then rejects an out-of-range override at declare time, naming it). The
builders here turn the declared values into the pure objects the nodes use and check
the rules no single range can express, raising `ParameterError` naming the parameter.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
import dataclasses
import math
from pathlib import Path

from vsa_ros.control.commander import CommanderConfig
from vsa_ros.control.trajectory import MotionLimits
from vsa_ros.model.antagonistic import AntagonisticJoint, LinkParams
from vsa_ros.model.curve import CONTROL_SWEEP_POINTS, MechanismCurve
from vsa_ros.model.errors import ModelError
from vsa_ros.model.friction import Friction
from vsa_ros.model.geometry import BUILT_LEVER, GEOMETRY_KEYS, LeverGeometry
from vsa_ros.model.scaling import PhysicalScale
from vsa_ros.sensing.potentiometer import Calibration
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

__all__ = ['ParamSpec', 'ParameterError', 'MECHANISM_PARAMS', 'COMMANDER_PARAMS', 'SIM_PARAMS',
           'POT_SENSOR_PARAMS', 'RECORDER_PARAMS', 'FOXGLOVE_BRIDGE_PARAMS', 'JOINT_TOPICS',
           'EPOS4_DRIVER_PARAMS', 'analog_wiring',
           'declare_epos4_driver', 'epos4_driver_values', 'build_bus_configs', 'check_bus_plan',
           'joint_from_yaml', 'build_joint', 'mechanism_values', 'true_mechanism_values',
           'sim_truth_values',
           'TRUTH_PARAMS',
           'build_commander_config', 'build_motion_limits', 'build_plant', 'build_faults',
           'build_calibrations', 'HAND_POTS_PARAMS', 'hand_pot_channel_specs',
           'HAND_POT_OFFSET_V', 'POT_VOLTS_PER_RAD', 'build_hand_motion_limits',
           'hand_motion_limits']

Value = float | int | str | bool | list[str]


class ParameterError(ValueError):
    """A parameter value breaks a rule; names the parameter and the value."""

    def __init__(self, name: str, value: object, reason: str) -> None:
        self.name, self.value = name, value
        super().__init__(f'parameter {name}={value!r}: {reason}')


@dataclasses.dataclass(frozen=True)
class ParamSpec:
    """One parameter. `low`/`high` bound numbers; `choices` bound strings."""

    name: str
    default: Value
    description: str
    unit: str = ''
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] = ()

    def check(self, value: Value) -> None:
        """Raise `ParameterError` when `value` is outside the spec."""
        if isinstance(self.default, list):
            if not (isinstance(value, list) and all(isinstance(v, str) for v in value)):
                raise ParameterError(self.name, value, 'must be a list of strings')
            return
        if isinstance(self.default, bool) or isinstance(self.default, str):
            if type(value) is not type(self.default):
                raise ParameterError(self.name, value, f'must be a {type(self.default).__name__}')
            if self.choices and value not in self.choices:
                raise ParameterError(self.name, value, f'must be one of {list(self.choices)}')
            return
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParameterError(self.name, value, 'must be a number')
        if isinstance(value, float) and not math.isfinite(value):
            raise ParameterError(self.name, value, 'must be finite')
        if (self.low is not None and value < self.low) or \
                (self.high is not None and value > self.high):
            raise ParameterError(self.name, value, f'must lie in [{self.low}, {self.high}]'
                                 + (f' {self.unit}' if self.unit else ''))


def _f(name: str, default: float, description: str, unit: str, low: float,
       high: float) -> ParamSpec:
    return ParamSpec(name, float(default), description, unit, float(low), float(high))


_GEOMETRY_DOC = {
    'motor_radius': ('R_M, motor pulley radius', 0.01, 2.0),
    'spring_radius': ('R_S, spring (lever) pulley radius', 0.01, 2.0),
    'guide_radius': ('R_G, guide pulley radius', 0.01, 2.0),
    'lever_length': ('R_i, motor pulley centre to spring pulley centre', 0.01, 5.0),
    'spring_length': ('L_0, spring free length', 0.01, 5.0),
    'theta_i_deg': ('theta_i, lever angle from the x axis at zero stiffness [deg]', 0.1, 179.9),
    'spring_constant': ('K_s, spring rate (dimensionless)', 1e-3, 1e3),
    'pretension': ('L_i, spring pre-extension at zero stiffness', 0.0, 1.0),
    'cable_constant': ('K_c, cable stiffness (dimensionless)', 1.0, 1e7),
}

MECHANISM_PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec('mechanism.kind', 'lever', 'lever (constant radius) or slot (variable-radius '
              'path)', choices=('lever', 'slot')),
    ParamSpec('mechanism.path_file', '', 'slot: path CSV (vsa-design plot --mechanism slot); '
              "'' = generate it from the geometry at start"),
) + tuple(
    _f(f'mechanism.{key}', getattr(BUILT_LEVER, key), text + ' (model units)', 'unit', lo, hi)
    for key, (text, lo, hi) in _GEOMETRY_DOC.items()) + (
    _f('scale.unit_length_mm', 50.0, 'length of one model unit', 'mm', 1.0, 1000.0),
    _f('scale.spring_rate_n_per_mm', 1.892, 'rate of the real spring (all in parallel)', 'N/mm',
       1e-3, 1e3),
    _f('joint.radius_m', 0.02, 'cable radius at the joint', 'm', 1e-3, 0.2),
    _f('joint.limit_rad', 1.309, 'largest |position| a setpoint may ask', 'rad', 0.01, 1.5),
    _f('joint.max_lever_angle_deg', 80.0, 'largest lever angle the commander asks', 'deg',
       1.0, 120.0),
    _f('link.mass_kg', 0.02, 'finger link mass', 'kg', 0.0, 10.0),
    _f('link.com_m', 0.025, 'joint axis to the link centre of mass', 'm', 0.0, 1.0),
    _f('link.gravity_m_per_s2', 9.81, 'gravity (0 for a horizontal joint)', 'm/s^2', 0.0, 20.0),
    _f('friction.coulomb_nm', 0.0, 'dry friction at the joint (static torque band)', 'N*m',
       0.0, 1.0),
    _f('friction.tension_ratio', 0.0, 'dry friction of the lever pivots / slot rollers per N '
       'of cable tension, reflected to the joint', '', 0.0, 0.5),
    _f('friction.viscous_nm_s_per_rad', 0.0, 'viscous friction at the joint', 'N*m*s/rad',
       0.0, 1.0),
)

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

COMMANDER_PARAMS: tuple[ParamSpec, ...] = (
    _f('rate_hz', 100.0, 'control loop rate', 'Hz', 1.0, 1000.0),
    _f('max_motor_speed_rad_s', 2.0, 'rate limit of each motor target', 'rad/s', 0.01, 20.0),
    _f('joint_state_timeout_s', 0.5, 'joint_states older than this: hold', 's', 0.01, 10.0),
    _f('motor_state_timeout_s', 0.5, 'motor_states older than this: hold', 's', 0.01, 10.0),
    _f('tracking_error_limit_rad', 0.3, 'motor tracking error that counts as not following',
       'rad', 1e-3, 10.0),
    _f('tracking_timeout_s', 1.0, 'how long a tracking error may last before a fault', 's',
       0.01, 10.0),
    _f('initial_stiffness_nm_per_rad', 0.3, 'stiffness held until the first setpoint',
       'N*m/rad', 1e-4, 100.0),
    _f('initial_position_rad', 0.0, 'position held until the first setpoint', 'rad', -1.5, 1.5),
    _f('diagnostics_period_s', 1.0, 'period of the /diagnostics status', 's', 0.05, 60.0),
    _f('motion.max_motor_speed_rad_s', 3.0, 'a trajectory needing a faster motor is rejected',
       'rad/s', 0.01, 100.0),
    ParamSpec('motion.feedforward', True, "add the torque the link's dynamics need along a "
              'trajectory (inertia, damping, dry friction)'),
    _f('motion.inertia_kg_m2', 2.0e-5, 'link inertia for the feed-forward', 'kg*m^2', 0.0, 1.0),
    _f('motion.viscous_nm_s_per_rad', 1.0e-3, 'viscous friction for the feed-forward',
       'N*m*s/rad', 0.0, 10.0),
    _f('motion.coulomb_nm', 1.0e-4, 'dry friction for the feed-forward', 'N*m', 0.0, 10.0),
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



#: A 300° pot across 5 V.
POT_VOLTS_PER_RAD = 5.0 / math.radians(300.0)
#: What every pot of the simulated hand reads at 0 rad (hand_pots' default calibration).
HAND_POT_OFFSET_V = 2.5


def _calibration_specs(ch: str, v0: float | None = None, low: float | None = None,
                       high: float | None = None, iio_index: int | None = None
                       ) -> tuple[ParamSpec, ...]:
    """A channel's calibration (defaults: the single joint's pots; v0 [V] at 0 rad, the
    angle band low ... high [rad])."""
    gain = POT_VOLTS_PER_RAD
    joint = ch == 'finger_joint'
    v0 = (2.5 if joint else 0.5) if v0 is None else v0
    low = (-1.5 if joint else -0.05) if low is None else low
    high = (1.5 if joint else 2.0) if high is None else high
    iio_index = POT_CHANNELS.index(ch) if iio_index is None else iio_index
    return (
        _f(f'{ch}.volts_a', v0, f'{ch} calibration: reading at angle_a_rad', 'V', -100, 100),
        _f(f'{ch}.angle_a_rad', 0.0, f'{ch} calibration: first known angle', 'rad', -7, 7),
        _f(f'{ch}.volts_b', v0 + gain, f'{ch} calibration: reading at angle_b_rad', 'V',
           -100, 100),
        _f(f'{ch}.angle_b_rad', 1.0, f'{ch} calibration: second known angle', 'rad', -7, 7),
        _f(f'{ch}.min_v', 0.05, f'{ch} lowest plausible reading', 'V', -100, 100),
        _f(f'{ch}.max_v', 4.95, f'{ch} highest plausible reading', 'V', -100, 100),
        _f(f'{ch}.min_rad', low, f'{ch} lowest plausible angle', 'rad', -7, 7),
        _f(f'{ch}.max_rad', high, f'{ch} highest plausible angle', 'rad', -7, 7),
        ParamSpec(f'{ch}.iio_index', iio_index, f'{ch} IIO channel number', '', 0, 63),
    )


POT_SENSOR_PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec('source', 'topic', 'where volts come from: pot_raw/<channel> topics or Linux IIO',
              choices=('topic', 'iio')),
    _f('rate_hz', 100.0, 'joint_states publish (and IIO poll) rate', 'Hz', 1.0, 2000.0),
    ParamSpec('median_window', 5, 'median filter length (odd; 1 = off)', 'samples', 1, 101),
    _f('lowpass_cutoff_hz', 20.0, 'first-order low-pass cut-off (0 = off)', 'Hz', 0.0, 1000.0),
    _f('freeze_timeout_s', 0.5, 'unchanged raw value for this long = fault (0 = off)', 's',
       0.0, 60.0),
    _f('sample_timeout_s', 0.2, 'no sample for this long = channel invalid', 's', 0.005, 60.0),
    ParamSpec('iio_device', '/sys/bus/iio/devices/iio:device0', 'IIO device directory'),
    *(spec for ch in POT_CHANNELS for spec in _calibration_specs(ch)),
)


#: The joint's topics, relative to its namespace (what `vsa-bringup --record` records).
JOINT_TOPICS = ['stiffness_setpoint', 'position_setpoint', 'motor_commands', 'motor_states',
                'joint_states', 'stiffness_estimate', 'torque_estimate', 'torque_estimate_band',
                'pot_raw/lever_upper',
                'pot_raw/lever_lower', 'pot_raw/finger_joint', 'sim/external_torque',
                'sim/ground_truth', 'sim/stiffness', 'joint_trajectory', 'trajectory_desired',
                'trajectory_status', 'sim/excitation', '/diagnostics']

RECORDER_PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec('topics', list(JOINT_TOPICS), 'topics to record (relative names: in the namespace)'),
    ParamSpec('output_dir', 'bags', 'directory the bag directories are created in'),
    ParamSpec('storage', 'mcap', 'rosbag2 storage', choices=('mcap', 'sqlite3')),
    ParamSpec('experiment', 'run', 'experiment name, part of the bag name'),
    ParamSpec('metadata', [''], 'key=value pairs stored in the bag metadata (custom_data)'),
    _f('discovery_period_s', 0.5, 'how often to look for topics not seen yet', 's', 0.05, 60.0),
)


FOXGLOVE_BRIDGE_PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec('host', '127.0.0.1', 'interface the Foxglove WebSocket server binds; anything '
              'but loopback exposes the joint to the network (a warning is logged)'),
    ParamSpec('port', 8765, 'WebSocket port (0: any free port, logged)', '', 0, 65535),
    ParamSpec('topics', list(JOINT_TOPICS), 'topics served to clients (relative names: in '
              'the namespace)'),
    ParamSpec('publish_topics', ['stiffness_setpoint', 'position_setpoint', 'joint_trajectory'],
              'topics clients may publish to (checked as the commander checks them)'),
    ParamSpec('services', ['clear_faults', 'drives/enable', 'drives/disable',
                           'drives/clear_faults', 'drives/quick_stop', 'recorder/pause',
                           'recorder/split'],
              'services clients may call, once a node offers them (relative names)'),
    _f('discovery_period_s', 0.5, 'how often to look for topics and services not seen yet',
       's', 0.05, 60.0),
    _f('service_timeout_s', 5.0, 'how long a client service call may wait for the node', 's',
       0.1, 120.0),
)

#: Which hand the hand nodes build (config/hand.yaml; msg_docs/hand.md).
HAND_PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec('hand_file', '', "the hand description ('': the installed config/hand.yaml)"),
    ParamSpec('routing', '', "cable routing of hand_file to use ('': the file's own)"),
)

HAND_SIM_PARAMS: tuple[ParamSpec, ...] = HAND_PARAMS + (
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

#: hand_pots without its channels' calibrations (`hand_pot_channel_specs`).
HAND_POTS_PARAMS: tuple[ParamSpec, ...] = HAND_PARAMS + tuple(
    s for s in POT_SENSOR_PARAMS if '.' not in s.name)


def hand_pot_channel_specs(channels: Sequence[str], joints: Sequence[str],
                           joint_limit_rad: Sequence[float]) -> tuple[ParamSpec, ...]:
    """Every channel's calibration (`<channel>.volts_a` ...; pot_sensor's), with the
    defaults of the hand sim's pots (2.5 V at 0 rad, 300° across 5 V); a joint's angle band
    is its limit plus 0.1 rad, a lever's -0.05 ... 2 rad; IIO channel numbers in order."""
    limits = dict(zip(joints, joint_limit_rad, strict=True))
    specs: list[ParamSpec] = []
    for index, ch in enumerate(channels):
        band = (-limits[ch] - 0.1, limits[ch] + 0.1) if ch in limits else (-0.05, 2.0)
        specs += _calibration_specs(ch, HAND_POT_OFFSET_V, *band, iio_index=index)
    return tuple(specs)


#: The single commander's; the links' inertia comes from the hand file.
HAND_COMMANDER_PARAMS: tuple[ParamSpec, ...] = HAND_PARAMS + tuple(
    s for s in COMMANDER_PARAMS if s.name != 'motion.inertia_kg_m2')


def hand_file_values(values: Mapping[str, Value]) -> tuple[Path, str]:
    """(hand description path, routing) of HAND_PARAMS values.

    Raises:
        ParameterError: hand_file does not exist.
    """
    from vsa_ros.paths import config_file
    name = str(values['hand_file'])
    path = Path(name) if name else config_file('hand.yaml')
    if not path.is_file():
        raise ParameterError('hand_file', name, 'no such file')
    return path, str(values['routing'])


def _drive_specs(joint: str, node_id: int) -> tuple[ParamSpec, ...]:
    return (
        ParamSpec(f'{joint}.node_id', node_id, f'{joint} CANopen node id', '', 1, 127),
        ParamSpec(f'{joint}.mode', 'csp', f'{joint} operating mode: csp (cyclic synchronous '
                  'position) or ppm (profile position)', choices=('csp', 'ppm')),
        ParamSpec(f'{joint}.encoder_pulses', 512, f'{joint} encoder lines per motor turn '
                  '(0x3010:01; the drive counts 4 per line)', '', 16, 2_500_000),
        _f(f'{joint}.gear_ratio', 150.0, f'{joint} motor turns per output turn', '', 1.0, 1e4),
        ParamSpec(f'{joint}.zero_offset_inc', 0, f'{joint} drive position of our 0 (cable just '
                  'taut); applied on our side', 'inc', -2 ** 31, 2 ** 31 - 1),
        _f(f'{joint}.min_rad', -0.5, f'{joint} lowest target (also 0x607D:01)', 'rad', -100, 100),
        _f(f'{joint}.max_rad', 8.0, f'{joint} highest target (also 0x607D:02)', 'rad', -100, 100),
        _f(f'{joint}.profile_velocity_rad_s', 3.0, f'{joint} PPM speed / CSP demand rate limit',
           'rad/s', 0.01, 100.0),
        _f(f'{joint}.profile_acceleration_rad_s2', 30.0, f'{joint} PPM acceleration',
           'rad/s^2', 0.1, 1e5),
        _f(f'{joint}.quick_stop_deceleration_rad_s2', 60.0, f'{joint} quick-stop deceleration',
           'rad/s^2', 0.1, 1e5),
        _f(f'{joint}.following_error_window_rad', 0.05, f'{joint} following error limit',
           'rad', 1e-4, 10.0),
        ParamSpec(f'{joint}.heartbeat_ms', 50, f'{joint} heartbeat producer period (0x1017)',
                  'ms', 10, 10000),
        ParamSpec(f'{joint}.master_heartbeat_timeout_ms', 300, f'{joint} watches the master '
                  'heartbeat with this timeout (0x1016)', 'ms', 10, 60000),
    )


ANALOG_WIRING = {'lever_upper': 'motor_upper:1', 'finger_joint': 'motor_upper:2',
                 'lever_lower': 'motor_lower:1'}
DEFAULT_BUS, DEFAULT_DRIVES = 'can0', ['motor_upper', 'motor_lower']

EPOS4_DRIVER_PARAMS: tuple[ParamSpec, ...] = (
    ParamSpec('buses', [DEFAULT_BUS], 'names of the CAN buses; each has bus.<name>.* '
              '(interface, channel, bitrate, cycle_hz, drives)'),
    ParamSpec('master_node_id', 127, 'node id of this master (its heartbeat)', '', 1, 127),
    ParamSpec('master_heartbeat_ms', 100, 'master heartbeat period', 'ms', 10, 10000),
    _f('bus_load_limit_pct', 70.0, 'refuse a bus whose worst-case load exceeds this', '%',
       1.0, 100.0),
    _f('publish_rate_hz', 100.0, 'motor_states and pot_raw rate', 'Hz', 1.0, 1000.0),
    _f('command_timeout_s', 0.5, 'motor_commands older than this: hold and report', 's',
       0.01, 60.0),
    ParamSpec('enable_on_start', True, 'enable the drives after boot (first target = where '
              'they are)'),
    ParamSpec('auto_reset_faults', False, 'try a bounded fault reset + enable by policy'),
    ParamSpec('ignore_other_motors', False, 'a driver of part of a hand: motor_commands names '
              'that are not its drives are ignored (otherwise the command is rejected)'),
    ParamSpec('analog_channels', list(ANALOG_WIRING), 'names of the pots wired to drive '
              'analog inputs (each has analog.<name>; published as pot_raw/<name>)'),
)


def _analog_spec(channel: str) -> ParamSpec:
    return ParamSpec(f'analog.{channel}', ANALOG_WIRING.get(channel, ''),
                     f'which drive analog input reads the {channel} pot ("<drive>:<1|2>", '
                     '"" = not wired)')

#: Parameter groups a drive may not be named after.
_RESERVED_NAMES = {'bus', 'buses', 'analog', 'analog_channels', 'master_node_id',
                   'master_heartbeat_ms', 'bus_load_limit_pct', 'publish_rate_hz',
                   'command_timeout_s', 'enable_on_start', 'auto_reset_faults', 'use_sim_time',
                   'ignore_other_motors'}


def _bus_specs(bus: str) -> tuple[ParamSpec, ...]:
    drives = list(DEFAULT_DRIVES) if bus == DEFAULT_BUS else ['']
    return (
        ParamSpec(f'bus.{bus}.interface', 'socketcan', f'{bus}: python-can interface '
                  '(socketcan, pcan, virtual...)'),
        ParamSpec(f'bus.{bus}.channel', bus, f'{bus}: python-can channel'),
        ParamSpec(f'bus.{bus}.bitrate', 1000000, f'{bus}: CAN bit rate', 'bit/s', 10000,
                  1000000),
        _f(f'bus.{bus}.cycle_hz', 500.0, f'{bus}: SYNC / RPDO cycle rate', 'Hz', 1.0, 2000.0),
        ParamSpec(f'bus.{bus}.drives', drives, f'{bus}: the drives on it, by name (the names '
                  'of motor_commands / motor_states)'),
    )


def _is_identifier(name: str) -> bool:
    """Letters, digits and underscores, not starting with a digit (a name in a topic or a
    parameter group)."""
    return name.replace('_', 'a').isalnum() and not name[0].isdigit()


def declare_epos4_driver(declare: Callable[[Sequence[ParamSpec]], dict[str, Value]]
                         ) -> dict[str, Value]:
    """Declare the driver's parameters in the steps their names need: the general ones
    (with the bus and analog channel names), each bus's (with its drive names), each
    drive's, each analog channel's wiring.

    `declare` takes specs and returns their values (a node's declare_parameters, or a
    look-up in a YAML file: `epos4_driver_values`).

    Raises:
        ParameterError: a bus without drives, or a drive name that is not usable.
    """
    values = dict(declare(EPOS4_DRIVER_PARAMS))
    buses = [b for b in values['buses'] if b]
    if not buses:
        raise ParameterError('buses', values['buses'], 'name at least one bus')
    for bus in buses:
        values.update(declare(_bus_specs(bus)))
    for bus in buses:
        drives = [d for d in values[f'bus.{bus}.drives'] if d]
        if not drives:
            raise ParameterError(f'bus.{bus}.drives', values[f'bus.{bus}.drives'],
                                 'name at least one drive')
        for i, drive in enumerate(drives):
            if drive in _RESERVED_NAMES or not _is_identifier(drive):
                raise ParameterError(f'bus.{bus}.drives', drive, 'a drive name must be a '
                                     'lower-case identifier and not a parameter group')
            values.update(declare(_drive_specs(drive, i + 1)))
    channels = [c for c in values['analog_channels'] if c]
    for channel in channels:
        if not _is_identifier(channel):
            raise ParameterError('analog_channels', channel, 'a channel name must be a '
                                 'lower-case identifier (it names the pot_raw/<name> topic)')
    if len(set(channels)) != len(channels):
        raise ParameterError('analog_channels', values['analog_channels'], 'a name twice')
    values.update(declare([_analog_spec(c) for c in channels]))
    return values


def analog_wiring(values: Mapping[str, Value]) -> dict[str, tuple[str, int]]:
    """{pot channel: (drive, analog input 1|2)} of the wired channels of declared driver
    values (build_bus_configs has checked them)."""
    out = {}
    for channel in (c for c in values['analog_channels'] if c):
        wiring = str(values[f'analog.{channel}'])
        if wiring:
            drive, _, number = wiring.partition(':')
            out[channel] = (drive, int(number))
    return out


def epos4_driver_values(path) -> dict[str, Value]:
    """The epos4_driver parameters of a ROS parameter file (config/hardware.yaml), with
    the defaults and checks the node applies: what bringup needs before the node exists."""
    flat = node_file_values(path, ('epos4_driver',))

    def lookup(specs: Sequence[ParamSpec]) -> dict[str, Value]:
        out = {}
        for spec in specs:
            value = flat.get(spec.name, spec.default)
            if isinstance(spec.default, float) and isinstance(value, int) and \
                    not isinstance(value, bool):
                value = float(value)
            spec.check(value)
            out[spec.name] = value
        return out
    return declare_epos4_driver(lookup)


def node_file_values(path, nodes: Sequence[str]) -> dict[str, Value]:
    """The parameters a ROS parameter file gives nodes of these names (`**` for every
    node), flattened to dotted names as they are declared."""
    import yaml
    data = yaml.safe_load(Path(path).read_text(encoding='utf-8')) or {}
    flat: dict[str, Value] = {}
    for key, block in data.items():
        if key.split('/')[-1] in nodes:
            _flatten((block or {}).get('ros__parameters') or {}, '', flat)
    return flat


def _flatten(tree: Mapping, prefix: str, out: dict[str, Value]) -> None:
    for key, value in tree.items():
        if isinstance(value, Mapping):
            _flatten(value, f'{prefix}{key}.', out)
        else:
            out[f'{prefix}{key}'] = value


def build_bus_configs(values: Mapping[str, Value]):
    """The BusConfigs (with their DriveConfigs) of declared driver values; raises
    `ParameterError` naming the parameter."""
    from vsa_ros.epos4.drive import DriveConfig
    from vsa_ros.epos4.network import BusConfig
    buses = []
    names = [f.name for f in dataclasses.fields(DriveConfig) if f.name != 'joint']
    for bus in (b for b in values['buses'] if b):
        drives = []
        for joint in (d for d in values[f'bus.{bus}.drives'] if d):
            try:
                drives.append(DriveConfig(joint=joint,
                                          **{n: values[f'{joint}.{n}'] for n in names}))
            except ValueError as exc:
                key = str(exc).split('=')[0]
                raise ParameterError(key, values.get(key), str(exc)) from exc
        try:
            buses.append(BusConfig(
                bus, tuple(drives), str(values[f'bus.{bus}.interface']),
                str(values[f'bus.{bus}.channel']), int(values[f'bus.{bus}.bitrate']),
                float(values[f'bus.{bus}.cycle_hz']), int(values['master_heartbeat_ms'])))
        except ValueError as exc:
            raise ParameterError(f'bus.{bus}.drives', values[f'bus.{bus}.drives'],
                                 str(exc)) from exc
    drive_names = [d.joint for b in buses for d in b.drives]
    used: dict[str, str] = {}
    for ch in (c for c in values['analog_channels'] if c):
        wiring = values[f'analog.{ch}']
        motor, _, channel = str(wiring).partition(':')
        if wiring and (motor not in drive_names or channel not in ('1', '2')):
            raise ParameterError(f'analog.{ch}', wiring, f'must be "<drive>:<1|2>" with a '
                                 f'drive of {drive_names}, or ""')
        if wiring and wiring in used:
            raise ParameterError(f'analog.{ch}', wiring, f'that input reads {used[wiring]} '
                                 'already')
        if wiring:
            used[str(wiring)] = ch
    return buses


def check_bus_plan(buses, values: Mapping[str, Value]) -> dict[str, float]:
    """Worst-case load per bus [%]; raises `ParameterError` naming the bus's cycle_hz
    (with its load and the fastest rate that fits) or the drive used twice."""
    from vsa_ros.epos4.network import BusOverload, check_plan
    try:
        return check_plan(buses, float(values['bus_load_limit_pct']))
    except BusOverload as exc:
        name = f'bus.{exc.bus.name}.cycle_hz'
        raise ParameterError(name, values[name], str(exc)) from exc
    except ValueError as exc:
        raise ParameterError('buses', values['buses'], str(exc)) from exc


def mechanism_values(path, *overlays) -> dict[str, Value]:
    """MECHANISM_PARAMS values from a ROS parameter file like config/mechanism.yaml, then
    each overlay (e.g. a calibrated.yaml) in turn, as ``--params-file`` would apply them."""
    import yaml
    values = {s.name: s.default for s in MECHANISM_PARAMS}
    for file in (path, *overlays):
        with open(file, encoding='utf-8') as stream:
            data = yaml.safe_load(stream) or {}
        for block in data.values():
            for group, entries in (block.get('ros__parameters') or {}).items():
                for key, value in (entries or {}).items() if isinstance(entries, dict) else ():
                    if f'{group}.{key}' in values:
                        values[f'{group}.{key}'] = value
    return values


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
        truth.update({k: v for k, v in flat.items() if k in truth})
    return true_mechanism_values(mechanism_values(*files), truth)


def _slot_sweep(geometry: LeverGeometry, path_file: str):
    """The slot's sweep from its path file or a freshly generated path, thinned so that
    the control spline's knots are at least 1e-4 units of deflection apart."""
    import numpy as np

    from vsa_ros.model.slot import as_sweep, generate_path, load_path_csv
    if path_file:
        try:
            radius, theta = load_path_csv(path_file)
        except OSError as exc:
            raise ModelError('path_file', path_file, f'cannot read ({exc})') from exc
    else:
        path = generate_path(geometry)
        radius, theta = path.radius, path.theta_deg
    sweep = as_sweep(geometry, radius, theta)
    keep, last = [0], 0.0
    for i, d in enumerate(sweep.deflection[1:], 1):
        if d - last >= 1e-4:
            keep.append(i)
            last = d
    keep = np.array(keep)
    return as_sweep(geometry, radius[keep], theta[keep])


def build_joint(values: Mapping[str, Value],
                sweep_points: int = CONTROL_SWEEP_POINTS) -> AntagonisticJoint:
    """The joint model from MECHANISM_PARAMS values (a lever curve from a sweep of
    `sweep_points`; the calibration uses fewer, rebuilding it at every evaluation).

    Raises:
        ParameterError: the geometry or joint is inconsistent (names the parameter).
    """
    try:
        geometry = LeverGeometry(**{k: float(values[f'mechanism.{k}']) for k in GEOMETRY_KEYS})
        scale = PhysicalScale(float(values['scale.unit_length_mm']),
                              float(values['scale.spring_rate_n_per_mm']))
        if values.get('mechanism.kind', 'lever') == 'slot':
            curve = MechanismCurve(_slot_sweep(geometry, str(values['mechanism.path_file'])),
                                   geometry, scale)
        else:
            curve = MechanismCurve.from_geometry(geometry, scale, n=sweep_points)
    except ModelError as exc:
        prefix = 'scale.' if exc.field in ('unit_length_mm', 'spring_rate_n_per_mm') \
            else 'mechanism.'
        raise ParameterError(prefix + exc.field, exc.value, exc.reason) from exc
    link = LinkParams(float(values['link.mass_kg']), float(values['link.com_m']),
                      float(values['link.gravity_m_per_s2']))
    friction = Friction(float(values['friction.coulomb_nm']),
                        float(values['friction.tension_ratio']),
                        float(values['friction.viscous_nm_s_per_rad']))
    max_lever = math.radians(float(values['joint.max_lever_angle_deg']))
    if max_lever > curve.max_lever_angle_rad:
        raise ParameterError('joint.max_lever_angle_deg', values['joint.max_lever_angle_deg'],
                             f'beyond the lever travel of this geometry '
                             f'({math.degrees(curve.max_lever_angle_rad):.1f} deg)')
    try:
        return AntagonisticJoint(curve, joint_radius_m=float(values['joint.radius_m']),
                                 link=link, joint_limit_rad=float(values['joint.limit_rad']),
                                 max_lever_angle_rad=max_lever, friction=friction)
    except ModelError as exc:
        raise ParameterError(f'joint.{exc.field}', exc.value, exc.reason) from exc


def joint_from_yaml(path=None) -> AntagonisticJoint:
    """The joint model of a mechanism parameter file (default: the installed one)."""
    from vsa_ros.paths import config_file
    return build_joint(mechanism_values(path or config_file('mechanism.yaml')))


def build_commander_config(values: Mapping[str, Value]) -> CommanderConfig:
    names = [f.name for f in dataclasses.fields(CommanderConfig)]
    return CommanderConfig(**{n: float(values[n]) for n in names})


def build_motion_limits(values: Mapping[str, Value]) -> MotionLimits:
    """Trajectory sampling (at the commander rate), motor limit and feed-forward."""
    return MotionLimits(1.0 / float(values['rate_hz']),
                        float(values['motion.max_motor_speed_rad_s']),
                        float(values['motion.inertia_kg_m2']),
                        float(values['motion.viscous_nm_s_per_rad']),
                        float(values['motion.coulomb_nm']), bool(values['motion.feedforward']))


def build_hand_motion_limits(values: Mapping[str, Value]) -> MotionLimits:
    """The hand commander's trajectory limits (sampled at its control rate)."""
    return MotionLimits(sample_dt_s=1.0 / float(values['rate_hz']),
                        max_motor_speed_rad_s=float(values['motion.max_motor_speed_rad_s']),
                        viscous_nm_s_per_rad=float(values['motion.viscous_nm_s_per_rad']),
                        coulomb_nm=float(values['motion.coulomb_nm']),
                        feedforward=bool(values['motion.feedforward']))


def hand_motion_limits(path=None) -> MotionLimits:
    """`build_hand_motion_limits` of a hand_commander parameter file (default: the
    installed config/hand_commander.yaml): what a client plans with so that the
    commander accepts its motions."""
    from vsa_ros.paths import config_file
    flat = node_file_values(path or config_file('hand_commander.yaml'), ('hand_commander',))
    return build_hand_motion_limits({s.name: flat.get(s.name, s.default)
                                     for s in HAND_COMMANDER_PARAMS})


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


def build_calibrations(values: Mapping[str, Value], channels: Sequence[str] = POT_CHANNELS
                       ) -> dict[str, Calibration]:
    """Per-channel calibrations; raises `ParameterError` naming the bad one."""
    out = {}
    for ch in channels:
        try:
            out[ch] = Calibration(*(float(values[f'{ch}.{k}']) for k in (
                'volts_a', 'angle_a_rad', 'volts_b', 'angle_b_rad', 'min_v', 'max_v', 'min_rad',
                'max_rad')))
        except ValueError as exc:
            key = str(exc).split('=')[0]
            raise ParameterError(f'{ch}.{key}', values.get(f'{ch}.{key}'), str(exc)) from exc
    if values['median_window'] % 2 == 0:
        raise ParameterError('median_window', values['median_window'], 'must be odd')
    return out
