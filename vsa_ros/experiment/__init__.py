"""Test protocols of the thesis (Ch. 4) as plain data. No ROS."""

from vsa_ros.experiment.protocol import (
    hanging_mass_torque,
    LoadStep,
    plan_runs,
    Protocol,
    Run,
    SHORT_PROTOCOL,
    stiffness_for_lever_angle,
    THESIS_PROTOCOL,
)

__all__ = ['hanging_mass_torque', 'LoadStep', 'plan_runs', 'Protocol', 'Run', 'SHORT_PROTOCOL',
           'stiffness_for_lever_angle', 'THESIS_PROTOCOL']
