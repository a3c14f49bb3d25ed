"""What every simulated plant offers its node (`nodes.plant`), whatever its physics: the
analytic joint (`sim.plant.AnalyticPlant`, N = 1) or MuJoCo (`sim.mujoco_plant`, any
description). The motors are the shared motor model's (`sim.motors.Motors`). No ROS.
"""

from __future__ import annotations

from collections.abc import Generator
import dataclasses
from typing import Protocol

import numpy as np

__all__ = ['Plant', 'Readout']


@dataclasses.dataclass(frozen=True)
class Readout:
    """True values of a plant, in its description's order.

    Attributes:
        time_s: sim time. position_rad, velocity_rad_s: per joint.
        motor_rad, motor_rad_s: per cable's motor (gearhead output).
        deflection_m, tension_n, lever_rad: per cable.
        object_xyz_m: where the object is ([] without one).
        contact_force_n: normal force of each finger on the object (per finger).
        stiffness_nm_per_rad: each joint's true stiffness (K's diagonal) where the plant
            has it at no cost; None: the node takes it from the true model.
    """

    time_s: float
    position_rad: np.ndarray
    velocity_rad_s: np.ndarray
    motor_rad: np.ndarray
    motor_rad_s: np.ndarray
    deflection_m: np.ndarray
    tension_n: np.ndarray
    lever_rad: np.ndarray
    object_xyz_m: np.ndarray
    contact_force_n: np.ndarray
    stiffness_nm_per_rad: np.ndarray | None = None


class Plant(Protocol):
    """A simulated description: `truth` the coupled model it runs (its names, routing and
    mechanisms), its `motors`, a physics step `dt` [s]."""

    truth: object
    motors: object
    dt: float

    @property
    def time_s(self) -> float: ...

    def set_state(self, position_rad: np.ndarray, motor_rad: np.ndarray) -> None: ...

    def step(self, target_rad: np.ndarray, *, target_velocity_rad_s: np.ndarray | None = None,
             command_age_s: float = 0.0, joint_torque_nm: np.ndarray | None = None,
             object_force_n: np.ndarray | None = None) -> None:
        """Advance by `dt`: the motors toward their targets, the cables, the links."""

    def readout(self) -> Readout: ...

    def restoring_stiffness(self, displacement_rad: float = 1e-3) -> np.ndarray:
        """K [N·m/rad] at the current state from the plant's own forces, motors held."""

    def stiffness_probe(self, probe_nm: float = 0.005, max_settle_steps: int = 3000,
                        slice_steps: int = 200) -> Generator[int, None, np.ndarray]:
        """K as a bench measures it (pushes, motors held), in slices; returns K."""

    def object_pose(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The object's position and orientation (w, x, y, z), None without one."""
