"""Calibration: fit the mechanism model to what the joint does (no ROS).

`observations` turns recorded runs into arrays, `fit` fits the parameters with their
uncertainties and names what the data cannot identify, `overlay` writes the result as a
parameter file every node loads after mechanism.yaml, `report` draws it. ``vsa-calibrate``
(`cli`) puts them together.
"""

from vsa_ros._lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'fit': 'calibrate Calibration FIT_PARAMETERS joint_for',
    'observations': ('CalibrationError read_single_sided SingleSided '
                     'StepObservations steps_from_runs'),
})
