"""CPU of a process and its children (a commander plans in a child process of its own)."""

from __future__ import annotations

import time

import psutil


def _tree_cpu_s(process: psutil.Process) -> float:
    total = 0.0
    for p in [process, *process.children(recursive=True)]:
        try:
            times = p.cpu_times()
        except psutil.NoSuchProcess:
            continue
        total += times.user + times.system
    return total


def tree_cpu_pct(pid: int, seconds: float) -> float:
    """Percent of one core used by process `pid` and its children over `seconds` of the
    wall (a child that ends in between drops its part)."""
    process = psutil.Process(pid)
    before, start = _tree_cpu_s(process), time.monotonic()
    time.sleep(seconds)
    return 100.0 * (_tree_cpu_s(process) - before) / (time.monotonic() - start)


#: Above this share of one core busy with other work a benchmark's figures are marked as
#: measured under load.
BUSY_PCT = 25.0


def machine_busy_pct(seconds: float = 1.0) -> float:
    """Percent of one core the machine spent on other processes over `seconds` (this
    process sleeps meanwhile): a benchmark's figures depend on it."""
    before = psutil.cpu_times()
    time.sleep(seconds)
    after = psutil.cpu_times()
    busy = sum(getattr(after, f) - getattr(before, f)
               for f in ('user', 'nice', 'system', 'irq', 'softirq', 'steal'))
    wall = sum(after) - sum(before)
    return 100.0 * psutil.cpu_count() * busy / wall if wall > 0 else 0.0


class StealMeter:
    """The share of the machine's CPU time the hypervisor gave to others (steal) from its
    making to `pct`: a VM's figures are slower by about that much, whatever the code."""

    def __init__(self) -> None:
        self._before = psutil.cpu_times()

    def pct(self) -> float:
        after = psutil.cpu_times()
        wall = sum(after) - sum(self._before)
        return 100.0 * (after.steal - self._before.steal) / wall if wall > 0 else 0.0


def reference_loop_s() -> float:
    """CPU seconds of a fixed pure-Python loop (10⁷ squares summed), best of three: how fast
    this machine runs Python now. This VM ran such a loop 1.5 times slower in one hour than
    in another of the same day, with no steal reported: figures taken at different times
    compare only beside it."""
    best = float('inf')
    for _ in range(3):
        start = time.thread_time()
        sum(i * i for i in range(10 ** 7))
        best = min(best, time.thread_time() - start)
    return best


def load_line(busy_pct: float) -> str:
    """The line a benchmark prints first: whether it ran on an idle machine, and how fast
    the machine runs Python (`reference_loop_s`)."""
    state = 'UNDER LOAD: figures below are not idle figures' if busy_pct > BUSY_PCT else 'idle'
    return f'machine: {psutil.cpu_count()} cores, {busy_pct:.0f} % of one core busy with other ' \
        f'processes before the run ({state}); reference loop {reference_loop_s():.2f} s of ' \
        'CPU (10^7 squares summed: the lower, the faster the machine runs Python now)'
