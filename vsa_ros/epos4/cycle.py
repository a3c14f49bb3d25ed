"""One thread that runs the cycle of every bus of a process, each at its own rate: a
wake-up per period for all of them instead of a thread and a wake-up per bus. No ROS.

The thread may run at a real-time priority (SCHED_FIFO) and on chosen CPUs where the
system permits it (hardware: `RealtimeSettings`); it is refused with a message that says
what the system lacks otherwise.
"""

from __future__ import annotations

import dataclasses
import os
import threading
import time
from typing import Protocol

__all__ = ['Cycled', 'Cycler', 'RealtimeSettings', 'RealtimeRefused', 'apply_realtime']


class Cycled(Protocol):
    """What a cycler runs: one bus's cycle at `now` [monotonic s]."""

    cycle_hz: float

    def cycle_once(self, now: float) -> None: ...


class RealtimeRefused(OSError):
    """The system does not permit the real-time priority or affinity asked."""


@dataclasses.dataclass(frozen=True)
class RealtimeSettings:
    """The cycle thread's scheduling: SCHED_FIFO `priority` (1-99, 0: the default policy)
    and the CPUs it may run on (empty: any)."""

    priority: int = 0
    cpus: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        if not 0 <= self.priority <= 99:
            raise ValueError(f'realtime_priority={self.priority}: must be 0 (off) ... 99')
        if any(c < 0 for c in self.cpus):
            raise ValueError(f'cpu_affinity={list(self.cpus)}: CPU numbers are >= 0')


def apply_realtime(settings: RealtimeSettings) -> None:
    """Apply `settings` to the calling thread.

    Raises:
        RealtimeRefused: the system refused (names what was asked and why).
    """
    if settings.cpus:
        try:
            os.sched_setaffinity(0, settings.cpus)
        except (OSError, ValueError) as exc:
            raise RealtimeRefused(f'cpu_affinity={list(settings.cpus)}: refused by the system '
                                  f'({exc}); this machine has CPUs '
                                  f'{sorted(os.sched_getaffinity(0))}') from exc
    if settings.priority:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(settings.priority))
        except (OSError, AttributeError) as exc:
            raise RealtimeRefused(f'realtime_priority={settings.priority}: SCHED_FIFO refused '
                                  f'by the system ({exc}); it needs CAP_SYS_NICE or an rtprio '
                                  'limit (/etc/security/limits.conf)') from exc


class Cycler:
    """The thread that runs `cycle_once` of every bus added, each at its period.

    A bus whose cycle fell behind restarts from now instead of bursting to catch up.

    Args:
        realtime: the thread's scheduling (applied as it starts; `start` raises
            RealtimeRefused when the system refuses it).
    """

    def __init__(self, realtime: RealtimeSettings = RealtimeSettings()) -> None:
        self._realtime = realtime
        self._due: dict[Cycled, float] = {}
        self._lock = threading.Lock()
        self._changed = threading.Event()
        self._thread: threading.Thread | None = None
        self._started = threading.Event()
        self._refused: RealtimeRefused | None = None
        self._running = False

    def add(self, bus: Cycled) -> None:
        """Run `bus`'s cycle from now on (its first at once)."""
        with self._lock:
            self._due[bus] = time.monotonic()
        self._start()
        self._changed.set()

    def remove(self, bus: Cycled) -> None:
        """No more cycles of `bus` (returns once none is running)."""
        with self._lock:
            self._due.pop(bus, None)

    def stop(self) -> None:
        self._running = False
        self._changed.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=1.0)

    def _start(self) -> None:
        if self._thread is not None:
            return
        self._running = True
        self._thread = threading.Thread(target=self._run, name='epos4-cycle', daemon=True)
        self._thread.start()
        self._started.wait()
        if self._refused is not None:
            self._thread, refused = None, self._refused
            raise refused

    def _run(self) -> None:
        try:
            apply_realtime(self._realtime)
        except RealtimeRefused as exc:
            self._refused = exc
            self._started.set()
            return
        self._started.set()
        while self._running:
            with self._lock:
                now = time.monotonic()
                for bus, due in self._due.items():
                    if due <= now:
                        bus.cycle_once(now)
                        period = 1.0 / bus.cycle_hz
                        due += period
                        self._due[bus] = due if due > time.monotonic() else \
                            time.monotonic() + period
                wake = min(self._due.values(), default=now + 1.0)
            delay = wake - time.monotonic()
            if delay > 0:
                if self._changed.wait(delay):
                    self._changed.clear()
