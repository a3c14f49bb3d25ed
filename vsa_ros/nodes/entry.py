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

from collections.abc import Callable
import functools
import importlib
import signal
import sys

#: The console scripts (vsa-<name>): the module whose main() each runs, and whether it
#: runs nodes. vsa-commission moves motors: a stop during its imports ends it before any
#: bus is open; later, the interrupt reaches its motion checks, which stop every drive.
PROGRAMS = {'bringup': ('vsa_ros.nodes.bringup', True), 'demo': ('vsa_ros.cli.demo', False),
            'experiment': ('vsa_ros.cli.experiment', False),
            'zero': ('vsa_ros.cli.zero', False), 'bag': ('vsa_ros.recording.cli', False),
            'ctl': ('vsa_ros.cli.ctl', False), 'design': ('vsa_ros.design.cli', False),
            'analyze': ('vsa_ros.analysis.cli', False),
            'calibrate': ('vsa_ros.calibration.cli', False),
            'commission': ('vsa_ros.cli.commission', False)}
#: The node executables (lib/vsa_ros/<name>): the module and class of each.
NODES = {'commander': 'commander:CommanderNode', 'hand_commander': 'commander:HandCommanderNode',
         'sim_plant': 'plant:SimPlantNode', 'hand_sim': 'plant:HandSimNode',
         'pot_sensor': 'pot_sensor:PotSensorNode', 'hand_pots': 'pot_sensor:HandPotsNode',
         'epos4_driver': 'epos4_driver:Epos4DriverNode', 'recorder': 'recorder:RecorderNode',
         'foxglove_bridge': 'foxglove_bridge:FoxgloveBridgeNode',
         'robot_state_publisher': 'robot_state_publisher:RobotStatePublisherNode'}
__all__ = ['run', 'PROGRAMS', 'NODES', 'bringup', 'demo', 'experiment', 'zero', 'bag', 'ctl',
           'design', 'analyze', 'calibrate', 'commission']

_STOP = {signal.SIGINT, signal.SIGTERM}


def run(target: str, *, runs_nodes: bool = True) -> int:
    """Import `target` and run it: a module's main(), or ``module:NodeClass`` as a one-node
    executable; exit code. Interrupted: a node's 0 (the ROS way: Ctrl-C is how a node
    stops), a program's 130 (the shell's, for a run cut short), also when the interrupt
    comes while the program is already closing down.

    With `runs_nodes` the signals stay held until `run_nodes` has built its nodes;
    otherwise they are let through once the imports are done.
    """
    signal.pthread_sigmask(signal.SIG_BLOCK, _STOP)
    try:
        module, _, node = target.partition(':')
        loaded = importlib.import_module(module)
        main = functools.partial(importlib.import_module('vsa_ros.nodes._ros').main_for,
                                 getattr(loaded, node)) if node else loaded.main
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


def _program(name: str) -> Callable[[], int]:
    """The console script vsa-<name> (setup.py's ``vsa_ros.nodes.entry:<name>``)."""
    module, runs_nodes = PROGRAMS[name]
    return functools.partial(run, module, runs_nodes=runs_nodes)


(bringup, demo, experiment, zero, bag, ctl, design, analyze, calibrate,
 commission) = map(_program, PROGRAMS)


def _main() -> int:
    """``python -m vsa_ros.nodes.entry <node or program> [args]``: a node (what
    lib/vsa_ros/<node> runs) or a console script (``bringup`` is vsa-bringup)."""
    name = sys.argv.pop(1) if len(sys.argv) > 1 else ''
    if name in PROGRAMS:
        return _program(name)()
    if name not in NODES:
        print(f'usage: python -m vsa_ros.nodes.entry {{{",".join([*NODES, *PROGRAMS])}}} '
              '[args]', file=sys.stderr)
        return 2
    return run(f'vsa_ros.nodes.{NODES[name]}')


if __name__ == '__main__':
    sys.exit(_main())
