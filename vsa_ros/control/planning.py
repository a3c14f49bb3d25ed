"""Planning off the control loop's thread: a trajectory's plan is a job run by a worker
thread while the loop goes on ticking (the motors hold meanwhile), its result handed back
to the loop's thread. No ROS: the node says how it is woken (`on_done`).
"""

from __future__ import annotations

from collections.abc import Callable
import dataclasses
import queue
import threading

__all__ = ['PlanJob', 'Planner', 'PendingPlan']


@dataclasses.dataclass(frozen=True)
class PlanJob:
    """A plan to make: `run()` returns it or raises why there is none."""

    trajectory_id: int
    run: Callable[[], object]

    def result(self) -> object:
        """`run()`'s plan, or the exception it raised (as the worker hands it back)."""
        try:
            return self.run()
        except Exception as exc:  # noqa: BLE001 - the caller's finish reports it
            return exc


class PendingPlan:
    """The trajectory being planned (a commander has one at most): its id and request."""

    def __init__(self) -> None:
        self.trajectory_id: int | None = None
        self.request: object = None

    @property
    def active(self) -> bool:
        return self.trajectory_id is not None

    def hold(self, trajectory_id: int, request: object) -> None:
        self.trajectory_id, self.request = trajectory_id, request

    def take(self, trajectory_id: int) -> object:
        """Its request if `trajectory_id` is the one being planned (no longer pending
        then), else None: a job overtaken by a setpoint or a newer trajectory."""
        if trajectory_id != self.trajectory_id:
            return None
        request, self.trajectory_id, self.request = self.request, None, None
        return request

    def drop(self) -> int | None:
        """It will not run: its id (None when nothing was pending)."""
        dropped, self.trajectory_id, self.request = self.trajectory_id, None, None
        return dropped


class Planner:
    """One worker thread running `PlanJob`s in order; `take()` gives back the finished
    (id, plan or the exception it raised), on the caller's thread.

    Args:
        on_done: called from the worker after each job (e.g. hand the executor a task
            that calls `take` at once).
    """

    def __init__(self, on_done: Callable[[], None] = lambda: None) -> None:
        self._jobs: queue.SimpleQueue[PlanJob | None] = queue.SimpleQueue()
        self._done: queue.SimpleQueue[tuple[int, object]] = queue.SimpleQueue()
        self._on_done = on_done
        self._thread = threading.Thread(target=self._work, name='planner', daemon=True)
        self._thread.start()

    def submit(self, job: PlanJob) -> None:
        self._jobs.put(job)

    def take(self) -> list[tuple[int, object]]:
        """Every result finished since the last call, oldest first."""
        results = []
        while True:
            try:
                results.append(self._done.get_nowait())
            except queue.Empty:
                return results

    def close(self, timeout_s: float = 5.0) -> None:
        """Stop after the job under way (its result is dropped)."""
        self._jobs.put(None)
        self._thread.join(timeout_s)

    def _next(self) -> PlanJob | None:
        """The newest job queued (older ones were overtaken: their callers dropped them)."""
        job = self._jobs.get()
        while job is not None:
            try:
                job = self._jobs.get_nowait()
            except queue.Empty:
                break
        return job

    def _work(self) -> None:
        while (job := self._next()) is not None:
            self._done.put((job.trajectory_id, job.result()))
            self._on_done()
