"""Planning off the control loop's thread, and the trajectory's clock (JTC semantics)."""

import functools
import os
import signal
import threading

import pytest

from vsa_ros.control.planning import PlanJob, Planner
from vsa_ros.control.trajectory import trajectory_start, TrajectoryRejected, TrajectoryRequest


def _wait_results(planner, count, timeout=5.0):
    results, pause = [], threading.Event()
    for _ in range(int(timeout / 0.01)):
        results += planner.take()
        if len(results) >= count:
            break
        pause.wait(0.01)
    return results


def test_a_job_runs_on_the_worker_and_its_result_comes_back():
    woken = threading.Event()
    planner = Planner(on_done=woken.set)
    caller = threading.get_ident()
    ran_on = []
    planner.submit(PlanJob(7, lambda: ran_on.append(threading.get_ident()) or 'plan'))
    assert woken.wait(5.0)
    assert planner.take() == [(7, 'plan')]
    assert ran_on and ran_on[0] != caller
    planner.close()


def test_an_exception_is_handed_back_not_raised_in_the_worker():
    planner = Planner()

    def fail():
        raise TrajectoryRejected(2, 'positions[x]', 1.0, 'no')
    planner.submit(PlanJob(1, fail))
    results = _wait_results(planner, 1)
    assert isinstance(results[0][1], TrajectoryRejected) and results[0][0] == 1
    planner.submit(PlanJob(2, lambda: 'after'))
    assert _wait_results(planner, 1) == [(2, 'after')]          # the worker lived on
    planner.close()


def test_jobs_overtaken_while_one_runs_are_skipped_for_the_newest():
    gate, started = threading.Event(), threading.Event()
    planner = Planner()
    planner.submit(PlanJob(1, lambda: started.set() or (gate.wait(5.0) and 'first')))
    assert started.wait(5.0)
    for i in (2, 3, 4):
        planner.submit(PlanJob(i, lambda i=i: f'job {i}'))
    gate.set()
    results = _wait_results(planner, 2)
    assert results == [(1, 'first'), (4, 'job 4')]
    planner.close()


class _Unpicklable:
    """A constant that cannot be pickled (a lock): it reaches the child by reference only."""

    def __init__(self, value):
        self.value, self.lock = value, threading.Lock()


def _in_child(constant, extra):
    return os.getpid(), constant.value + extra


def _unpicklable_result():
    return threading.Lock()


def _reject():
    raise TrajectoryRejected(3, 'positions[finger_joint]', 9.0, 'out of range')


def _child_planner(*constants):
    return Planner(in_child_process=True, constants=constants)


def test_in_a_child_process_a_job_runs_there_with_its_constants_by_reference():
    shared = _Unpicklable(40)
    planner = _child_planner(shared)
    forked = planner.child_pid
    assert forked not in (None, os.getpid())                 # at start, not at a job
    planner.submit(PlanJob(1, functools.partial(_in_child, shared, 2)))
    ((tid, (pid, value)),) = _wait_results(planner, 1)
    assert tid == 1 and value == 42
    assert pid == forked == planner.child_pid
    planner.close()
    assert planner.child_pid is None


def test_a_childs_exception_and_unpicklable_result_come_back_as_exceptions():
    planner = _child_planner()
    planner.submit(PlanJob(1, _reject))
    ((_, rejected),) = _wait_results(planner, 1)
    assert isinstance(rejected, TrajectoryRejected)
    assert (rejected.index, rejected.field, rejected.value) == (3, 'positions[finger_joint]', 9.0)
    planner.submit(PlanJob(2, _unpicklable_result))
    ((_, error),) = _wait_results(planner, 1)
    assert isinstance(error, RuntimeError) and 'lock' in str(error)
    planner.close()


def test_a_job_that_does_not_pickle_runs_on_the_worker_thread():
    planner = _child_planner()
    planner.submit(PlanJob(1, lambda: os.getpid()))
    assert _wait_results(planner, 1) == [(1, os.getpid())]
    planner.close()


def test_a_child_that_died_is_replaced_at_the_next_job():
    planner = _child_planner()
    planner.submit(PlanJob(1, os.getpid))
    ((_, first),) = _wait_results(planner, 1)
    os.kill(first, signal.SIGKILL)
    gone = threading.Event()
    for _ in range(500):                           # until the parent has seen it die
        if planner.child_pid is None:
            break
        gone.wait(0.01)
    assert planner.child_pid is None
    planner.submit(PlanJob(2, os.getpid))
    ((tid, second),) = _wait_results(planner, 1)
    assert tid == 2 and second not in (first, os.getpid())
    planner.close()


def _request(start_s):
    return TrajectoryRequest(('finger_joint',), (1.0, 2.0), ((0.1,), (0.2,)), start_s=start_s)


def test_a_zero_stamp_starts_when_accepted_a_future_one_then_a_past_one_from_now_on():
    assert trajectory_start(_request(None), 2.0, now_s=10.0) == 10.0
    assert trajectory_start(_request(12.0), 2.0, now_s=10.0) == 12.0
    assert trajectory_start(_request(9.0), 2.0, now_s=10.0) == 9.0     # 1 s of it is past


def test_a_stamp_so_old_that_the_trajectory_is_over_is_rejected():
    with pytest.raises(TrajectoryRejected) as err:
        trajectory_start(_request(5.0), 2.0, now_s=10.0)
    assert err.value.field == 'header.stamp' and 'over' in str(err.value)


def test_a_late_tick_judges_sensor_ages_at_the_tick_before_it():
    from vsa_ros.pacing import PreviousTick
    ages = PreviousTick()
    assert ages.judge(1.0) == 1.0            # the first tick: itself
    assert ages.judge(1.01) == 1.0
    assert ages.judge(4.0) == 1.01           # 3 s late: what arrived meanwhile is queued
    assert ages.judge(4.01) == 4.0
