"""Streamed motor commands as the simulated drives see them: which command applies at a
physics step, and how old it is (for the velocity extrapolation). No ROS.

The plant steps in ticks of several physics steps; a command made between two ticks must
not act on the steps before it was made (that would put the motors up to a tick ahead of
the path): each step takes, per motor, the newest command made at or before its own
time. A message may carry any subset of the motors (each finger's commander its own).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ['CommandStream']


class CommandStream:
    """Per motor, the newest and the one before: targets [rad], velocities [rad/s] (NaN:
    a position-only command) and when each was made [s, the plant's stamp clock]."""

    def __init__(self, motors: int) -> None:
        self._position = np.zeros((2, motors))           # [previous, newest]
        self._velocity = np.full((2, motors), np.nan)
        self._time = np.full((2, motors), -np.inf)
        self._newest_s = -np.inf          # the latest time any newest command was made
        self._newest_made = np.zeros(motors, bool)
        self._newest_velocity: np.ndarray | None = None   # the newest's, None if all NaN

    def push(self, motors: Sequence[int], positions: Sequence[float],
             velocities: Sequence[float] | None, time_s: float) -> None:
        """A command for these motors, made at `time_s`."""
        index = np.asarray(motors, int)
        for table in (self._position, self._velocity, self._time):
            table[0, index] = table[1, index]
        self._position[1, index] = positions
        self._velocity[1, index] = np.nan if velocities is None else velocities
        self._time[1, index] = time_s
        self._newest_s = float(self._time[1].max())
        self._newest_made = np.isfinite(self._time[1])
        self._newest_velocity = None if np.isnan(self._velocity[1]).all() else \
            self._velocity[1].copy()

    def at(self, t_s: float) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
        """The commands in force at `t_s`: targets, velocities (None where no motor has
        one; NaN for those without) and their ages there [s] (≥ 0; 0 before any)."""
        if t_s >= self._newest_s:            # most physics steps: every newest applies
            return self._position[1].copy(), self._newest_velocity, \
                np.where(self._newest_made, t_s - self._time[1], 0.0)
        later = self._time[1] > t_s
        pick = np.where(later & np.isfinite(self._time[0]), 0, 1)
        columns = np.arange(pick.size)
        time = self._time[pick, columns]
        velocity = self._velocity[pick, columns]
        age = np.where(np.isfinite(time), np.maximum(t_s - time, 0.0), 0.0)
        return self._position[pick, columns], \
            None if np.isnan(velocity).all() else velocity, age
