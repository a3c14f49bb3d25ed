"""The demo's postures and stiffnesses (vsa-demo DESCRIPTION, bench_hand): the hand's grasp,
and the same bend of any description's fingers.

The fingers close on the standing cylinder to just past contact (the contact posture of
config/hand.yaml's fingers is about q = (0, 0.25, 0.3) rad), so the force each finger puts
on the object is its stiffness times that small overshoot. The thumb opposes two fingers:
it gets twice their stiffness, and the forces on the object balance. No ROS.
"""

from __future__ import annotations

import numpy as np

from vsa_ros.control.trajectory import (
    DesiredState,
    MotionLimits,
    plan_trajectory,
    STIFFNESS_SUFFIX,
    TrajectoryRejected,
    TrajectoryRequest,
)
from vsa_ros.model.coupled import CoupledModel

__all__ = ['GRASP_POSITION_RAD', 'OPEN_POSITION_RAD', 'grasp_stiffness', 'bend_position',
           'THUMB', 'move_duration_s']

#: Per finger (mcp, pip, dip): where the grasp asks the joints to go [rad].
GRASP_POSITION_RAD = (0.05, 0.4, 0.45)
#: Open hand [rad].
OPEN_POSITION_RAD = (0.0, 0.0, 0.0)
#: The finger that opposes the others.
THUMB = 'thumb'
_LOW = (0.4, 0.15, 0.08)
_HIGH = (1.0, 0.4, 0.2)


def grasp_stiffness(hand: CoupledModel, *, low: bool) -> np.ndarray:
    """Requested stiffness per joint [N·m/rad]: compliant (`low`) or firm; the thumb twice.
    A finger of other than three joints takes (mcp, pip, dip)'s from its tip inward."""
    return _per_finger(hand, np.array(_LOW if low else _HIGH), 2.0)


def bend_position(hand: CoupledModel) -> np.ndarray:
    """The grasp's posture of every finger [rad] (from the tip inward, as
    `grasp_stiffness`): the bend of the demo of a description with no object."""
    return _per_finger(hand, np.array(GRASP_POSITION_RAD), 1.0)


def _per_finger(hand: CoupledModel, values: np.ndarray, thumb_factor: float) -> np.ndarray:
    return np.concatenate([np.resize(values[::-1], len(f.joint_names))[::-1]
                           * (thumb_factor if f.name == THUMB else 1.0)
                           for f in hand.description.fingers])


def move_duration_s(hand: CoupledModel, from_q: np.ndarray, from_k: np.ndarray,
                    to_q: np.ndarray, to_k: np.ndarray, limits: MotionLimits,
                    margin: float = 1.3, minimum_s: float = 1.5) -> float:
    """A trajectory time the commander accepts for this move [s]: planned here as the
    commander plans it (`plan_trajectory` with its `limits`), lengthened until no
    motor needs more than the speed limit, then `margin` longer.

    Raises:
        TrajectoryRejected: the move is refused for another reason than its speed.
    """
    names = hand.joint_names
    columns = {**dict(zip(names, to_q, strict=True)),
               **{f'{n}{STIFFNESS_SUFFIX}': k for n, k in zip(names, to_k, strict=True)}}
    travel = np.abs(hand.solve(to_q, to_k).motor_rad - hand.solve(from_q, from_k).motor_rad)
    seconds = max(minimum_s / margin, 2.0 * float(travel.max()) / limits.max_motor_speed_rad_s)
    for _ in range(12):
        request = TrajectoryRequest(tuple(columns), (seconds,), (tuple(columns.values()),))
        try:
            plan_trajectory(hand, request, DesiredState(from_q, from_k), limits, 0.0)
            return round(margin * seconds, 2)
        except TrajectoryRejected as exc:
            if 'too fast' not in exc.reason:
                raise
            seconds *= 1.5
    raise TrajectoryRejected(-1, 'time_from_start', seconds, 'no duration up to '
                             f'{seconds:.3g} s is slow enough')
