"""Simulated plant (drives, motors, mechanisms, joint, potentiometers); no ROS."""

from vsa_ros.sim.plant import (
    Faults,
    JointDynamics,
    MotorParams,
    PlantParams,
    PlantState,
    PotAdc,
    PotParams,
    readout,
    step,
)

__all__ = ['Faults', 'JointDynamics', 'MotorParams', 'PlantParams', 'PlantState', 'PotAdc',
           'PotParams', 'readout', 'step']
