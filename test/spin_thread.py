"""An executor spun in a thread of its own by a test: `SpinThread(executor)` starts it, and
`stop()` ends the spinning and joins the thread before it shuts the executor down (rclpy's
shutdown of an executor that another thread still spins races its guard condition: that
thread dies on "destruction was requested" or a guard condition that is None)."""

from __future__ import annotations

import threading

__all__ = ['SpinThread']


class SpinThread:
    """`executor` spun in turns of `period_s` [s] in a daemon thread until `stop`."""

    def __init__(self, executor, period_s: float = 0.05) -> None:
        self.executor = executor
        self._period_s = period_s
        self._stopping = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True, name='test-spin')
        self._thread.start()

    def _spin(self) -> None:
        while not self._stopping.is_set():
            self.executor.spin_once(timeout_sec=self._period_s)

    def stop(self, timeout_s: float = 10.0) -> None:
        """Stop spinning, join the thread, then shut the executor down."""
        self._stopping.set()
        self._thread.join(timeout_s)
        self.executor.shutdown()
