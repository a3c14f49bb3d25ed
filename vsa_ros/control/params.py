"""The commander's parameters and the configuration and motion limits built from them."""

from __future__ import annotations

from collections.abc import Mapping
import dataclasses

from vsa_ros.control.commander import CommanderConfig
from vsa_ros.control.follow import Tolerances
from vsa_ros.control.trajectory import MotionLimits
from vsa_ros.params import float_spec as _f
from vsa_ros.params import ParamSpec, Value

__all__ = ['ACTION_PARAMS', 'COMMANDER_PARAMS', 'build_commander_config',
           'build_default_tolerances', 'build_motion_limits', 'motion_limits_of_file']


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
    _f('motion.viscous_nm_s_per_rad', 1.0e-3, 'viscous friction for the feed-forward',
       'N*m*s/rad', 0.0, 10.0),
    _f('motion.coulomb_nm', 1.0e-4, 'dry friction for the feed-forward', 'N*m', 0.0, 10.0),
)

ACTION_PARAMS = (
    _f('action.path_tolerance_rad', 0.0, 'default path tolerance of every joint position '
       '(0: unchecked)', 'rad', 0.0, 10.0),
    _f('action.path_tolerance_stiffness_nm_per_rad', 0.0, 'default path tolerance of every '
       'joint stiffness (0: unchecked)', 'N*m/rad', 0.0, 100.0),
    _f('action.goal_tolerance_rad', 0.0, 'default goal tolerance of every joint position '
       '(0: unchecked)', 'rad', 0.0, 10.0),
    _f('action.goal_tolerance_stiffness_nm_per_rad', 0.0, 'default goal tolerance of every '
       'joint stiffness (0: unchecked)', 'N*m/rad', 0.0, 100.0),
    _f('action.goal_time_tolerance_s', 1.0, 'default time after the end within which the goal '
       'tolerance must be met', 's', 0.0, 3600.0),
)


def build_default_tolerances(values: Mapping[str, Value], joints: int) -> Tolerances:
    """The action server's default tolerances (`action.*`), the same for every joint."""
    return Tolerances.uniform(joints, float(values['action.path_tolerance_rad']),
                              float(values['action.path_tolerance_stiffness_nm_per_rad']),
                              float(values['action.goal_tolerance_rad']),
                              float(values['action.goal_tolerance_stiffness_nm_per_rad']),
                              float(values['action.goal_time_tolerance_s']))


def build_commander_config(values: Mapping[str, Value]) -> CommanderConfig:
    names = [f.name for f in dataclasses.fields(CommanderConfig)]
    return CommanderConfig(**{n: float(values[n]) for n in names})


def build_motion_limits(values: Mapping[str, Value]) -> MotionLimits:
    """Trajectory sampling (at the commander rate), motor limit and feed-forward."""
    return MotionLimits(1.0 / float(values['rate_hz']),
                        float(values['motion.max_motor_speed_rad_s']),
                        float(values['motion.viscous_nm_s_per_rad']),
                        float(values['motion.coulomb_nm']), bool(values['motion.feedforward']))


def motion_limits_of_file(node: str = 'hand_commander', path=None) -> MotionLimits:
    """`build_motion_limits` of a commander's parameter file (default: the installed
    config/<node>.yaml): what a client plans with so that the commander accepts its
    motions."""
    from vsa_ros.params import node_file_values
    from vsa_ros.paths import config_file
    flat = node_file_values(path or config_file(f'{node}.yaml'), (node,))
    return build_motion_limits({s.name: flat.get(s.name, s.default) for s in COMMANDER_PARAMS})
