"""Fixed-rate loops without drift (sleep to the next deadline, skip ahead when late), and
the time a late tick may judge sensor ages at."""

from __future__ import annotations

from collections.abc import Callable
import time

__all__ = ['wait_next', 'PreviousTick', 'wait_on_clock', 'WALL_FACTOR']

#: How much longer than a wait on a node's clock (sim time) a wait may take on the wall.
WALL_FACTOR = 20.0


def wait_next(deadline_s: float, period_s: float) -> float:
    """Sleep until `deadline_s` + `period_s` (monotonic clock); returns that new deadline.

    A loop that fell behind restarts from now instead of bursting to catch up.
    """
    deadline_s += period_s
    delay = deadline_s - time.monotonic()
    if delay > 0:
        time.sleep(delay)
        return deadline_s
    return time.monotonic()


def wait_on_clock(now_ns: Callable[[], int], predicate: Callable[[], object],
                  timeout_s: float, period_s: float = 0.02) -> bool:
    """Until `predicate()` holds or `timeout_s` of the clock `now_ns` (a node's: sim time
    when the node follows /clock) have passed, so that a slow sim stretches the deadline
    with it; at most `WALL_FACTOR` times as long, plus 10 s, on the wall, so that a
    stalled sim does not hang the caller. Whether the predicate held."""
    until = now_ns() + int(timeout_s * 1e9)
    wall = time.monotonic() + WALL_FACTOR * timeout_s + 10.0
    while now_ns() < until and time.monotonic() < wall:
        if predicate():
            return True
        time.sleep(period_s)
    return bool(predicate())


class PreviousTick:
    """When a periodic check may judge sensor ages: at the previous tick, not at this one.

    A tick that comes late (its executor was busy, or starved of CPU) runs before the
    messages that arrived meanwhile, which wait in the queue behind it; judged at the tick
    before, they count as on time. A sensor that really stopped is found one tick later.
    """

    def __init__(self) -> None:
        self._previous_s: float | None = None

    def judge(self, now_s: float) -> float:
        """The time to judge ages at [s] (`now_s` at the first tick); remembers `now_s`."""
        judged = now_s if self._previous_s is None else self._previous_s
        self._previous_s = now_s
        return judged
