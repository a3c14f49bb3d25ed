"""Calibration of the joints of a coupled description, one mechanism at a time.

A joint of a finger is fitted as the single joint is (`fit.calibrate`), seen alone
(`own_view`): its cables' stretch from the other joints they cross moved onto its motor
angles, and what acts on it besides its own two cables and its own link known from the
model (the cables of the joints beyond it that cross it, the weight of the links beyond:
its `extra_torque_nm`), from every joint's angle and every motor's at each step. The
distal joints go first, so that the cables crossing a joint are those of mechanisms
already calibrated. No ROS.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
import dataclasses

import numpy as np

from vsa_ros.analysis.bags import RunData
from vsa_ros.calibration.fit import calibrate, Calibration, joint_for
from vsa_ros.calibration.observations import CalibrationError, StepObservations, steps_from_runs
from vsa_ros.description.description import mechanism_file
from vsa_ros.model.antagonistic import AntagonisticJoint
from vsa_ros.model.coupled import CoupledModel
from vsa_ros.model.params import mechanism_values

__all__ = ['CoupledSteps', 'joint_prior', 'own_view', 'calibration_order',
           'calibrate_joints', 'coupled_steps', 'MECHANISM_KEYS']

#: What a joint's runs fit by default: its mechanism (pot offsets and friction as well
#: where the data show them: pass `keys`).
MECHANISM_KEYS = ('scale.spring_rate_n_per_mm', 'mechanism.pretension',
                  'mechanism.cable_constant', 'joint.radius_m')


@dataclasses.dataclass(frozen=True)
class CoupledSteps:
    """A joint's load steps with the whole finger's state at each.

    Attributes:
        steps: its own observations (its angle, levers, motors, the load).
        position_rad: (steps, N) every joint's angle; motor_rad: (steps, 2N) every motor's,
            in the hand's joint and cable order.
    """

    steps: StepObservations
    position_rad: np.ndarray
    motor_rad: np.ndarray


def joint_prior(hand: CoupledModel, joint: str) -> dict[str, float]:
    """The mechanism values one joint of `hand` is built from (its mechanism file, with
    the description's radius, limit and link)."""
    description = hand.description
    i = hand.joint_names.index(joint)
    spec = next(j for f in description.fingers
                for j, name in zip(f.joints, f.joint_names, strict=True) if name == joint)
    values = mechanism_values(mechanism_file(description, spec.mechanism))
    model = hand.joints[i]
    values.update({'joint.radius_m': model.joint_radius_m,
                   'joint.limit_rad': model.joint_limit_rad,
                   'link.mass_kg': model.link.mass_kg, 'link.com_m': model.link.com_m,
                   'link.gravity_m_per_s2': model.link.gravity_m_per_s2})
    return values


def own_view(hand: CoupledModel, joint: str, position_rad: np.ndarray, motor_rad: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The joint as if alone, per state (rows): its two motors' angles with the other joints'
    part of its cables' deflection moved onto them (a cable crossing a proximal joint
    stretches as that joint turns), and the torque on it from everything but its own
    cables and its own link's weight [N·m], as `hand` models it: (upper, lower, extra)."""
    i = hand.joint_names.index(joint)
    own = hand.joints[i]
    cables = [hand.cable_names.index(n) for n in _own_cables(hand, joint)]
    crossing = hand.routing[cables].copy()
    crossing[:, i] = 0.0
    q = np.asarray(position_rad, float)
    motors = np.asarray(motor_rad, float)[:, cables] \
        - (q @ crossing.T) / hand.motor_radius_m[cables]
    extra = np.empty(len(q))
    for row, (state, m) in enumerate(zip(q, motor_rad, strict=True)):
        total = hand.forces(m, state)
        alone = own.forces(motors[row, 0], motors[row, 1], state[i], extrapolate=True)
        extra[row] = total.cable_torque_nm[i] + total.gravity_torque_nm[i] \
            - alone.cable_torque_nm - alone.gravity_torque_nm
    return motors[:, 0], motors[:, 1], extra


def _own_cables(hand: CoupledModel, joint: str) -> tuple[str, str]:
    channels = hand.description.channels(joint)
    return channels.motor_upper, channels.motor_lower


def calibration_order(hand: CoupledModel, joints: Sequence[str]) -> list[str]:
    """Distal joints first (their cables cross the proximal ones), fingers in order."""
    depth = {name: d for f in hand.description.fingers
             for d, name in enumerate(f.joint_names)}
    return sorted(joints, key=lambda j: -depth[j])


def calibrate_joints(hand: CoupledModel, runs: Mapping[str, CoupledSteps], *,
                     keys: Sequence[str] = MECHANISM_KEYS, bootstrap: int = 0
                     ) -> tuple[dict[str, Calibration], CoupledModel]:
    """Fit each joint of `runs` (joint -> its steps), distal first, each with the crossing
    cables of the mechanisms fitted before it; (joint -> its calibration, the hand with
    every fitted joint).

    Raises:
        CalibrationError: a joint's data cannot support a fit (says what is missing).
    """
    results: dict[str, Calibration] = {}
    joints = list(hand.joints)
    for joint in calibration_order(hand, list(runs)):
        data = runs[joint]
        current = CoupledModel(hand.description, joints)
        upper, lower, extra = own_view(current, joint, data.position_rad, data.motor_rad)
        steps = dataclasses.replace(data.steps, motor_upper_rad=upper, motor_lower_rad=lower,
                                    extra_torque_nm=extra)
        cal = calibrate(joint_prior(current, joint), steps, keys=keys, bootstrap=bootstrap)
        results[joint] = cal
        i = hand.joint_names.index(joint)
        fitted, old = joint_for(cal.values), joints[i]
        joints[i] = AntagonisticJoint(fitted.curve, joint_radius_m=fitted.joint_radius_m,
                                      link=old.link, joint_limit_rad=old.joint_limit_rad,
                                      max_lever_angle_rad=old.max_lever_angle_rad,
                                      friction=fitted.friction)
    return results, CoupledModel(hand.description, joints)


def coupled_steps(runs: Sequence[RunData], hand: CoupledModel) -> dict[str, CoupledSteps]:
    """The load steps of stiffness runs on joints of `hand`, by joint (the runs' bags name
    it: `channel.joint`), with the whole finger's state at each (steps without every
    angle are left out, as `steps_from_runs` leaves them).

    Raises:
        ValueError: a run on a joint `hand` does not have.
        CalibrationError: steps without the other joints' or motors' angles.
    """
    by_joint: dict[str, list[RunData]] = {}
    for run in runs:
        joint = run.settings.get('channel.joint', '')
        if joint not in hand.joint_names:
            raise ValueError(f'{run.bag.name}: a run on {joint!r}, not a joint of '
                             f'{hand.description.source}')
        by_joint.setdefault(joint, []).append(run)
    out = {}
    names = [*hand.joint_names, *hand.cable_names]
    for joint, joint_runs in by_joint.items():
        steps = steps_from_runs(joint_runs)
        rows = np.array([[s.state.get(n, np.nan) for n in names]
                         for r in joint_runs for s in r.steps
                         if np.all(np.isfinite([s.torque_nm, s.position_rad,
                                                s.lever_upper_rad, s.lever_lower_rad,
                                                s.motor_upper_rad, s.motor_lower_rad]))])
        rows = rows.reshape(-1, len(names))
        if not np.all(np.isfinite(rows)):
            raise CalibrationError(f'runs on {joint}: some steps lack the angle of another '
                                   'joint or motor of its finger (recorded without them?)')
        n = len(hand.joint_names)
        out[joint] = CoupledSteps(steps, rows[:, :n], rows[:, n:])
    return out
