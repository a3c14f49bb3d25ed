"""A client of a joint's (or a description's) topics: sends setpoints, trajectories and
loads, watches what comes back, calls services; and `Spinner`, which runs it.

The command-line programs (vsa-ctl, vsa-demo, vsa-zero, the experiments, the calibration
check) and the tests drive a running joint through it exactly as a user would, over DDS,
with bounded waits. It is the only place they touch ROS.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
import math
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import numpy as np
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String
from std_srvs.srv import SetBool, Trigger
from trajectory_msgs.msg import JointTrajectory

from vsa_ros.description.description import JointChannels, SINGLE_JOINT
from vsa_ros.nodes._convert import make_joint_state, stamp_s
from vsa_ros.nodes._ros import events_executor, publisher, subscription
from vsa_ros.pacing import wait_on_clock

__all__ = ['JointClient', 'NotSettled', 'Spinner']

SETPOINT_TOPICS = ('stiffness_setpoint', 'position_setpoint')
#: The load on the joint: the single joint's sim (Float64), MuJoCo's (JointState by name).
LOAD_TOPICS = ('sim/external_torque', 'sim/joint_torque')
WATCHED = ('stiffness_estimate', 'torque_estimate', 'sim/stiffness')


class NotSettled(TimeoutError):
    """The joint did not come to rest within the time allowed."""


class JointClient(Node):
    """Spin it in an executor thread; its methods block with deadlines.

    With `sim_time` it runs on the /clock the simulated joint drives (as `vsa-bringup sim`
    does by default): its settling windows, `sleep` and `now_ns` are then in the joint's
    time, however fast the machine steps it; deadlines stay on the wall, generous.
    `channels` picks the joint of a description (default: the single joint's names):
    its setpoints, estimates, angle and load.
    """

    def __init__(self, namespace: str, name: str = 'joint_client', sim_time: bool = False,
                 watched: Iterable[str] | None = None,
                 channels: JointChannels = SINGLE_JOINT, **kwargs) -> None:
        if sim_time:
            from rclpy.parameter import Parameter
            kwargs['parameter_overrides'] = [*kwargs.get('parameter_overrides', []),
                                             Parameter('use_sim_time', value=True)]
        # No parameter services: a client has nothing to set (six entities fewer).
        kwargs.setdefault('start_parameter_services', False)
        super().__init__(name, namespace=namespace, **kwargs)
        self.lock = threading.Lock()
        self.latest: dict[str, object] = {}
        #: Every finite position of joint_states and motor_states, by name (newest).
        self.angles: dict[str, float] = {}
        #: While `sample` runs: every position of the names it asked for.
        self._samples: dict[str, list[float]] | None = None
        #: /diagnostics statuses of this namespace: name -> (level, message, values).
        self.diagnostics_by_name: dict[str, tuple[int, str, dict[str, str]]] = {}
        self.channels = channels
        self.pubs = {t: publisher(self, Float64, channels.topic(t)) for t in SETPOINT_TOPICS}
        self.pubs[LOAD_TOPICS[0]] = publisher(self, Float64, LOAD_TOPICS[0])
        self._joint_torque = publisher(self, JointState, LOAD_TOPICS[1])
        self.watch_floats(WATCHED if watched is None and channels == SINGLE_JOINT else
                          watched or [channels.topic(t) for t in WATCHED[:2]])
        subscription(self, JointState, 'sim/ground_truth', self._on_truth)
        subscription(self, JointState, 'joint_states', self._on_positions)
        subscription(self, JointState, 'motor_states', self._on_positions)
        subscription(self, DiagnosticArray, '/diagnostics', self._on_diagnostics, 50)
        self.trajectories = publisher(self, JointTrajectory, 'joint_trajectory')
        self._status_sub = subscription(self, DiagnosticStatus, 'trajectory_status',
                                        self._on_status)
        subscription(self, JointState, 'trajectory_desired', self._on_desired)
        #: (stamp s, state) per trajectory id; and, while `recording`, time series.
        self.status: dict[int, list[tuple[str, str]]] = {}
        self.recording = False
        self.series: dict[str, list[tuple[float, ...]]] = {'truth': [], 'desired': []}

    def _on_truth(self, msg: JointState) -> None:
        self._keep('truth', msg)
        if self.recording:
            i = self._truth_index(msg)
            with self.lock:
                self.series['truth'].append((stamp_s(msg.header.stamp), msg.position[i],
                                             msg.velocity[i], msg.effort[i]))

    def _truth_index(self, msg: JointState) -> int:
        """Where the joint is in a ground truth (the single joint's comes first)."""
        names = list(msg.name)
        return names.index(self.channels.joint) if self.channels.joint in names else 0

    def _on_desired(self, msg: JointState) -> None:
        self._keep('desired', msg)
        if self.recording:
            with self.lock:
                self.series['desired'].append((stamp_s(msg.header.stamp), *msg.position))

    def _on_status(self, msg: DiagnosticStatus) -> None:
        values = {kv.key: kv.value for kv in msg.values}
        with self.lock:
            self.status.setdefault(int(values.get('id', 0)), []).append(
                (values.get('state', ''), msg.message))

    def trajectory_states(self, trajectory_id: int) -> list[str]:
        with self.lock:
            return [state for state, _ in self.status.get(trajectory_id, [])]

    def trajectory_message(self, trajectory_id: int) -> str:
        with self.lock:
            entries = self.status.get(trajectory_id, [])
            return entries[-1][1] if entries else ''

    def run_trajectory(self, times_s, columns, velocities=None, *, timeout_s: float = 5.0,
                       until: frozenset[str] = frozenset({'succeeded', 'rejected',
                                                          'aborted', 'preempted'})
                       ) -> tuple[int | None, list[str], str]:
        """Publish a trajectory (`make_trajectory` arguments) and wait for one of the
        states in `until`: (its id or None if the commander never answered, the states
        seen, the last status message)."""
        from vsa_ros.nodes._convert import make_trajectory
        # Both ways matched before sending: a commander found through its subscription only
        # may not have our status reader yet, and its answer to a short one is then lost.
        if not self.wait_until(lambda: self.trajectories.get_subscription_count() > 0 and
                               self._status_sub.get_publisher_count() > 0, timeout_s):
            return None, [], (f'no commander is listening on {self.get_namespace()}/'
                              'joint_trajectory (and answering on trajectory_status)')
        known = set(self.status)
        self.trajectories.publish(make_trajectory(times_s, columns, velocities))
        if not self.wait_until(lambda: set(self.status) - known, timeout_s):
            return None, [], 'the commander did not answer the trajectory'
        tid = min(set(self.status) - known)
        # On the wall: a sim behind real time runs it slower (5x is the allowance).
        self.wait_until(lambda: until & set(self.trajectory_states(tid)),
                        5.0 * float(times_s[-1]) + timeout_s + 5.0)
        return tid, self.trajectory_states(tid), self.trajectory_message(tid)

    def start_recording(self) -> None:
        with self.lock:
            self.series = {'truth': [], 'desired': []}
            self.recording = True

    def stop_recording(self) -> dict[str, list[tuple[float, ...]]]:
        with self.lock:
            self.recording = False
            return {k: list(v) for k, v in self.series.items()}

    def _on_positions(self, msg: JointState) -> None:
        """joint_states / motor_states: a malformed one is not ours to judge (the
        commander reports it), so it is skipped; of the others, the finite positions."""
        if len(msg.name) != len(msg.position):
            return
        values = {n: float(p) for n, p in zip(msg.name, msg.position, strict=True)
                  if math.isfinite(p)}
        with self.lock:
            self.angles.update(values)
            if self.channels.joint in values:
                self.latest['measured'] = values[self.channels.joint]
            for name, series in (self._samples or {}).items():
                if name in values:
                    series.append(values[name])

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        ns = self.get_namespace()
        with self.lock:
            for s in msg.status:
                if s.name.startswith(ns + '/') or s.name == ns:
                    self.diagnostics_by_name[s.name] = (
                        s.level[0] if isinstance(s.level, bytes) else int(s.level),
                        s.message, {kv.key: kv.value for kv in s.values})

    def silent_diagnosers(self) -> list[str]:
        """The nodes of this namespace that publish /diagnostics (the graph's view) but have
        not been heard from yet; each names its statuses under its own full name."""
        ns = self.get_namespace()
        nodes = {f'{ns.rstrip("/")}/{info.node_name}' for info in
                 self.get_publishers_info_by_topic('/diagnostics') if info.node_namespace == ns}
        with self.lock:
            heard = list(self.diagnostics_by_name)
        return sorted(n for n in nodes if not any(h == n or h.startswith(n + '/')
                                                   for h in heard))

    def seen(self) -> tuple[dict[str, float], dict[str, tuple[int, str, dict[str, str]]]]:
        """Copies of `angles` and `diagnostics`, as they are now."""
        with self.lock:
            return dict(self.angles), dict(self.diagnostics_by_name)

    def last_trajectory_message(self) -> str:
        """The newest status message of the newest trajectory seen ('—' for none)."""
        with self.lock:
            return self.status[max(self.status)][-1][1] if self.status else '—'

    def sample(self, names: Iterable[str], seconds: float, timeout_s: float
               ) -> dict[str, list[float]]:
        """Every position of `names` (joint_states, motor_states) over `seconds` of wall
        time, counted from when each has been seen; what came by `timeout_s` more if not
        all did (the missing ones empty)."""
        samples: dict[str, list[float]] = {n: [] for n in names}
        with self.lock:
            self._samples = samples
        if self.wait_until(lambda: all(samples.values()), timeout_s):
            with self.lock:
                for series in samples.values():
                    series.clear()
            time.sleep(seconds)
        with self.lock:
            self._samples = None
            return {n: list(v) for n, v in samples.items()}

    def watch_floats(self, topics: Iterable[str]) -> None:
        """Keep the newest value of these Float64 topics (`get(topic)`)."""
        for topic in topics:
            subscription(self, Float64, topic, lambda m, t=topic: self._keep(t, m.data))

    def _keep(self, key: str, value: object) -> None:
        with self.lock:
            self.latest[key] = value

    def get(self, key: str):
        with self.lock:
            return self.latest.get(key)

    def publish(self, topic: str, value: float) -> None:
        """A Float64 on `topic` (a topic first used here gets 0.2 s to be discovered)."""
        if topic not in self.pubs:
            self.pubs[topic] = publisher(self, Float64, topic)
            time.sleep(0.2)
        self.pubs[topic].publish(Float64(data=float(value)))

    def text_publisher(self, topic: str) -> Callable[[str], None]:
        """A function that publishes a std_msgs/String on `topic`."""
        pub = publisher(self, String, topic)
        return lambda text: pub.publish(String(data=text))

    def call(self, service_type, name: str, request, timeout_s: float):
        """A service's answer, or None when it is not offered or does not answer within
        `timeout_s` (wall)."""
        client = self.create_client(service_type, name)
        if not client.wait_for_service(timeout_sec=timeout_s):
            return None
        future = client.call_async(request)
        self.wait_until(future.done, timeout_s)
        return future.result() if future.done() else None

    def trigger(self, name: str, timeout_s: float) -> tuple[bool, str] | None:
        """A std_srvs/Trigger service's (success, message); None: no answer."""
        answer = self.call(Trigger, name, Trigger.Request(), timeout_s)
        return None if answer is None else (answer.success, answer.message)

    def set_bool(self, name: str, value: bool, timeout_s: float) -> tuple[bool, str] | None:
        """A std_srvs/SetBool service's (success, message); None: no answer."""
        answer = self.call(SetBool, name, SetBool.Request(data=value), timeout_s)
        return None if answer is None else (answer.success, answer.message)

    @staticmethod
    def wait_until(predicate, timeout_s: float, period_s: float = 0.02) -> bool:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if predicate():
                return True
            time.sleep(period_s)
        return bool(predicate())

    def now_ns(self) -> int:
        """The joint's clock [ns] (sim time with `sim_time`, else the wall's)."""
        return self.get_clock().now().nanoseconds

    def now_s(self) -> float:
        return self.now_ns() * 1e-9

    def sleep(self, seconds: float) -> None:
        """Wait `seconds` of the joint's clock (`wait_for`'s wall cap)."""
        self.wait_for(lambda: False, seconds, period_s=min(0.01, seconds))

    def wait_for(self, predicate, timeout_s: float, period_s: float = 0.02) -> bool:
        """Until `predicate()` or `timeout_s` of the joint's clock (`wait_on_clock`)."""
        return wait_on_clock(self.now_ns, predicate, timeout_s, period_s)

    def wait_for_joint(self, timeout_s: float = 20.0, *, sim: bool = True) -> bool:
        """Until the setpoint topics have subscribers and estimates are flowing (with
        `sim`, also a load topic and the ground truth)."""
        return self.wait_until(
            lambda: all(self.pubs[t].get_subscription_count() > 0 for t in SETPOINT_TOPICS)
            and self.get(self.channels.topic('stiffness_estimate')) is not None
            and (self._load_topic() is not None and self.get('truth') is not None if sim
                 else self.get('measured') is not None),
            timeout_s)

    def _load_topic(self) -> str | None:
        """The load topic the sim subscribes to (None: neither yet)."""
        if self.pubs[LOAD_TOPICS[0]].get_subscription_count() > 0:
            return LOAD_TOPICS[0]
        return LOAD_TOPICS[1] if self._joint_torque.get_subscription_count() > 0 else None

    def apply_torque(self, torque_nm: float) -> None:
        """An external torque on the joint in the sim [N·m, + toward +q], held until the
        next (the single joint's sim/external_torque, or MuJoCo's sim/joint_torque)."""
        if self._load_topic() == LOAD_TOPICS[1]:
            self._joint_torque.publish(make_joint_state(
                self.get_clock().now().to_msg(), [self.channels.joint], (), (), [torque_nm]))
        else:
            self.pubs[LOAD_TOPICS[0]].publish(Float64(data=float(torque_nm)))

    def position(self) -> float:
        """Joint angle [rad]: the sim's ground truth when there is one, else the measured
        finger_joint of joint_states (hardware); NaN before the first message."""
        truth = self.get('truth')
        if truth is not None:
            return float(truth.position[self._truth_index(truth)])
        measured = self.get('measured')
        return math.nan if measured is None else measured

    def settle(self, timeout_s: float = 15.0, window_s: float = 0.5,
               tolerance_rad: float = 2e-4, position: Callable[[], object] | None = None):
        """Wait until the joint (or every angle `position()` gives) stays within
        `tolerance_rad` for `window_s`; its angle(s) (both times on the joint's clock).

        Raises:
            NotSettled: it did not within `timeout_s`.
        """
        position = position or self.position
        state = {'ref': position(), 'since': self.now_s()}       # on the joint's clock

        def still() -> bool:
            q = position()
            if not np.max(np.abs(np.subtract(q, state['ref']))) <= tolerance_rad:
                state['ref'], state['since'] = q, self.now_s()
                return False
            return self.now_s() - state['since'] >= window_s
        if self.wait_for(still, timeout_s, period_s=0.05):
            return position()
        raise NotSettled(f'joint did not settle within {timeout_s} s (q = {position()})')

    def command(self, stiffness_nm_per_rad: float, position_rad: float) -> float:
        """Send a setpoint pair and wait for the joint to settle; returns its angle."""
        self.pubs['stiffness_setpoint'].publish(Float64(data=float(stiffness_nm_per_rad)))
        self.pubs['position_setpoint'].publish(Float64(data=float(position_rad)))
        self.sleep(0.3)
        return self.settle()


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
