"""What every client of a running stack does (`StackClient`): publish and watch topics,
follow /diagnostics and the angles of joint_states and motor_states, call services, wait
on the stack's clock with wall deadlines; and what a trajectory client adds
(`TrajectoryClient`: send one, follow its status, record its truth and desired state)."""

from __future__ import annotations

from collections.abc import Callable, Iterable
import math
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String
from std_srvs.srv import SetBool, Trigger
from trajectory_msgs.msg import JointTrajectory

from vsa_ros.nodes._convert import stamp_s
from vsa_ros.nodes._ros import publisher, subscription
from vsa_ros.pacing import wait_on_clock

__all__ = ['StackClient', 'TrajectoryClient']


class StackClient(Node):
    """A node of a stack's namespace that watches and commands it; spin it in an executor
    thread (`nodes.spinner.Spinner`), its methods block with deadlines. With `sim_time` it
    runs on the /clock the simulated stack drives: its `sleep` and `now_ns` are then the
    stack's time; deadlines stay on the wall, generous. `joint`: the joint whose measured
    angle `latest['measured']` keeps."""

    def __init__(self, namespace: str, name: str, sim_time: bool = False, joint: str = '',
                 **kwargs) -> None:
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
        self._measured = joint
        self.pubs: dict[str, object] = {}
        subscription(self, JointState, 'joint_states', self._on_positions)
        subscription(self, JointState, 'motor_states', self._on_positions)
        subscription(self, DiagnosticArray, '/diagnostics', self._on_diagnostics, 50)

    def _on_positions(self, msg: JointState) -> None:
        """joint_states / motor_states: a malformed one is not ours to judge (the
        commander reports it), so it is skipped; of the others, the finite positions."""
        if len(msg.name) != len(msg.position):
            return
        values = {n: float(p) for n, p in zip(msg.name, msg.position, strict=True)
                  if math.isfinite(p)}
        with self.lock:
            self.angles.update(values)
            if self._measured in values:
                self.latest['measured'] = values[self._measured]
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



class TrajectoryClient(StackClient):
    """A `StackClient` that sends trajectories and follows them: their status, and while
    `recording`, the ground truth of `joint` and the desired state as time series."""

    def __init__(self, namespace: str, name: str, **kwargs) -> None:
        super().__init__(namespace, name, **kwargs)
        self.trajectories = publisher(self, JointTrajectory, 'joint_trajectory')
        self._status_sub = subscription(self, DiagnosticStatus, 'trajectory_status',
                                        self._on_status)
        subscription(self, JointState, 'trajectory_desired', self._on_desired)
        subscription(self, JointState, 'sim/ground_truth', self._on_truth)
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
        """Where the joint is in a ground truth (joints first; the first by default)."""
        names = list(msg.name)
        return names.index(self._measured) if self._measured in names else 0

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

    def last_trajectory_message(self) -> str:
        """The newest status message of the newest trajectory seen ('—' for none)."""
        with self.lock:
            return self.status[max(self.status)][-1][1] if self.status else '—'

