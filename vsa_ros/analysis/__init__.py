"""Analysis of recorded runs: bags -> stiffness fits -> reports. rosbags + numpy, no ROS."""

from vsa_ros._lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'bags': 'AnalysisError read_run RunData StepData',
    'stiffness': 'analyse_run fit_line nm_per_rad_to_n_per_mm repeatability',
})
