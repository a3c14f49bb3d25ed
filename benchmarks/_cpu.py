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
