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

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'antagonistic': 'AntagonisticJoint JointForces LinkParams',
    'curve': 'MechanismCurve',
    'errors': 'InfeasibleRequest ModelError',
    'friction': 'Friction NO_FRICTION',
    'geometry': 'BUILT_LEVER LeverGeometry UNCONSTRAINED_LEVER',
    'lever': 'LeverSweep sweep_lever',
    'objective': 'band_objective BandObjective',
    'scaling': 'PhysicalScale PROTOTYPE_SCALE',
})
