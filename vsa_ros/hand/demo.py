"""The hand demo's grasp (vsa-demo hand, bench_hand): postures, stiffnesses, disturbance.

The fingers close on the standing cylinder to just past contact (the contact posture of
config/hand.yaml's fingers is about q = (0, 0.25, 0.3) rad), so the force each finger puts
on the object is its stiffness times that small overshoot. The thumb opposes two fingers:
it gets twice their stiffness, and the forces on the object balance. No ROS.
"""

from __future__ import annotations

import numpy as np

from vsa_ros.hand.coupled import CoupledHand

__all__ = ['GRASP_POSITION_RAD', 'OPEN_POSITION_RAD', 'grasp_stiffness', 'THUMB']

#: Per finger (mcp, pip, dip): where the grasp asks the joints to go [rad].
GRASP_POSITION_RAD = (0.05, 0.4, 0.45)
#: Open hand [rad].
OPEN_POSITION_RAD = (0.0, 0.0, 0.0)
#: The finger that opposes the others.
THUMB = 'thumb'
_LOW = (0.4, 0.15, 0.08)
_HIGH = (1.0, 0.4, 0.2)


def grasp_stiffness(hand: CoupledHand, *, low: bool) -> np.ndarray:
    """Requested stiffness per joint [N·m/rad]: compliant (`low`) or firm; the thumb twice."""
    per_finger = np.array(_LOW if low else _HIGH)
    return np.concatenate([per_finger * (2.0 if f.name == THUMB else 1.0)
                           for f in hand.description.fingers])


def move_duration_s(hand: CoupledHand, from_q: np.ndarray, from_k: np.ndarray,
                    to_q: np.ndarray, to_k: np.ndarray, motor_speed_rad_s: float) -> float:
    """A trajectory time that keeps every motor within `motor_speed_rad_s`: the largest
    motor travel over that speed, times 3.5 (a quintic's peak speed is 1.9× its mean, and a
    motor's path in a stiffness change is not straight)."""
    travel = np.abs(hand.solve(to_q, to_k).motor_rad - hand.solve(from_q, from_k).motor_rad)
    return max(1.0, 3.5 * float(travel.max()) / motor_speed_rad_s)
