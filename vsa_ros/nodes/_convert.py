"""Messages <-> plain values, with the checks that name the bad field."""

from __future__ import annotations

from collections.abc import Sequence
import math

from builtin_interfaces.msg import Time
from sensor_msgs.msg import JointState

__all__ = ['MalformedMessage', 'joint_positions', 'make_joint_state']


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


def make_joint_state(stamp: Time, names: Sequence[str], positions: Sequence[float],
                     velocities: Sequence[float] = (), efforts: Sequence[float] = ()
                     ) -> JointState:
    msg = JointState()
    msg.header.stamp = stamp
    msg.name = list(names)
    msg.position = [float(v) for v in positions]
    msg.velocity = [float(v) for v in velocities]
    msg.effort = [float(v) for v in efforts]
    return msg
