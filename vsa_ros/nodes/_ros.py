"""Shared node plumbing: declaring parameters from specs, diagnostics, the main() runner."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
import importlib
import io
import math
import signal
import sys
import threading
import warnings

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
import rclpy
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import Executor, ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from vsa_ros.control.planning import Planner
from vsa_ros.params import misspelt_names, ParameterError, ParamSpec
from vsa_ros.recording.errors import BagError

__all__ = ['declare_parameters', 'diagnostic_array', 'events_executor', 'run_nodes',
           'QUEUE_DEPTH', 'log_event', 'TRUTH_DEPTH', 'ThrottledEventLog', 'ControlClock',
           'PlannedTrajectories', 'quiet_logger',
           'refuse_misspelt_overrides', 'ros_class', 'STARTUP_ERRORS', 'publisher',
           'subscription']

#: History depth of every publisher and subscription (reliable, volatile).
QUEUE_DEPTH = 10
#: sim/ground_truth's history: while an excitation runs, every physics step is published
#: (10 a tick at 1 kHz), and a recorder starved for a moment must still get them.
TRUTH_DEPTH = 1000
#: Exceptions that mean "the configuration is wrong": reported, exit code 1.
STARTUP_ERRORS = (ParameterError, InvalidParameterValueException,
                  InvalidParameterTypeException, FileNotFoundError, BagError)


def events_executor(context: rclpy.Context | None = None) -> Executor:
    """rclpy's events executor (C++: no wait set rebuilt at each wake-up). Its factory
    enables faulthandler on sys.stderr, which a captured stderr (pytest's capsys) cannot
    give a file descriptor to: there it is built as the factory builds it, without."""
    try:
        return EventsExecutor(context=context)
    except io.UnsupportedOperation:
        context = context or rclpy.get_default_context()
        executor = _rclpy.EventsExecutor(context)
        context.on_shutdown(executor.wake)
        return executor


def publisher(node: Node, msg_type, topic: str, depth: int = QUEUE_DEPTH):
    """A reliable publisher without rclpy's default QoS-event handlers.

    Those handlers only log QoS mismatches, but each is one more entity the executor
    polls on every wake-up: without them the whole joint in one process needs about half
    the CPU (45 % vs 80 % of a core, measured). All our endpoints share one QoS. `depth`:
    the history a slow reader can still be sent (a topic published in bursts needs more
    than a burst, or a recorder starved of CPU for a moment loses it).
    """
    return node.create_publisher(msg_type, topic, depth, event_callbacks=(
        PublisherEventCallbacks(use_default_callbacks=False)))


def subscription(node: Node, msg_type, topic: str, callback, depth: int = QUEUE_DEPTH,
                 **kwargs):
    """A reliable subscription without default QoS-event handlers (see `publisher`)."""
    return node.create_subscription(msg_type, topic, callback, depth, event_callbacks=(
        SubscriptionEventCallbacks(use_default_callbacks=False)), **kwargs)


def ros_class(type_name: str):
    """``sensor_msgs/msg/JointState`` (or ``std_srvs/srv/Trigger``) -> the Python class."""
    package, kind, name = type_name.split('/')
    return getattr(importlib.import_module(f'{package}.{kind}'), name)


def _descriptor(spec: ParamSpec, read_only: bool) -> ParameterDescriptor:
    text = spec.description + (f' [{spec.unit}]' if spec.unit else '')
    d = ParameterDescriptor(description=text, read_only=read_only)
    if isinstance(spec.default, (bool, str, list)):
        if spec.choices:
            d.additional_constraints = 'one of: ' + ', '.join(repr(c) for c in spec.choices)
    elif isinstance(spec.default, int):
        d.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(spec.high),
                                        step=1)]
    else:
        d.floating_point_range = [FloatingPointRange(from_value=spec.low, to_value=spec.high,
                                                     step=0.0)]
    return d


def declare_parameters(node: Node, specs: Iterable[ParamSpec],
                       mutable: Sequence[str] = ()) -> dict[str, object]:
    """Declare every spec with its descriptor; return name -> value.

    rclpy rejects out-of-range overrides here (the exception names the parameter); choices
    and types are checked after, raising `ParameterError`.
    """
    values = {}
    for spec in specs:
        param = node.declare_parameter(spec.name, spec.default,
                                       _descriptor(spec, spec.name not in mutable))
        spec.check(param.value)
        values[spec.name] = param.value
    return values


def refuse_misspelt_overrides(node: Node) -> None:
    """After a node declared its parameters: an override (from a parameter file or -p)
    that looks like one of them and is none is refused, naming the closest; rclpy would
    keep it unused, and the node run on the default.

    Raises:
        ParameterError: the first such name.
    """
    # rclpy keeps a node's overrides and declared parameters in these two dicts.
    overrides, declared = node._parameter_overrides, list(node._parameters)
    for name, closest in misspelt_names(overrides, declared):
        hint = f'; did you mean {closest}?' if closest else ''
        raise ParameterError(name, overrides[name].value,
                             f'node {node.get_name()} has no such parameter{hint}')


def diagnostic_array(node: Node, statuses: Iterable[tuple[str, int, str, dict]]
                     ) -> DiagnosticArray:
    """/diagnostics message; each status is (name, level, message, key -> value)."""
    msg = DiagnosticArray()
    msg.header.stamp = node.get_clock().now().to_msg()
    for name, level, message, values in statuses:
        msg.status.append(DiagnosticStatus(
            level=bytes([int(level)]), name=name, message=message,
            hardware_id=node.get_namespace().strip('/') or 'vsa',
            values=[KeyValue(key=str(k), value=str(v)) for k, v in values.items()]))
    return msg


def quiet_logger(node: Node):
    """A logger for shutdown paths: same output, but not bound to the node's rosout
    publisher, which a signal has already invalidated (rcl would print "Failed to publish
    log message to rosout" for each line)."""
    return rclpy.logging.get_logger(f'{node.get_namespace().strip("/") or "vsa"}.'
                                    f'{node.get_name()}.shutdown')


class ControlClock:
    """The control loop's time: each `tick` gives (now as rclpy Time, now [s], the step since
    the last tick [s], one period at the first and at most five)."""

    def __init__(self, node: Node, period_s: float) -> None:
        self._node, self.period_s = node, period_s
        self._last_s: float | None = None

    def tick(self):
        clock_now = self._node.get_clock().now()
        now = clock_now.nanoseconds * 1e-9
        dt = self.period_s if self._last_s is None else max(now - self._last_s, 0.0)
        self._last_s = now
        return clock_now, now, min(dt, 5 * self.period_s)


class PlannedTrajectories:
    """Mixin of the commander nodes (before `Node` in the bases): `joint_trajectory` is
    checked as it arrives (`core.request_trajectory`) and planned by a `Planner` thread
    while the control loop keeps ticking; the worker hands the executor a task that
    accepts or rejects the plan (`core.finish_trajectory`) and steps at once. Needs `core`,
    `_now_s()`, `_report(events)` and `_step()`."""

    def _start_planner(self) -> None:
        def deliver() -> None:
            for trajectory_id, result in self._planner.take():
                self._report(self.core.finish_trajectory(trajectory_id, result,
                                                         self._now_s()))
                self._step()      # the first command of an accepted trajectory goes out now
        def on_done() -> None:          # from the worker: create_task is thread-safe
            executor = self.executor
            if executor is not None:
                executor.create_task(deliver)
                # The events executor runs a task from another thread at its next event
                # only: without a wake, a goal's first motor command waited 60-90 ms.
                executor.wake()
        self._planner = Planner(on_done=on_done, in_child_process=True,
                                constants=(self.core.hand,))

    def _on_trajectory(self, msg) -> None:
        from vsa_ros.nodes._trajectory_msgs import trajectory_request  # the planner's side
        events, job = self.core.request_trajectory(trajectory_request(msg), self._now_s())
        self._report(events)
        if job is not None:
            self._planner.submit(job)

    def destroy_node(self) -> None:
        self._planner.close()
        super().destroy_node()


class ThrottledEventLog:
    """Logs commander events (`vsa_ros.control.commander.Event`): an identical one (same
    field and message) at most once per `period_s`; diagnostics carry them all."""

    def __init__(self, node: Node, period_s: float) -> None:
        self._node, self._period_s = node, period_s
        self._logged_at: dict[tuple[str, str], float] = {}

    def __call__(self, events, now_s: float) -> None:
        for event in events:
            key = (event.field, event.message)
            if now_s - self._logged_at.get(key, -math.inf) >= self._period_s:
                log_event(self._node, event.level, event.message)
                self._logged_at[key] = now_s


def log_event(node: Node, level: int, message: str) -> None:
    """Log at the severity of a diagnostic level (0 OK -> info, 1 -> warn, 2 -> error)."""
    logger = node.get_logger()
    # rclpy ties a severity to each call site, hence one call per severity.
    if level >= 2:
        logger.error(message)
    elif level == 1:
        logger.warning(message)
    else:
        logger.info(message)


def run_nodes(factories: Sequence[Callable[[], Node]], args: list[str] | None = None) -> int:
    """The standard main: init, build nodes, spin one executor until SIGINT/SIGTERM, close
    the nodes, shut down.

    Each node may define ``shutdown()`` (its safe-state cleanup), called before it is
    destroyed. Returns the process exit code: 1 for a configuration error.

    SIGINT and SIGTERM stay held in every thread (the entry points hold them before the
    first import) and one waiter thread takes them (`_StopWaiter`). rclpy's own handlers are
    not installed: they shut the context down from a thread of theirs the moment a signal
    lands, under whatever the nodes are doing at that instant (a node being built, a drive
    being disabled, a log line on its way to rosout; a crash in rcl, seen in the Foxglove
    bridge). Here a stop ends the spin between two callbacks, the nodes are closed with the
    context still up, and only then does rclpy shut down. A stop asked for while the nodes
    are built (drives booted, bags opened) is taken once they are whole.
    """
    # A stop that lands while the executor dispatches leaves the callback it had prepared
    # unrun; Python says so at exit. Nothing is lost: the nodes are closed after.
    warnings.filterwarnings('ignore', message="coroutine 'Executor._make_handler",
                            category=RuntimeWarning)
    signal.pthread_sigmask(signal.SIG_BLOCK, _STOP_SIGNALS)
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    nodes: list[Node] = []
    try:
        try:
            for factory in factories:
                nodes.append(factory())
                refuse_misspelt_overrides(nodes[-1])
        except STARTUP_ERRORS as exc:
            rclpy.logging.get_logger('vsa_ros').fatal(f'cannot start: {exc}')
            _close(nodes)
            return 1
        except KeyboardInterrupt:     # a stop that reached a thread started before the hold
            _close(nodes)
            return 0
        except Exception:
            _close(nodes)
            raise
        # rclpy's events executor: the default one rebuilds the wait set of every entity
        # of every node at each wake-up, and that was half the CPU of a whole sim stack
        # (the joint 89 -> 48 % of a core). It takes no guard conditions: none here.
        executor = events_executor()
        for node in nodes:
            executor.add_node(node)
        stop = _StopWaiter(executor)
        try:
            while not stop.is_set() and rclpy.ok():
                executor.spin_once(timeout_sec=1.0)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            executor.shutdown()
            _close(nodes)
    finally:
        rclpy.try_shutdown()
    return 0


class _StopWaiter(threading.Event):
    """Set by the first SIGINT or SIGTERM, waking the executor so that its spin ends between
    two callbacks. Taken with sigwait (the signals are held in every thread the entry points
    started); a program started another way (``python -c`` importing it) may have
    threads from its imports that do not hold them, and there Python's own handler takes
    the signal, in the main thread, and does the same."""

    def __init__(self, executor: Executor) -> None:
        super().__init__()
        self._executor = executor
        for sig in _STOP_SIGNALS:
            signal.signal(sig, lambda *_: self._stop())
        threading.Thread(target=self._wait, name='stop_waiter', daemon=True).start()

    def _wait(self) -> None:
        signal.sigwait(_STOP_SIGNALS)
        self._stop()

    def _stop(self) -> None:
        self.set()
        self._executor.wake()


_STOP_SIGNALS = {signal.SIGINT, signal.SIGTERM}


def _close(nodes: Sequence[Node]) -> None:
    """Each node's safe-state cleanup (``shutdown()`` where it has one), last built first.

    Not to be interrupted: a second Ctrl-C stays held (and is dropped at exit), so it
    cannot leave a drive enabled or a bag open.
    """
    for node in reversed(nodes):
        getattr(node, 'shutdown', lambda: None)()
        node.destroy_node()


def main_for(node_class: type[Node]) -> None:
    """``main()`` of a one-node executable."""
    sys.exit(run_nodes([node_class], args=sys.argv))
