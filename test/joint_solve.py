"""The single joint's setpoint as the tests take it: the one solve of the coupled model
with N = 1 (`vsa_ros.model.build.joint_model`), its two motors and deflections by name."""

from typing import NamedTuple

from vsa_ros.model.build import joint_model


class JointSetpoint(NamedTuple):
    motor_upper_rad: float
    motor_lower_rad: float
    deflection_upper_m: float
    deflection_lower_m: float
    setpoint: object


class Band(NamedTuple):
    minimum_nm_per_rad: float
    maximum_nm_per_rad: float


def solve_joint(joint, stiffness_nm_per_rad: float, position_rad: float, *,
                external_torque_nm: float = 0.0) -> JointSetpoint:
    """Motor angles of one joint model for (k, q₀) through the description's solve."""
    s = joint_model(joint).solve([position_rad], [stiffness_nm_per_rad], external_torque_nm)
    return JointSetpoint(*s.motor_rad.tolist(), *s.deflection_m.tolist(), s)


def joint_band(joint, position_rad: float, external_torque_nm: float = 0.0) -> Band:
    """The joint's reachable stiffness at q₀ [N·m/rad]."""
    model = joint_model(joint)
    return Band(*model.stiffness_band([position_rad], [1.0], model.joint_names[0],
                                      external_torque_nm))
