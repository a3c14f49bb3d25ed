"""Mechanism model of the antagonistic lever VSA: pure numpy/scipy, no ROS.

Layers, bottom up: `geometry` (design parameters and presets), `lever` (statics of one
mechanism along a sweep), `objective` (design objective L*), `scaling` and `curve`
(smooth SI force-deflection curve), `antagonistic` (the joint), `chain` (the links of
fingers), `coupled` (any description's joints and cables: forward model and the one
inverse solve, over `solver`'s balance kernel, and the estimate from the lever angles; the
single joint is N = 1), `build` (a model from a description), `friction` (the static
band).
"""

from vsa_ros.model.antagonistic import AntagonisticJoint, JointForces, LinkParams
from vsa_ros.model.curve import MechanismCurve
from vsa_ros.model.errors import InfeasibleRequest, ModelError
from vsa_ros.model.friction import Friction, NO_FRICTION
from vsa_ros.model.geometry import BUILT_LEVER, LeverGeometry, UNCONSTRAINED_LEVER
from vsa_ros.model.lever import LeverSweep, sweep_lever
from vsa_ros.model.objective import band_objective, BandObjective
from vsa_ros.model.scaling import PhysicalScale, PROTOTYPE_SCALE

__all__ = [
    'AntagonisticJoint', 'BandObjective', 'BUILT_LEVER', 'Friction', 'NO_FRICTION',
    'InfeasibleRequest',
    'JointForces', 'LeverGeometry', 'LeverSweep', 'LinkParams', 'MechanismCurve', 'ModelError',
    'PhysicalScale', 'PROTOTYPE_SCALE', 'UNCONSTRAINED_LEVER', 'band_objective',
    'sweep_lever',
]
