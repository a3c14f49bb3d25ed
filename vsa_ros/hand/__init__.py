"""The hand (thesis §5.3): fingers of cable-coupled antagonistic joints. Pure, no ROS.

`description` (config/hand.yaml: fingers, links, cable routing), `chain` (gravity of the
finger chains), `coupled` (forward model, stiffness matrix, inverse solve), `build` (the
model from a description), `mjcf` (the MuJoCo model generated from the same description),
`mujoco_plant` (the simulated hand: motors, lever curves as tendon forces, sensors).
"""

from vsa_ros.hand.build import build_hand, hand_from_file
from vsa_ros.hand.coupled import CoupledHand, HandForces, HandInfeasible, HandSetpoint
from vsa_ros.hand.description import HandDescription, load_hand

__all__ = ['CoupledHand', 'HandDescription', 'HandForces', 'HandInfeasible', 'HandSetpoint',
           'build_hand', 'hand_from_file', 'load_hand']
