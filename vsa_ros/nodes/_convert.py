"""Messages <-> plain values, with the checks that name the bad field."""

from __future__ import annotations

from collections.abc import Sequence
import math

from builtin_interfaces.msg import Duration, Time
import numpy as np
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

__all__ = ['MalformedMessage', 'joint_positions', 'joint_velocities', 'make_joint_state',
           'make_trajectory', 'matrix_message', 'stamp_s']


class MalformedMessage(ValueError):
    """A message that cannot be used; names the field and the value."""

    def __init__(self, field: str, value: object, reason: str) -> None:
        self.field, self.value = field, value
        super().__init__(f'{field}={value!r}: {reason}')


def joint_positions(msg: JointState, required: Sequence[str], *,
                    finite: bool = False) -> dict[str, float]:
    """Positions of the `required` joints from a JointState (NaN allowed unless `finite`).

    Raises:
        MalformedMessage: names and positions of different lengths, velocity/effort neither
            empty nor matching, a duplicated name, a required name missing, or (with
            `finite`) a position that is not a finite number.
    """
    names, positions = list(msg.name), list(msg.position)
    if len(names) != len(positions):
        raise MalformedMessage('position', f'{len(positions)} values',
                               f'{len(names)} names: lengths differ')
    for field in ('velocity', 'effort'):
        n = len(getattr(msg, field))
        if n not in (0, len(names)):
            raise MalformedMessage(field, f'{n} values', f'{len(names)} names: lengths differ')
    if len(set(names)) != len(names):
        raise MalformedMessage('name', names, 'duplicated joint name')
    missing = [n for n in required if n not in names]
    if missing:
        raise MalformedMessage('name', names, f'missing {missing}')
    values = {n: float(positions[names.index(n)]) for n in required}
    if finite and not all(math.isfinite(v) for v in values.values()):
        raise MalformedMessage('position', values, 'non-finite position')
    return values


def joint_velocities(msg: JointState, required: Sequence[str]) -> dict[str, float] | None:
    """Velocities of the `required` joints, or None when the message carries none (call
    after `joint_positions`, which checks names and lengths).

    Raises:
        MalformedMessage: a velocity that is not a finite number.
    """
    if not len(msg.velocity):
        return None
    names = list(msg.name)
    values = {n: float(msg.velocity[names.index(n)]) for n in required}
    if not all(math.isfinite(v) for v in values.values()):
        raise MalformedMessage('velocity', values, 'non-finite velocity')
    return values


def make_joint_state(stamp: Time, names: Sequence[str], positions: Sequence[float],
                     velocities: Sequence[float] = (), efforts: Sequence[float] = ()
                     ) -> JointState:
    msg = JointState()
    msg.header.stamp = stamp
    msg.name = list(names)
    msg.position = _floats(positions)
    msg.velocity = _floats(velocities)
    msg.effort = _floats(efforts)
    return msg


def _floats(values: Sequence[float]) -> list[float]:
    """Python floats of a sequence; an array in one call (every message of every tick)."""
    if isinstance(values, np.ndarray):
        return values.astype(float, copy=False).tolist()
    return [float(v) for v in values]


def stamp_s(stamp: Time | Duration) -> float:
    """A header stamp (or a Duration) in seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


def matrix_message(matrix: np.ndarray, label: str) -> Float64MultiArray:
    """A square matrix as Float64MultiArray, row-major, both dimensions labelled."""
    n = matrix.shape[0]
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=label, size=n, stride=n * n),
                      MultiArrayDimension(label=label, size=n, stride=n)]
    msg.data = [float(v) for v in matrix.ravel()]
    return msg


def make_trajectory(times_s: Sequence[float], columns: dict[str, Sequence[float]],
                    velocities: dict[str, Sequence[float]] | None = None,
                    start: Time | None = None) -> JointTrajectory:
    """A JointTrajectory: one column of positions per joint name (for this joint
    `finger_joint` [rad] and `finger_joint_stiffness` [N·m/rad]), optional velocities,
    times from the start [s]; `start` None = on receipt."""
    msg = JointTrajectory()
    if start is not None:
        msg.header.stamp = start
    msg.joint_names = list(columns)
    for i, t in enumerate(times_s):
        point = JointTrajectoryPoint()
        point.positions = [float(columns[n][i]) for n in columns]
        if velocities:
            point.velocities = [float(velocities[n][i]) for n in columns]
        sec = math.floor(t)
        point.time_from_start = Duration(sec=int(sec), nanosec=int(round((t - sec) * 1e9)))
        msg.points.append(point)
    return msg
