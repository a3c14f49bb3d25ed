"""Entry points that stop quietly on Ctrl-C at any moment of the start-up, imports included.

The console scripts and the node executables (``python -m vsa_ros.nodes.entry <node>``)
come in here before anything heavy is imported: a SIGINT while rclpy is still loading is a
stop that was asked for, not an error, so it ends with exit code 0 and no traceback. Once
nodes exist, `run_nodes` takes over (safe-state cleanup, bags closed).
"""

from __future__ import annotations

import importlib
import os
import signal
import sys

__all__ = ['run', 'bringup', 'demo', 'experiment', 'zero', 'bag', 'ctl']


def _stop(signum, frame):
    # Still importing: nothing has been opened or started, so there is nothing to close.
    os._exit(0)


_SIGNALS = (signal.SIGINT, signal.SIGTERM)
_previous: dict[int, object] = {}


def _stop_quietly_while_importing() -> None:
    """SIGINT and SIGTERM end the process at once, quietly, while the modules load (the
    defaults would print a traceback or die by the signal); an ignored signal stays
    ignored. The previous handlers come back before anything is started: rclpy's own,
    installed at rclpy.init, chain to whatever is set then."""
    for sig in _SIGNALS:
        _previous[sig] = signal.getsignal(sig)
        if _previous[sig] is not signal.SIG_IGN:
            signal.signal(sig, _stop)


def _imported() -> None:
    for sig, handler in _previous.items():
        signal.signal(sig, handler)


def run(module: str, function: str = 'main') -> int:
    """Import `module` and call its `function`; exit code (0 when interrupted)."""
    _stop_quietly_while_importing()
    try:
        main = getattr(importlib.import_module(module), function)
        _imported()
        code = main()
    except KeyboardInterrupt:
        return 0
    return int(code or 0)


def bringup() -> int:
    return run('vsa_ros.nodes.bringup')


def demo() -> int:
    return run('vsa_ros.nodes.demo')


def experiment() -> int:
    return run('vsa_ros.nodes.experiment')


def zero() -> int:
    return run('vsa_ros.nodes.zero')


def bag() -> int:
    return run('vsa_ros.recording.cli')


def ctl() -> int:
    return run('vsa_ros.nodes.ctl')


def _node_main() -> int:
    """``python -m vsa_ros.nodes.entry <node> [ROS args]``: one node (lib/vsa_ros/<node>)."""
    if len(sys.argv) < 2:
        print('usage: python -m vsa_ros.nodes.entry <node> [--ros-args ...]', file=sys.stderr)
        return 2
    name = sys.argv.pop(1)
    _stop_quietly_while_importing()
    try:
        module = importlib.import_module(f'vsa_ros.nodes.{name}')
        _imported()
        module.main()
    except KeyboardInterrupt:
        return 0
    return 0


if __name__ == '__main__':
    sys.exit(_node_main())
