"""Fixed-rate loops without drift: sleep to the next deadline, skip ahead when late."""

from __future__ import annotations

import time

__all__ = ['wait_next']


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
