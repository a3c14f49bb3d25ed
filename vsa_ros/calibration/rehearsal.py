"""A calibration rehearsed offline: the stiffness protocol run on the sim's own physics
(`sim.plant.step`, stick-slip friction), stepped without ROS, so that a fit can be checked
against the truth that produced its data, many truths in minutes.

The load goes on as the experiment puts it on in simulation (`experiment.loading`); the
pots read with their offsets and the noise left after a measurement window's averaging.
Besides the observations, each step's ground truth: where in its friction band the joint
came to rest (`StepTruth.band_fraction`, +1 at the edge the load pushed it to). Pure
numpy; no ROS.
"""

from __future__ import annotations

from collections.abc import Mapping
import dataclasses

import numpy as np

from vsa_ros.calibration.fit import calibrate, Calibration, joint_for, MOVED_RAD
from vsa_ros.calibration.observations import StepObservations
from vsa_ros.experiment.loading import predicted_hanging_torque, ramp_torques, RATE_HZ
from vsa_ros.experiment.protocol import plan_runs, Protocol
from vsa_ros.model.build import joint_model
from vsa_ros.model.friction import Friction
from vsa_ros.sim.params import true_mechanism_values
from vsa_ros.sim.plant import JointDynamics, PlantParams, PlantState, readout, step

__all__ = ['Truth', 'Rehearsal', 'rehearse', 'random_truth', 'calibrate_random_truths',
           'CHANNELS']

CHANNELS = ('lever_upper', 'lever_lower', 'finger_joint')


@dataclasses.dataclass(frozen=True)
class Truth:
    """The joint as it really is: mechanism values (MECHANISM_PARAMS keys), its friction
    and its pots' offsets (measured = true + offset) [rad]."""

    mechanism: Mapping[str, float]
    coulomb_nm: float = 5e-4
    tension_ratio: float = 0.002
    offsets_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def values(self) -> dict[str, float]:
        """Every key a calibration may fit, at its true value."""
        return {**self.mechanism, 'friction.coulomb_nm': self.coulomb_nm,
                'friction.tension_ratio': self.tension_ratio,
                **{f'pot.{ch}_offset_rad': o
                   for ch, o in zip(CHANNELS, self.offsets_rad, strict=True)}}


@dataclasses.dataclass(frozen=True)
class Rehearsal:
    """What the experiment would have recorded, and where friction left the joint.

    `band_fraction` per step: the net torque at rest (cables, weight, load) over the
    band there, signed so that +1 is the edge the load change pushed toward (NaN for a
    run's first step); `moved`: the joint angle changed by more than the fit's threshold.
    """

    steps: StepObservations
    band_fraction: np.ndarray
    moved: np.ndarray


def rehearse(truth: Truth, believed: Mapping[str, float], protocol: Protocol, *,
             ramp_s: float = 1.0, settle_s: float = 0.5, noise_rad: float = 2e-4,
             seed: int = 1) -> Rehearsal:
    """Run `protocol` as the believed commander sets it, on the true plant."""
    rng = np.random.default_rng(seed)
    believed_joint, true_joint = joint_for(believed), joint_for(truth.mechanism)
    params = PlantParams(true_joint, JointDynamics(coulomb_nm=truth.coulomb_nm),
                         slot_friction=truth.tension_ratio)
    hold = max(1, round(1.0 / (RATE_HZ * params.step_s)))     # physics steps per update
    rows, fractions, moved = [], [], []
    for r, run in enumerate(plan_runs(believed_joint, protocol)):
        motors = joint_model(believed_joint).solve([run.position_rad],
                                                   [run.stiffness_nm_per_rad]).motor_rad
        state = PlantState(position_rad=run.position_rad, motor_upper_rad=motors[0],
                           motor_lower_rad=motors[1])
        previous, applied, q_before = None, 0.0, state.position_rad
        for load in run.steps:
            torque = predicted_hanging_torque(load.mass_kg, load.arm_m, state.position_rad,
                                              applied, run.stiffness_nm_per_rad)
            for now in ramp_torques(applied, torque, ramp_s):
                state = _held(params, state, motors, float(now), hold)
            state = _held(params, state, motors, torque, round(settle_s / params.step_s))
            applied = torque
            direction = 0.0 if previous is None else float(np.sign(torque - previous))
            fractions.append(_band_fraction(params, state, torque, direction))
            moved.append(previous is not None and abs(state.position_rad - q_before) > MOVED_RAD)
            previous, q_before = torque, state.position_rad
            out = readout(params, state)
            noisy = rng.normal(0.0, noise_rad, 3)
            off = truth.offsets_rad
            rows.append((r, torque, state.position_rad + off[2] + noisy[2],
                         out.lever_upper_rad + off[0] + noisy[0],
                         out.lever_lower_rad + off[1] + noisy[1],
                         state.motor_upper_rad, state.motor_lower_rad, direction,
                         run.lever_angle_deg, run.joint_angle_deg))
    return Rehearsal(StepObservations.from_rows(rows), np.array(fractions), np.array(moved))


def _held(params: PlantParams, state: PlantState, motors, torque_nm: float,
          steps: int) -> PlantState:
    """`steps` physics steps at one external torque, the motors held. Once a step leaves
    everything as it was (the link stuck in its friction band), every later one would
    too (`step` is a pure function of the state and its inputs): they are skipped, all
    but the clock."""
    for done in range(steps):
        after = step(params, state, *motors, torque_nm)
        if dataclasses.replace(after, time_s=state.time_s) == state:
            return dataclasses.replace(after, time_s=state.time_s + (steps - done) * params.step_s)
        state = after
    return state


def _band_fraction(params: PlantParams, state: PlantState, torque_nm: float,
                   direction: float) -> float:
    if direction == 0.0:
        return float('nan')
    joint = params.joint
    f = joint.forces(state.motor_upper_rad, state.motor_lower_rad, state.position_rad)
    net = float(f.cable_torque_nm + f.gravity_torque_nm) + torque_nm
    band = float(Friction(params.dynamics.coulomb_nm, params.slot_friction).band_nm(
        joint.joint_radius_m, f.tension_upper_n, f.tension_lower_n))
    return direction * net / band if band > 0.0 else float('nan')


def random_truth(believed: Mapping[str, float], rng: np.random.Generator) -> Truth:
    """A joint that differs from `believed` as a built one may: spring rate ±10 %,
    pretension ±1 mm (never below a tenth of the believed: a spring does not push),
    joint radius ±5 %, joint dry friction 0.1–1 mN·m (log-uniform),
    tension friction 0–0.5 %, pot offsets ±0.02 rad."""
    believed_mm = float(believed['mechanism.pretension']) * float(believed['scale.unit_length_mm'])
    mechanism = true_mechanism_values(believed, {
        'truth.spring_rate_scale': rng.uniform(0.9, 1.1),
        'truth.pretension_offset_mm': max(rng.uniform(-1.0, 1.0), -0.9 * believed_mm),
        'truth.cable_constant_scale': 1.0,
        'truth.joint_radius_scale': rng.uniform(0.95, 1.05)})
    return Truth(mechanism, coulomb_nm=float(np.exp(rng.uniform(np.log(1e-4), np.log(1e-3)))),
                 tension_ratio=rng.uniform(0.0, 0.005),
                 offsets_rad=tuple(rng.uniform(-0.02, 0.02, 3)))


def calibrate_random_truths(believed: Mapping[str, float], protocol: Protocol, count: int,
                            seed: int, bootstrap: int = 20
                            ) -> list[tuple[Truth, Calibration]]:
    """`count` random truths (`random_truth`, from `seed`), each rehearsed and calibrated
    from `believed`: what a coverage check compares."""
    rng = np.random.default_rng(seed)
    cases = []
    for i in range(count):
        truth = random_truth(believed, rng)
        run = rehearse(truth, believed, protocol, seed=i)
        cases.append((truth, calibrate(believed, run.steps, bootstrap=bootstrap, seed=i)))
    return cases
