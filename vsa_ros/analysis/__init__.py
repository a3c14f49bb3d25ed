"""Analysis of recorded runs: bags -> stiffness fits -> reports. rosbags + numpy, no ROS."""

from vsa_ros._lazy import lazy_exports

_EXPORTS = {
    'AnalysisError': 'bags',
    'read_run': 'bags',
    'RunData': 'bags',
    'StepData': 'bags',
    'analyse_run': 'stiffness',
    'fit_line': 'stiffness',
    'nm_per_rad_to_n_per_mm': 'stiffness',
    'repeatability': 'stiffness',
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
