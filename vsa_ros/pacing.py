"""Fixed-rate loops without drift (sleep to the next deadline, skip ahead when late), and
the time a late tick may judge sensor ages at."""

from __future__ import annotations

import time

__all__ = ['wait_next', 'PreviousTick']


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
