"""Test protocols of the thesis (Ch. 4) as plain data. No ROS."""

from vsa_ros._lazy import lazy_exports

_EXPORTS = {
    'hanging_mass_torque': 'protocol',
    'LoadStep': 'protocol',
    'plan_runs': 'protocol',
    'Protocol': 'protocol',
    'Run': 'protocol',
    'SHORT_PROTOCOL': 'protocol',
    'stiffness_for_lever_angle': 'protocol',
    'THESIS_PROTOCOL': 'protocol',
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
