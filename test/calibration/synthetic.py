"""Load-step data from the sim's own physics (`calibration.rehearsal`), no ROS."""

from __future__ import annotations

from vsa_ros.calibration.observations import StepObservations
from vsa_ros.calibration.rehearsal import rehearse, Truth
from vsa_ros.experiment.protocol import Protocol
from vsa_ros.model.params import mechanism_values
from vsa_ros.sim.params import true_mechanism_values

CONFIG = __import__('pathlib').Path(__file__).resolve().parents[2] / 'config'


def believed_values() -> dict:
    return mechanism_values(CONFIG / 'mechanism.yaml')


def perturbed_truth(spring=1.08, pretension_mm=1.0, radius=0.95) -> dict:
    believed = believed_values()
    return true_mechanism_values(believed, {
        'truth.spring_rate_scale': spring, 'truth.pretension_offset_mm': pretension_mm,
        'truth.cable_constant_scale': 1.0, 'truth.joint_radius_scale': radius})


def run_protocol(truth: dict, believed: dict, protocol: Protocol, *, coulomb_nm=5e-4,
                 tension_ratio=0.002, offsets=(0.01, -0.008, 0.0), noise_rad=2e-4,
                 seed=1) -> StepObservations:
    """What the experiment would record (`calibration.rehearsal`): the believed commander
    sets each run, the true plant (with friction) answers each load; pots with offsets
    and noise."""
    return rehearse(Truth(truth, coulomb_nm, tension_ratio, offsets), believed, protocol,
                    noise_rad=noise_rad, seed=seed).steps


SHORT = Protocol(lever_angles_deg=(10.0, 30.0, 50.0), joint_angles_deg=(0.0, 20.0),
                 repeats=1)
