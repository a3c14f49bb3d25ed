"""Planning off the control loop's thread: a trajectory's plan is a job run by a worker
thread while the loop goes on ticking (the motors hold meanwhile), its result handed back
to the loop's thread. No ROS: the node says how it is woken (`on_done`).

A node's process is busy with Python threads (executor, sim, sensing); numpy hands the GIL
back and forth on every operation of a plan, and each time waits for a busy thread to let
go of it. A nine-joint plan that takes 5 ms alone took 10-150 ms there. So a `Planner` may
run its jobs in a child process of its own (`in_child_process`), which shares no GIL with
the node. It is forked as the planner is made, at start: forked while the joints move, the
parent copies every page it then writes, and motor commands once came 41 ms apart. Objects
the jobs share (the hand's model: 0.5 MB pickled) are given as `constants`: the child has
them from the fork, and a job refers to them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
import dataclasses
import gc
import io
import multiprocessing
import multiprocessing.connection
import pickle
import queue
import signal
import threading

__all__ = ['PlanJob', 'Planner']


@dataclasses.dataclass(frozen=True)
class PlanJob:
    """A plan to make: `run()` returns it or raises why there is none. A job that pickles
    (`functools.partial` of a module-level function, say) may run in a child process."""

    trajectory_id: int
    run: Callable[[], object]

    def result(self) -> object:
        """`run()`'s plan, or the exception it raised (as the worker hands it back)."""
        try:
            return self.run()
        except Exception as exc:  # noqa: BLE001 - the caller's finish reports it
            return exc


def _serve(jobs: multiprocessing.connection.Connection,
           parent_end: multiprocessing.connection.Connection,
           constants: Sequence[object]) -> None:
    """The child process: run each job received, send back its result, until the parent
    closes its end (or dies)."""
    parent_end.close()                  # else the parent's death would never be an EOF
    gc.freeze()                         # the parent's objects (nodes, DDS handles) stay put
    signal.signal(signal.SIGINT, signal.SIG_IGN)      # Ctrl-C is the parent's to handle
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, signal.SIGTERM})
    while True:
        try:
            unpickler = pickle.Unpickler(io.BytesIO(jobs.recv_bytes()))
        except (EOFError, OSError):
            return
        unpickler.persistent_load = constants.__getitem__
        job = unpickler.load()
        result = job.result()
        try:
            jobs.send(result)
        except (pickle.PicklingError, TypeError, AttributeError):
            jobs.send(RuntimeError(f'{type(result).__name__}: {result}'))


class _ChildProcess:
    """A forked process that runs the jobs sent to it, one at a time; `constants` are
    sent by reference (their index: the child has them from the fork)."""

    def __init__(self, constants: Sequence[object]) -> None:
        self._index = {id(c): i for i, c in enumerate(constants)}
        context = multiprocessing.get_context('fork')
        self._conn, child_end = context.Pipe()
        self._process = context.Process(target=_serve,
                                        args=(child_end, self._conn, tuple(constants)),
                                        name='planner', daemon=True)
        self._process.start()
        child_end.close()

    def run(self, job: PlanJob) -> tuple[bool, object]:
        """(True, the job's result), or (False, None) when it could not go there (a job
        that does not pickle, a child that died)."""
        buffer = io.BytesIO()
        pickler = pickle.Pickler(buffer, protocol=pickle.HIGHEST_PROTOCOL)
        pickler.persistent_id = lambda obj: self._index.get(id(obj))
        try:
            pickler.dump(job)
            self._conn.send_bytes(buffer.getbuffer())
        except (pickle.PicklingError, TypeError, AttributeError, OSError):
            return False, None
        try:
            return True, self._conn.recv()
        except (EOFError, OSError):
            return False, None

    @property
    def alive(self) -> bool:
        return self._process.is_alive()

    @property
    def pid(self) -> int | None:
        return self._process.pid

    def close(self, timeout_s: float) -> None:
        self._conn.close()
        self._process.join(timeout_s)
        if self._process.is_alive():
            self._process.kill()
            self._process.join(timeout_s)


class Planner:
    """One worker thread running `PlanJob`s in order; `take()` gives back the finished
    (id, plan or the exception it raised), on the caller's thread.

    Args:
        on_done: called from the worker after each job (e.g. hand the executor a task
            that calls `take` at once).
        in_child_process: run the jobs in a child process, forked now (a job that does not
            pickle runs on the worker thread; a child that died is forked again at the
            next job, which runs on the worker thread if that fails too).
        constants: objects the jobs share, which then go to the child by reference; they
            must not change once given.
    """

    def __init__(self, on_done: Callable[[], None] = lambda: None, *,
                 in_child_process: bool = False, constants: Sequence[object] = ()) -> None:
        self._jobs: queue.SimpleQueue[PlanJob | None] = queue.SimpleQueue()
        self._done: queue.SimpleQueue[tuple[int, object]] = queue.SimpleQueue()
        self._on_done = on_done
        self._in_child = in_child_process
        self._constants = tuple(constants)
        self._child = _ChildProcess(self._constants) if in_child_process else None
        self._thread = threading.Thread(target=self._work, name='planner', daemon=True)
        self._thread.start()

    @property
    def child_pid(self) -> int | None:
        """The child process's pid while it lives (None in a thread-only planner)."""
        child = self._child
        return child.pid if child is not None and child.alive else None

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
        """Stop after the job under way (its result is dropped), and the child with it."""
        self._jobs.put(None)
        self._thread.join(timeout_s)
        if self._child is not None:
            self._child.close(timeout_s)

    def _next(self) -> PlanJob | None:
        """The newest job queued (older ones were overtaken: their callers dropped them)."""
        job = self._jobs.get()
        while job is not None:
            try:
                job = self._jobs.get_nowait()
            except queue.Empty:
                break
        return job

    def _run(self, job: PlanJob) -> object:
        if self._in_child and (self._child is None or not self._child.alive):
            if self._child is not None:
                self._child.close(0.0)
            try:
                self._child = _ChildProcess(self._constants)
            except OSError:                     # no fork now (out of processes, memory)
                self._child = None
        if self._child is not None:
            sent, result = self._child.run(job)
            if sent:
                return result
        return job.result()

    def _work(self) -> None:
        while (job := self._next()) is not None:
            self._done.put((job.trajectory_id, self._run(job)))
            self._on_done()
