"""Calibration: fit the mechanism model to what the joint does (no ROS).

`observations` turns recorded runs into arrays, `fit` fits the parameters with their
uncertainties and names what the data cannot identify, `overlay` writes the result as a
parameter file every node loads after mechanism.yaml, `report` draws it. ``vsa-calibrate``
(`cli`) puts them together.
"""

from vsa_ros._lazy import lazy_exports

_EXPORTS = {
    'calibrate': 'fit',
    'Calibration': 'fit',
    'FIT_PARAMETERS': 'fit',
    'joint_for': 'fit',
    'CalibrationError': 'observations',
    'read_single_sided': 'observations',
    'SingleSided': 'observations',
    'StepObservations': 'observations',
    'steps_from_runs': 'observations',
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
