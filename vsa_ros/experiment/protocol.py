"""The thesis' static loading protocol (Ch. 4.2) as data: runs, load steps, torques.

A run sets both levers to one pretension angle at one initial joint angle, then hangs a
mass at the link's load holes one after the other (10, 20, 30, 40 mm), recording the
joint angle at each, then (`unload`) takes it back hole by hole in reverse order and off:
friction makes the unloading branch differ from the loading one, and the difference is
the band the calibration measures. Runs repeat for duplicates. Pure: no ROS, no time.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Protocol as Protocol_

from vsa_ros.model.antagonistic import AntagonisticJoint
from vsa_ros.model.errors import InfeasibleRequest

__all__ = ['Protocol', 'Run', 'LoadStep', 'stiffness_for_lever_angle', 'plan_runs',
           'hanging_mass_torque', 'THESIS_PROTOCOL', 'SHORT_PROTOCOL']

GRAVITY = 9.81


@dataclasses.dataclass(frozen=True)
class Protocol:
    """What to test.

    Attributes:
        lever_angles_deg: lever (pretension) angles from the zero-stiffness configuration.
        joint_angles_deg: initial joint angles.
        arms_mm: load holes used in turn (distance from the joint axis).
        mass_g: mass hung at each hole; 0 = choose per run so the largest load deflects the
            joint by `fill` of its linear range.
        repeats: duplicate runs of each setting.
        fill: fraction of the linear range the largest load may use (mass_g = 0).
        unload: after the largest load, take the load back in reverse order, then off.
    """

    lever_angles_deg: tuple[float, ...] = (10.0, 20.0, 30.0, 40.0, 50.0)
    joint_angles_deg: tuple[float, ...] = (0.0, 20.0, -20.0)
    arms_mm: tuple[float, ...] = (10.0, 20.0, 30.0, 40.0)
    mass_g: float = 0.0
    repeats: int = 2
    fill: float = 0.3
    unload: bool = True

    def __post_init__(self) -> None:
        if not self.lever_angles_deg or not self.joint_angles_deg or not self.arms_mm:
            raise ValueError('lever_angles_deg, joint_angles_deg and arms_mm must not be empty')
        if any(not 0 < a < 120 for a in self.lever_angles_deg):
            raise ValueError(f'lever_angles_deg={self.lever_angles_deg}: each in (0, 120)')
        if any(a <= 0 for a in self.arms_mm):
            raise ValueError(f'arms_mm={self.arms_mm}: each must be > 0')
        if self.mass_g < 0 or self.repeats < 1 or not 0 < self.fill <= 1:
            raise ValueError(f'mass_g={self.mass_g}, repeats={self.repeats}, fill={self.fill}:'
                             ' need mass_g >= 0, repeats >= 1, 0 < fill <= 1')


#: Chapter 4: 10°...50° at 0°, +20°, -20° (the 0° series went on to 80° on the prototype).
THESIS_PROTOCOL = Protocol()
#: A shortened protocol for the demo (a few minutes in simulation).
SHORT_PROTOCOL = Protocol(lever_angles_deg=(10.0, 30.0, 50.0), joint_angles_deg=(0.0, 20.0),
                          arms_mm=(10.0, 20.0, 30.0, 40.0), repeats=1)


@dataclasses.dataclass(frozen=True)
class LoadStep:
    """One hung mass: `index` 0 is the unloaded reference; `branch` says whether the load
    grew into this step ('loading') or shrank ('unloading')."""

    index: int
    mass_kg: float
    arm_m: float
    branch: str = 'loading'


@dataclasses.dataclass(frozen=True)
class Run:
    """One setting of the protocol, solved for this joint."""

    lever_angle_deg: float
    joint_angle_deg: float
    repeat: int
    stiffness_nm_per_rad: float
    linear_range_rad: tuple[float, float]
    steps: tuple[LoadStep, ...]

    @property
    def position_rad(self) -> float:
        return math.radians(self.joint_angle_deg)

    @property
    def name(self) -> str:
        joint = f'{self.joint_angle_deg:+g}'.replace('+', 'p').replace('-', 'm')
        return f'stiffness_lever{self.lever_angle_deg:g}deg_joint{joint}deg_r{self.repeat}'


def stiffness_for_lever_angle(joint: AntagonisticJoint, lever_angle_deg: float,
                              position_rad: float) -> float:
    """Joint stiffness [N·m/rad] with both levers at `lever_angle_deg`, unloaded, at q_0.

    (The link's weight makes the two levers differ slightly once the torque balance is
    solved; this is the stiffness the thesis setting stands for.)
    """
    curve = joint.curve
    deflection = curve.deflection_at_lever_angle(math.radians(lever_angle_deg))
    k_cable = float(curve.stiffness(deflection))
    return 2 * joint.joint_radius_m ** 2 * k_cable + float(joint.link.stiffness(position_rad))


def hanging_mass_torque(mass_kg: float, arm_m: float, position_rad: float) -> float:
    """Torque [N·m, + toward +q] of a mass hung at `arm_m` on the link at angle q."""
    return -mass_kg * GRAVITY * arm_m * math.cos(position_rad)


class Coupling(Protocol_):
    """A joint coupled to others (`experiment.target.FingerCoupling`)."""

    def added_nm_per_rad(self, position_rad: float) -> float: ...

    def met_nm_per_rad(self, stiffness_nm_per_rad: float, position_rad: float) -> float: ...


def plan_runs(joint: AntagonisticJoint, protocol: Protocol,
              coupling: Coupling | None = None) -> list[Run]:
    """Every run of the protocol, in order, with its stiffness, linear range and loads.

    With `coupling` (a joint of a finger, the others held), a lever-angle setting stands
    for its own cables' stiffness plus what the others add there, and the loads are sized
    by the stiffness a load meets (less: the others give).

    Raises:
        InfeasibleRequest: a setting the joint cannot take (names lever angle or position).
    """
    from vsa_ros.model.build import joint_model
    model, runs = joint_model(joint), []
    for q_deg in protocol.joint_angles_deg:
        for lever_deg in protocol.lever_angles_deg:
            q0 = math.radians(q_deg)
            k_own = stiffness_for_lever_angle(joint, lever_deg, q0)
            try:
                setpoint = model.solve([q0], [k_own])
            except InfeasibleRequest as exc:
                raise InfeasibleRequest('lever_angles_deg', lever_deg,
                                        f'at joint angle {q_deg} deg: {exc}') from exc
            low, high = (float(edge[0]) for edge in model.linear_range(setpoint))
            k = k_own if coupling is None else k_own + coupling.added_nm_per_rad(q0)
            mass = protocol.mass_g / 1000.0
            if mass == 0.0:          # largest load uses `fill` of the downward range
                reach = min(q0 - low, high - q0) * protocol.fill
                met = k if coupling is None else coupling.met_nm_per_rad(k, q0)
                mass = met * reach / (GRAVITY * max(protocol.arms_mm) / 1000.0 * math.cos(q0))
            arms = [arm / 1000.0 for arm in protocol.arms_mm]
            steps = (LoadStep(0, 0.0, 0.0),) + tuple(
                LoadStep(i + 1, mass, arm) for i, arm in enumerate(arms))
            if protocol.unload:
                back = [(mass, arm) for arm in reversed(arms[:-1])] + [(0.0, 0.0)]
                steps += tuple(LoadStep(len(steps) + i, m, a, 'unloading')
                               for i, (m, a) in enumerate(back))
            for repeat in range(1, protocol.repeats + 1):
                runs.append(Run(lever_deg, q_deg, repeat, k, (low, high), steps))
    return runs
