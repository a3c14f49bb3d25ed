"""Which joint an experiment runs on: a joint of a description (the single joint by
default), its names, its plant, the model it is planned with. No ROS."""

from __future__ import annotations

from collections.abc import Mapping
import dataclasses
from pathlib import Path

import numpy as np

from vsa_ros.description.description import (
    Description,
    description_path,
    JointChannels,
    load_description,
)
from vsa_ros.model.antagonistic import AntagonisticJoint
from vsa_ros.model.coupled import CoupledModel, JointInfeasible, Setpoint

__all__ = ['ExperimentTarget', 'FingerCoupling', 'experiment_target']


@dataclasses.dataclass(frozen=True)
class ExperimentTarget:
    """One joint of a description, on the plant the experiment starts (or finds)."""

    name: str                      # as given: joint, finger, hand or a file
    path: Path
    description: Description
    channels: JointChannels
    plant: str                     # analytic (the single joint's physics) or mujoco

    @property
    def namespace(self) -> str:
        return self.description.namespace

    @property
    def load_topic(self) -> str:
        """The sim's external torque on the joint (Float64 [N·m])."""
        return self.channels.topic('sim/external_torque')

    @property
    def finger(self) -> str:
        return self.description.finger_of(self.channels.joint)

    def finger_model(self, param_files: tuple = ()) -> CoupledModel:
        """Its finger as the description's commander believes it: its mechanism files'
        curves, radii, links and limits, then each parameter file (a calibrated.yaml) on
        top, as the commander reads them."""
        from vsa_ros.model.build import believed_model
        return believed_model(str(self.path), self.description.routing_name, (self.finger,),
                              tuple(map(str, param_files)))

    def model(self, param_files: tuple = ()) -> AntagonisticJoint:
        """The joint's own model (`finger_model`'s)."""
        hand = self.finger_model(param_files)
        return hand.joints[hand.joint_names.index(self.channels.joint)]

    def inertia_kg_m2(self, position_rad: float = 0.0) -> float:
        """What an excitation of the joint moves about its axis [kg·m²]: its link and the
        links beyond it, the finger at `position_rad` elsewhere 0 (M_ii of the chain)."""
        hand = self.finger_model()
        i = hand.joint_names.index(self.channels.joint)
        q, unit = np.zeros(hand.size), np.zeros(hand.size)
        q[i], unit[i] = position_rad, 1.0
        return float(hand.chain.inverse_dynamics(q, np.zeros(hand.size), unit)[i])

    def coupling(self, held: Mapping[str, tuple[float, float]]) -> FingerCoupling:
        """How the other joints of its finger, held at `held` (joint -> (k, q₀)) by their
        motors, change what the protocol sets and measures on it.

        Raises:
            ValueError: a joint of the finger missing from `held`.
        """
        hand = self.finger_model()
        names = hand.joint_names
        missing = [n for n in names if n != self.channels.joint and n not in held]
        if missing:
            raise ValueError(f"no setpoint known for {missing} (the commander's diagnostics)")
        return FingerCoupling(hand, names.index(self.channels.joint), dict(held))

    def topics(self) -> list[str]:
        """What a run's bag records (relative names)."""
        from vsa_ros.description.topics import description_topics
        return description_topics(self.description)

    def bringup(self) -> list[str]:
        """The vsa-bringup arguments that start it in simulation."""
        return [str(self.path), 'sim', '--plant', self.plant, '--no-object']

    def settings(self) -> dict[str, str]:
        """What a bag's metadata keeps of it."""
        return {'description': self.name, 'plant': self.plant, **self.channels.settings()}


@dataclasses.dataclass(frozen=True)
class FingerCoupling:
    """A joint of a coupled finger, the others held: what the thesis' lever-angle
    settings stand for there, and what a load meets (`plan_runs`' `coupling`)."""

    hand: CoupledModel           # the finger alone
    index: int
    held: dict[str, tuple[float, float]]

    def _setpoint(self, stiffness_nm_per_rad: float, position_rad: float) -> Setpoint:
        names, i = self.hand.joint_names, self.index
        k = [stiffness_nm_per_rad if j == i else self.held[n][0] for j, n in enumerate(names)]
        q = [position_rad if j == i else self.held[n][1] for j, n in enumerate(names)]
        try:
            return self.hand.solve(q, k)
        except JointInfeasible as exc:
            if exc.joint == names[i]:
                raise
            raise ValueError(f'{exc}: with {names[i]} at {stiffness_nm_per_rad:.4g} N*m/rad the '
                             f'other joints cannot stay where they are held (hold them '
                             'stiffer: --hold-stiffness)') from exc

    def added_nm_per_rad(self, position_rad: float) -> float:
        """The joint's K_ii beyond its own two cables and its own link's weight: the
        distal cables crossing it and the chain's gravity (independent of its own k)."""
        try:       # its own k: any in reach will do; the least asks least of the others
            setpoint = self._setpoint(1e-6, position_rad)
        except JointInfeasible as exc:
            if exc.reachable is None or exc.joint != self.hand.joint_names[self.index]:
                raise
            setpoint = self._setpoint(exc.reachable[0] * (1 + 1e-9), position_rad)
        i, joint = self.index, self.hand.joints[self.index]
        _, slope = self.hand.tensions(setpoint.deflection_m)
        own = joint.joint_radius_m ** 2 * (slope[2 * i] + slope[2 * i + 1])
        return float(setpoint.stiffness_matrix_nm_per_rad[i, i] - own
                     - joint.link.stiffness(position_rad))

    def met_nm_per_rad(self, stiffness_nm_per_rad: float, position_rad: float) -> float:
        """What a load on the joint meets at (k, q₀), the others giving: 1/C_ii of the
        model, C = K⁻¹ [N·m/rad]."""
        compliance = np.linalg.inv(self._setpoint(stiffness_nm_per_rad, position_rad)
                                   .stiffness_matrix_nm_per_rad)
        return float(1.0 / compliance[self.index, self.index])


def experiment_target(description: str, joint: str | None = None,
                      plant: str | None = None) -> ExperimentTarget:
    """The joint `joint` of `description` (a name in config/ or a file).

    Raises:
        FileNotFoundError: no such description.
        ValueError: no such joint, none named where there are several, or the analytic
            plant for a description other than the single joint's.
    """
    path = description_path(description)
    hand = load_description(path)
    names = hand.joint_names
    if joint is None:
        if len(names) > 1:
            raise ValueError(f'--joint: {path.name} has {len(names)} joints; give one of '
                             f'{names}')
        joint = names[0]
    if joint not in names:
        raise ValueError(f'--joint {joint}: not a joint of {path} ({names})')
    plant = plant or hand.plant
    from vsa_ros.description.description import PLANTS
    if (PLANTS[plant] or len(names)) < len(names):
        raise ValueError(f'--plant {plant}: simulates {PLANTS[plant]} joint(s), not the '
                         f'{len(names)} of {path.name}')
    return ExperimentTarget(description, path, hand, hand.channels(joint), plant)
