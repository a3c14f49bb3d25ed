"""`Spinner`: a client node in an rclpy context of its own, spun by an executor thread
(the events executor, as every process of nodes) until it is closed: how the command-line
programs and the tests run their clients."""

from __future__ import annotations

from collections.abc import Callable
import threading

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

from vsa_ros.nodes._ros import events_executor

__all__ = ['Spinner']


class Spinner:
    """A node in a context of its own, spun by an executor thread until `close`.

    `make(context)` builds the node; `node` is it.
    """

    def __init__(self, make: Callable[[rclpy.Context], Node]) -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = make(self.context)
        # The events executor, as run_nodes: a client watching the joint took 30 % of a
        # core on the default one, 11 % on this. Its shutdown() from another thread while
        # it spins deadlocks, so the spin thread stops itself (`_stop`) and is joined first.
        self.executor = events_executor(self.context)
        self.executor.add_node(self.node)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        try:
            while not self._stop.is_set() and self.context.ok():
                self.executor.spin_once(timeout_sec=0.5)
        except (ExternalShutdownException, KeyboardInterrupt):
            pass

    def close(self) -> None:
        """Stop spinning and wait for it, then tear down (a spin thread still inside rcl at
        interpreter exit aborts the process)."""
        self._stop.set()
        self.executor.wake()
        self._thread.join(timeout=5.0)
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)

    def __enter__(self) -> Node:
        return self.node

    def __exit__(self, *exc) -> None:
        self.close()
