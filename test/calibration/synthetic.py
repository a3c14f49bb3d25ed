"""Load-step data from the sim's own physics (plant.step, stick-slip friction), no ROS."""

from __future__ import annotations

import numpy as np

from vsa_ros.calibration.fit import joint_for
from vsa_ros.calibration.observations import StepObservations
from vsa_ros.experiment.protocol import hanging_mass_torque, plan_runs, Protocol
from vsa_ros.model.params import mechanism_values
from vsa_ros.model.solver import solve_setpoint
from vsa_ros.sim.params import true_mechanism_values
from vsa_ros.sim.plant import JointDynamics, PlantParams, PlantState, readout, step

RAMP_S = 1.0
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
                 seed=1, settle_s=1.3) -> StepObservations:
    """What the experiment would record: the believed commander sets each run, the true
    plant (with friction) answers each load; pots with offsets and noise."""
    rng = np.random.default_rng(seed)
    believed_joint, true_joint = joint_for(believed), joint_for(truth)
    params = PlantParams(true_joint, JointDynamics(coulomb_nm=coulomb_nm),
                         slot_friction=tension_ratio)
    rows = []
    for r, run in enumerate(plan_runs(believed_joint, protocol)):
        sp = solve_setpoint(believed_joint, run.stiffness_nm_per_rad, run.position_rad)
        state = PlantState(position_rad=run.position_rad, motor_upper_rad=sp.motor_upper_rad,
                           motor_lower_rad=sp.motor_lower_rad)
        previous, applied = None, 0.0
        for load in run.steps:
            torque = hanging_mass_torque(load.mass_kg, load.arm_m, state.position_rad)
            # The load goes on gently (a ramp over RAMP_S), as the experiment puts it on.
            ramp = int(RAMP_S / params.step_s)
            for i in range(int(settle_s / params.step_s)):
                now = applied + (torque - applied) * min(1.0, (i + 1) / ramp)
                state = step(params, state, sp.motor_upper_rad, sp.motor_lower_rad, now)
            applied = torque
            out = readout(params, state)
            direction = 0.0 if previous is None else float(np.sign(torque - previous))
            previous = torque
            noisy = rng.normal(0.0, noise_rad, 3)
            rows.append((r, torque, state.position_rad + offsets[2] + noisy[2],
                         out.lever_upper_rad + offsets[0] + noisy[0],
                         out.lever_lower_rad + offsets[1] + noisy[1],
                         state.motor_upper_rad, state.motor_lower_rad, direction,
                         run.lever_angle_deg, run.joint_angle_deg))
    data = np.array(rows)
    return StepObservations(data[:, 0].astype(int), *(data[:, k] for k in range(1, 10)))


SHORT = Protocol(lever_angles_deg=(10.0, 30.0, 50.0), joint_angles_deg=(0.0, 20.0),
                 repeats=1)
