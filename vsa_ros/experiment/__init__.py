"""Test protocols of the thesis (Ch. 4) as plain data. No ROS."""

from vsa_ros._lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'protocol': ('hanging_mass_torque LoadStep plan_runs Protocol Run '
                 'SHORT_PROTOCOL stiffness_for_lever_angle THESIS_PROTOCOL'),
})
