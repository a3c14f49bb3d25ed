"""Calibration: fit the mechanism model to what the joint does (no ROS).

`observations` turns recorded runs into arrays, `fit` fits the parameters with their
uncertainties and names what the data cannot identify, `overlay` writes the result as a
parameter file every node loads after mechanism.yaml, `report` draws it. ``vsa-calibrate``
(`cli`) puts them together.
"""

from vsa_ros.calibration.fit import calibrate, Calibration, FIT_PARAMETERS, joint_for
from vsa_ros.calibration.observations import (
                                              CalibrationError,
                                              read_single_sided,
                                              SingleSided,
                                              StepObservations,
                                              steps_from_runs,
)

__all__ = ['calibrate', 'Calibration', 'CalibrationError', 'FIT_PARAMETERS', 'joint_for',
           'read_single_sided', 'SingleSided', 'StepObservations', 'steps_from_runs']
