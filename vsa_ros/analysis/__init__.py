"""Analysis of recorded runs: bags -> stiffness fits -> reports. rosbags + numpy, no ROS."""

from vsa_ros.analysis.bags import AnalysisError, read_run, RunData, StepData
from vsa_ros.analysis.stiffness import analyse_run, fit_line, nm_per_rad_to_n_per_mm, repeatability

__all__ = ['AnalysisError', 'analyse_run', 'fit_line', 'nm_per_rad_to_n_per_mm', 'read_run',
           'repeatability', 'RunData', 'StepData']
