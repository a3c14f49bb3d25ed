"""Mechanism model of the antagonistic lever VSA: pure numpy/scipy, no ROS.

Layers, bottom up: `geometry` (design parameters and presets), `lever` (statics of one
mechanism along a sweep), `objective` (design objective L*), `scaling` and `curve`
(smooth SI force-deflection curve), `antagonistic` (the joint), `solver` (setpoint
inverse), `torque_sensor` (lever angles -> torque), `friction` (the static band).
"""

from vsa_ros.model.antagonistic import AntagonisticJoint, JointForces, LinkParams
from vsa_ros.model.curve import MechanismCurve
from vsa_ros.model.errors import InfeasibleRequest, ModelError
from vsa_ros.model.friction import Friction, NO_FRICTION
from vsa_ros.model.geometry import BUILT_LEVER, LeverGeometry, UNCONSTRAINED_LEVER
from vsa_ros.model.lever import LeverSweep, sweep_lever
from vsa_ros.model.objective import band_objective, BandObjective
from vsa_ros.model.scaling import PhysicalScale, PROTOTYPE_SCALE
from vsa_ros.model.solver import (
    linear_range,
    MotorSetpoint,
    solve_ideal,
    solve_setpoint,
    stiffness_range,
    StiffnessRange,
)
from vsa_ros.model.torque_sensor import estimate_joint, JointEstimate

__all__ = [
    'AntagonisticJoint', 'BandObjective', 'BUILT_LEVER', 'Friction', 'NO_FRICTION',
    'InfeasibleRequest', 'JointEstimate',
    'JointForces', 'LeverGeometry', 'LeverSweep', 'LinkParams', 'MechanismCurve', 'ModelError',
    'MotorSetpoint', 'PhysicalScale', 'PROTOTYPE_SCALE', 'StiffnessRange', 'UNCONSTRAINED_LEVER',
    'band_objective', 'estimate_joint', 'linear_range', 'solve_ideal', 'solve_setpoint',
    'stiffness_range', 'sweep_lever',
]
