"""What makes a setpoint acceptable: one rule for the commander and for every other way in
(the Foxglove bridge checks a client's publish with it, so the client hears the reason).

Unreachable values are not errors here: the commander clamps them (msg_docs).
"""

from __future__ import annotations

import math

__all__ = ['stiffness_setpoint_error', 'position_setpoint_error', 'SETPOINT_RULES']


def stiffness_setpoint_error(value: float) -> str | None:
    """Why `value` [N·m/rad] cannot be a stiffness setpoint, or None."""
    if not math.isfinite(value) or value <= 0.0:
        return f'stiffness_setpoint={value!r} rejected: must be a finite number > 0 N*m/rad'
    return None


def position_setpoint_error(value: float) -> str | None:
    """Why `value` [rad] cannot be a position setpoint, or None."""
    if not math.isfinite(value):
        return f'position_setpoint={value!r} rejected: not a finite number'
    return None


#: Topic (relative name) -> its rule.
SETPOINT_RULES = {'stiffness_setpoint': stiffness_setpoint_error,
                  'position_setpoint': position_setpoint_error}
