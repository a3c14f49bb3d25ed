"""The target each cycle's RPDO1 carries, one generator per mode of operation. No ROS.

- `CspSetpoints` (cyclic synchronous position): the demand slews toward the target (or
  along the stream's velocity, for at most MAX_EXTRAPOLATION_S) within the profile
  velocity, every cycle.
- `PpmSetpoints` (profile position): a new target goes out as a set-point handshake
  (controlword bit 4 raised while the drive shows Operation enabled, held until it
  acknowledges with statusword bit 12, then dropped).

Each has its lock: a command (the node's thread) and the cycle meet only here.
"""

from __future__ import annotations

import threading

from vsa_ros.epos4.cia402 import Cw, decode_state, State, SW_SETPOINT_ACK

__all__ = ['CspSetpoints', 'PpmSetpoints', 'MAX_EXTRAPOLATION_S']

#: How long a streamed target's velocity is extrapolated before the demand holds [s].
MAX_EXTRAPOLATION_S = 0.05


class _Setpoints:
    def __init__(self) -> None:
        self._lock = threading.Lock()
        self.target_inc: int | None = None

    def start_at(self, position_inc: int) -> None:
        """The first target: where the drive is (no set-point to hand over yet)."""
        raise NotImplementedError

    def hold(self, position_inc: int) -> None:
        """Stop where the drive is: its measured position the target."""
        raise NotImplementedError

    def set_target(self, target_inc: int, velocity_inc_s: float, now: float) -> None:
        raise NotImplementedError

    def next(self, controlword: int, statusword: int | None, dt_s: float, now: float
             ) -> tuple[int, int]:
        """(controlword, target [inc]) of this cycle's RPDO1."""
        raise NotImplementedError

    @property
    def demand_inc(self) -> float | None:
        """Where the drive is asked to be now [inc] (None before a first position)."""
        return self.target_inc


class CspSetpoints(_Setpoints):
    """Args: the drive's fastest slew [inc/s] (its profile velocity)."""

    def __init__(self, max_speed_inc_s: float) -> None:
        super().__init__()
        self._max_speed = max_speed_inc_s
        self._demand_inc: float | None = None
        self._velocity_inc_s = 0.0               # the stream's velocity at the target
        self._target_time = 0.0

    @property
    def demand_inc(self) -> float | None:
        return self._demand_inc

    def start_at(self, position_inc: int) -> None:
        self.hold(position_inc)

    def hold(self, position_inc: int) -> None:
        with self._lock:
            self.target_inc, self._demand_inc = position_inc, float(position_inc)
            self._velocity_inc_s = 0.0

    def set_target(self, target_inc: int, velocity_inc_s: float, now: float) -> None:
        with self._lock:
            self.target_inc, self._velocity_inc_s, self._target_time = \
                target_inc, velocity_inc_s, now

    def next(self, controlword: int, statusword: int | None, dt_s: float, now: float
             ) -> tuple[int, int]:
        with self._lock:
            limit = self._max_speed * dt_s
            age = min(now - self._target_time, MAX_EXTRAPOLATION_S)
            error = self.target_inc + self._velocity_inc_s * age - self._demand_inc
            self._demand_inc += min(max(error, -limit), limit)
            return controlword, int(round(self._demand_inc))


class PpmSetpoints(_Setpoints):
    def __init__(self) -> None:
        super().__init__()
        self._pending = False                  # a target not yet handed over
        self._sent: int | None = None          # the target of a handshake in progress

    def start_at(self, position_inc: int) -> None:
        with self._lock:
            self.target_inc = position_inc

    def hold(self, position_inc: int) -> None:
        with self._lock:
            self.target_inc, self._pending = position_inc, True

    def set_target(self, target_inc: int, velocity_inc_s: float, now: float) -> None:
        with self._lock:
            if target_inc != self.target_inc:
                self.target_inc, self._pending = target_inc, True

    def next(self, controlword: int, statusword: int | None, dt_s: float, now: float
             ) -> tuple[int, int]:
        with self._lock:
            target, cw = self.target_inc, controlword
            acked = bool((statusword or 0) & SW_SETPOINT_ACK)
            if self._sent is not None:
                if acked:                                       # handshake done: bit 4 low
                    self._pending = self.target_inc != self._sent
                    self._sent = None
                else:
                    target = self._sent
                    cw |= Cw.NEW_SETPOINT | Cw.CHANGE_IMMEDIATELY
            elif cw == Cw.ENABLE_OPERATION and self._pending and not acked and \
                    statusword is not None and \
                    decode_state(statusword) is State.OPERATION_ENABLED:
                # A set-point counts only in Operation enabled, as the drive reports it:
                # never in the frame that asks for it.
                cw |= Cw.NEW_SETPOINT | Cw.CHANGE_IMMEDIATELY         # 0x3F: absolute, now
                self._sent = target
            return cw, target
