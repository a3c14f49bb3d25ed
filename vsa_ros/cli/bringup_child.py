"""vsa-bringup as a child process of a program (a demo, an experiment, a check): started
with its output in a log, stopped as Ctrl-C stops it (its drives safe, its bags closed),
killed only when it does not stop in time."""

from __future__ import annotations

from collections.abc import Sequence
import os
from pathlib import Path
import signal
import subprocess
import sys
from typing import IO

__all__ = ['BringupChild', 'pace_file']


class BringupChild:
    """``vsa-bringup ARGS... [--ros-args --params-file F ...]``, its output into `log`."""

    def __init__(self, args: Sequence[str], log: IO, param_files: Sequence[Path] = ()) -> None:
        extra = [a for f in param_files for a in ('--params-file', str(f))]
        self.log = log
        self.process = subprocess.Popen(
            [sys.executable, '-m', 'vsa_ros.nodes.entry', 'bringup', *args,
             *(['--ros-args', *extra] if extra else [])], stdout=log, stderr=subprocess.STDOUT)

    def status(self) -> str:
        """How it is and what it printed last (for an error), when the log is readable."""
        state = 'running' if self.process.poll() is None else \
            f'exited with {self.process.returncode}'
        self.log.seek(0)
        return f'(vsa-bringup {state}):\n' + self.log.read()[-3000:]

    def stop(self, timeout_s: float = 30.0) -> None:
        self.process.send_signal(signal.SIGINT)
        try:
            self.process.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        self.log.close()


def pace_file(folder: Path, realtime_factor: float) -> Path | None:
    """A parameter file giving the plant (either kind) `realtime_factor` (a node's value in
    a file is not overridden by a global ``-p``); None at 1.0. The caller removes it."""
    if realtime_factor == 1.0:
        return None
    path = folder / f'realtime_{os.getpid()}.yaml'
    path.write_text(''.join(f'/**/{node}:\n  ros__parameters:\n    realtime_factor: '
                            f'{float(realtime_factor)!r}\n' for node in _plant_nodes()))
    return path


def _plant_nodes() -> list[str]:
    """The names the plant node runs under (nodes.entry's table, without importing ROS)."""
    from vsa_ros.nodes.entry import NODES
    return [name for name, target in NODES.items() if target.startswith('plant:')]
