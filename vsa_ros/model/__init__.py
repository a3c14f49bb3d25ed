"""Mechanism model of the antagonistic lever VSA: pure numpy/scipy, no ROS.

Layers, bottom up: `geometry` (design parameters and presets), `lever` (statics of one
mechanism along a sweep), `objective` (design objective L*), `scaling` and `curve`
(smooth SI force-deflection curve), `antagonistic` (the joint), `chain` (the links of
fingers), `coupled` (any description's joints and cables: forward model and the one
inverse solve, over `solver`'s balance kernel, and the estimate from the lever angles; the
single joint is N = 1), `build` (a model from a description), `friction` (the static
band).
"""

from vsa_ros._lazy import lazy_exports

_EXPORTS = {
    'AntagonisticJoint': 'antagonistic',
    'JointForces': 'antagonistic',
    'LinkParams': 'antagonistic',
    'MechanismCurve': 'curve',
    'InfeasibleRequest': 'errors',
    'ModelError': 'errors',
    'Friction': 'friction',
    'NO_FRICTION': 'friction',
    'BUILT_LEVER': 'geometry',
    'LeverGeometry': 'geometry',
    'UNCONSTRAINED_LEVER': 'geometry',
    'LeverSweep': 'lever',
    'sweep_lever': 'lever',
    'band_objective': 'objective',
    'BandObjective': 'objective',
    'PhysicalScale': 'scaling',
    'PROTOTYPE_SCALE': 'scaling',
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
