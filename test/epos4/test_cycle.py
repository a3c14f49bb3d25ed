"""The one cycle thread of a process's buses (`epos4.cycle`) and its real-time settings."""

import os
import threading
import time

import pytest

from vsa_ros.epos4.cycle import apply_realtime, Cycler, RealtimeRefused, RealtimeSettings
from vsa_ros.epos4.params import realtime_settings
from vsa_ros.params import ParameterError


class _Bus:
    def __init__(self, cycle_hz, stall_at=None):
        self.cycle_hz, self.times, self.threads, self._stall_at = cycle_hz, [], set(), stall_at

    def cycle_once(self, now):
        self.times.append(now)
        self.threads.add(threading.current_thread().name)
        if len(self.times) == self._stall_at:
            time.sleep(0.02)                 # one cycle that overran by 20 periods


def _wait(predicate, timeout=10.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not predicate():
        time.sleep(0.01)
    return predicate()


def test_one_thread_cycles_every_bus_at_its_own_period_and_stops_one_removed():
    fast, slow = _Bus(1000.0, stall_at=10), _Bus(100.0)
    cycler = Cycler()
    try:
        cycler.add(fast)
        cycler.add(slow)
        assert _wait(lambda: len(slow.times) >= 5 and len(fast.times) >= 12)
        assert fast.threads == slow.threads == {'epos4-cycle'}
        # after the overrun the cycles go on a period apart from its end, not in a burst to
        # catch up: the k-th after it comes no sooner than k periods after the 20 ms stall
        # (a late wake-up may shorten one gap, never the count)
        after_stall = [t - fast.times[9] for t in fast.times[10:]]
        assert all(gap >= 0.02 + k * 1e-3 - 1e-6 for k, gap in enumerate(after_stall, 1)), \
            after_stall[:5]
        cycler.remove(slow)
        count = len(slow.times)
        seen = len(fast.times)
        assert _wait(lambda: len(fast.times) > seen + 20)
        assert len(slow.times) == count
    finally:
        cycler.stop()


def test_an_affinity_the_system_has_no_cpu_for_is_refused_naming_it():
    cycler = Cycler(RealtimeSettings(cpus=(4095,)))
    with pytest.raises(RealtimeRefused, match=r'cpu_affinity=\[4095\]: refused by the system'):
        cycler.add(_Bus(100.0))
    cycler.stop()


def test_a_realtime_priority_is_applied_or_refused_naming_what_it_needs():
    outcome = {}

    def run():
        try:
            first_cpu = sorted(os.sched_getaffinity(0))[0]
            apply_realtime(RealtimeSettings(priority=10, cpus=(first_cpu,)))
            outcome['policy'] = os.sched_getscheduler(0)
            outcome['cpus'] = os.sched_getaffinity(0)
        except RealtimeRefused as exc:
            outcome['refused'] = str(exc)
    thread = threading.Thread(target=run)
    thread.start()
    thread.join()
    if 'refused' in outcome:                 # an unprivileged user: said, with the remedy
        assert 'realtime_priority=10' in outcome['refused'] and 'CAP_SYS_NICE' in \
            outcome['refused']
    else:
        assert outcome['policy'] == os.SCHED_FIFO and len(outcome['cpus']) == 1


@pytest.mark.parametrize('text, error', [('1,x', 'CPU numbers separated by commas'),
                                         ('-1', 'CPU numbers are >= 0')])
def test_the_drivers_cpu_list_is_checked_naming_the_parameter(text, error):
    with pytest.raises(ParameterError, match=rf'cycle_cpu_affinity.*{error}'):
        realtime_settings({'cycle_cpu_affinity': text, 'cycle_realtime_priority': 0})
    assert realtime_settings({'cycle_cpu_affinity': ' 0, 1', 'cycle_realtime_priority': 5}) == \
        RealtimeSettings(5, (0, 1))
