"""Entry points that stop quietly on Ctrl-C at any moment of the start-up, imports included.

The console scripts and the node executables (``python -m vsa_ros.nodes.entry <node>``)
come in here before anything heavy is imported. SIGINT and SIGTERM are held from the very
start, before any thread exists: every thread started later (BLAS, DDS, CAN) inherits the
hold, so a stop always reaches the main thread. A stop that arrived while the modules
loaded ends the process at once with exit code 0 (nothing was started); the node
programs keep them held and `run_nodes` takes them in a thread of its own once its nodes
are built (a stop then is a whole one: drives to their safe state, bags closed); the other
tools take them as usual right after the imports.
"""

from __future__ import annotations

import importlib
import signal
import sys

__all__ = ['run', 'bringup', 'demo', 'experiment', 'zero', 'bag', 'ctl', 'design', 'analyze',
           'calibrate', 'commission']

_STOP = {signal.SIGINT, signal.SIGTERM}


def run(module: str, function: str = 'main', *, runs_nodes: bool = True) -> int:
    """Import `module` and call its `function`; exit code. Interrupted: a node's 0 (the
    ROS way: Ctrl-C is how a node stops), a program's 130 (the shell's, for a run cut
    short), also when the interrupt comes while the program is already closing down.

    With `runs_nodes` the signals stay held until `run_nodes` has built its nodes;
    otherwise they are let through once the imports are done.
    """
    signal.pthread_sigmask(signal.SIG_BLOCK, _STOP)
    try:
        main = getattr(importlib.import_module(module), function)
        if signal.sigpending() & _STOP:
            return 0 if runs_nodes else 130
        if not runs_nodes:
            # Ctrl-C interrupts a program even when it was started where SIGINT is ignored
            # (a shell script's `prog &` without job control): its runs stop cleanly.
            signal.signal(signal.SIGINT, signal.default_int_handler)
            signal.pthread_sigmask(signal.SIG_UNBLOCK, _STOP)
        code = main()
    except KeyboardInterrupt:
        return 0 if runs_nodes else 130
    return int(code or 0)


def bringup() -> int:
    return run('vsa_ros.nodes.bringup')


def demo() -> int:
    return run('vsa_ros.cli.demo', runs_nodes=False)


def experiment() -> int:
    return run('vsa_ros.cli.experiment', runs_nodes=False)


def zero() -> int:
    return run('vsa_ros.cli.zero', runs_nodes=False)


def bag() -> int:
    return run('vsa_ros.recording.cli', runs_nodes=False)


def ctl() -> int:
    return run('vsa_ros.cli.ctl', runs_nodes=False)


def design() -> int:
    return run('vsa_ros.design.cli', runs_nodes=False)


def analyze() -> int:
    return run('vsa_ros.analysis.cli', runs_nodes=False)


def calibrate() -> int:
    return run('vsa_ros.calibration.cli', runs_nodes=False)


def commission() -> int:
    """vsa-commission moves motors: a stop during its imports ends it before any bus is
    open; later, the interrupt reaches its motion checks, which stop every drive."""
    return run('vsa_ros.cli.commission', runs_nodes=False)


def _node_main() -> int:
    """``python -m vsa_ros.nodes.entry <node> [ROS args]``: one node (lib/vsa_ros/<node>)."""
    if len(sys.argv) < 2:
        print('usage: python -m vsa_ros.nodes.entry <node> [--ros-args ...]', file=sys.stderr)
        return 2
    name = sys.argv.pop(1)
    return run(f'vsa_ros.nodes.{name}')


if __name__ == '__main__':
    sys.exit(_node_main())
