"""Streamed motor commands as the simulated drives see them: which command applies at a
physics step, and how old it is (for the velocity extrapolation). No ROS.

The plant steps in ticks of several physics steps; a command made between two ticks must
not act on the steps before it was made (that would put the motors up to a tick ahead of
the path): each step takes the newest command made at or before its own time.
"""

from __future__ import annotations

import dataclasses
import math

__all__ = ['MotorCommand', 'CommandStream']


@dataclasses.dataclass(frozen=True)
class MotorCommand:
    """Targets [rad], velocities [rad/s] (None: a position-only command) and when it was
    made (its stamp, or when it arrived if it has none) on the plant's stamp clock [s]."""

    positions: tuple[float, float]
    velocities: tuple[float, float] | None
    time_s: float


class CommandStream:
    def __init__(self, initial: tuple[float, float] = (0.0, 0.0)) -> None:
        self._newest = MotorCommand(initial, None, -math.inf)
        self._previous: MotorCommand | None = None

    @property
    def newest(self) -> MotorCommand:
        return self._newest

    def push(self, command: MotorCommand) -> None:
        self._previous, self._newest = self._newest, command

    def at(self, t_s: float) -> tuple[MotorCommand, float]:
        """The command in force at `t_s` and its age there [s] (≥ 0)."""
        command = self._newest
        if command.time_s > t_s and self._previous is not None:
            command = self._previous
        return command, max(t_s - command.time_s, 0.0) if math.isfinite(command.time_s) \
            else 0.0
