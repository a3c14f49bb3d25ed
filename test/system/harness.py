"""A whole simulated joint in this process: real nodes, real DDS, a probe node to drive it."""

from __future__ import annotations

import itertools
from pathlib import Path
import queue
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
import rclpy
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from vsa_ros.nodes._ros import events_executor
from vsa_ros.nodes.commander import CommanderNode
from vsa_ros.nodes.joint_client import JointClient
from vsa_ros.nodes.plant import SimPlantNode
from vsa_ros.nodes.pot_sensor import PotSensorNode

CONFIG = Path(__file__).resolve().parents[2] / 'config'
FILES = ('mechanism.yaml', 'sim.yaml', 'pot_sensor.yaml', 'commander.yaml')
_counter = itertools.count()

#: Faster moves than the defaults, so tests spend less time waiting.
FAST = {'commander': {'max_motor_speed_rad_s': 6.0},
        'sim_plant': {'motor.profile_velocity_rad_s': 8.0,
                      'motor.profile_acceleration_rad_s2': 80.0}}


class Probe(JointClient):
    """The demo's joint client plus what tests look at: every command and diagnostic."""

    def __init__(self, namespace: str, context, sim_time: bool = False) -> None:
        super().__init__(namespace, name='probe', context=context, sim_time=sim_time)
        self.diagnostics: list = []
        self.commands: list[tuple[float, tuple[float, ...]]] = []
        self.joint_states_pub = self.create_publisher(JointState, 'joint_states', 10)
        self.create_subscription(JointState, 'motor_commands', self._on_command, 10)
        self.create_subscription(DiagnosticArray, '/diagnostics', self._on_diag, 50)

    def _on_command(self, msg):
        with self.lock:
            self.commands.append((time.monotonic(), tuple(msg.position)))
            self.latest['command'] = tuple(msg.position)

    def _on_diag(self, msg):
        with self.lock:
            self.diagnostics.extend(msg.status)


#: The bringup's default clock: the plant drives /clock, the other nodes follow it.
SIM_TIME = {'sim_plant': {'publish_clock': True, 'use_sim_time': True},
            'pot_sensor': {'use_sim_time': True}, 'commander': {'use_sim_time': True}}


class JointHarness:
    """sim_plant + pot_sensor + commander in one namespace, spinning in a thread; on sim
    time (as `vsa-bringup sim` runs them) unless `sim_time` is False."""

    def __init__(self, overrides: dict[str, dict[str, object]] | None = None,
                 fast: bool = True, sim_time: bool = True) -> None:
        self.namespace = f'/t{next(_counter)}'
        self.context = rclpy.Context()
        args = ['--ros-args']
        for name in FILES:
            args += ['--params-file', str(CONFIG / name)]
        rclpy.init(context=self.context, args=args)
        merged = {k: dict(v) for k, v in (FAST if fast else {}).items()}
        for node, values in (SIM_TIME if sim_time else {}).items():
            merged.setdefault(node, {}).update(values)
        for node, values in (overrides or {}).items():
            merged.setdefault(node, {}).update(values)

        def params(node):
            return [Parameter(k, value=v) for k, v in merged.get(node, {}).items()]

        self.nodes = {}
        self._thread = None
        self._stopping = False
        self._changes: queue.Queue = queue.Queue()
        # The executor the stacks run on (rclpy's events executor): the default one
        # rebuilds its wait set at every wake-up and cost the joint twice the CPU.
        self.executor = events_executor(self.context)
        for name, cls in (('sim_plant', SimPlantNode), ('pot_sensor', PotSensorNode),
                          ('commander', CommanderNode)):
            self.add(name, cls(namespace=self.namespace, context=self.context,
                               parameter_overrides=params(name)))
        self.probe = Probe(self.namespace, self.context, sim_time)
        self.executor.add_node(self.probe)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()
        assert self.probe.wait_for_joint(30.0)

    def add(self, name, node):
        """Add a node; while spinning, between two turns of the executor (rclpy's executor
        and node destruction are not safe across threads)."""
        def add():
            self.nodes[name] = node
            self.executor.add_node(node)
        self._between_turns(add)

    def remove(self, name):
        """Remove and destroy a node (a node that dies), between two turns of the executor."""
        def remove():
            node = self.nodes.pop(name)
            self.executor.remove_node(node)
            node.destroy_node()
        self._between_turns(remove)

    def _between_turns(self, change) -> None:
        if self._thread is None:
            change()
            return
        done = threading.Event()
        self._changes.put((change, done))
        assert done.wait(30.0), 'the executor thread did not take the change'

    def _spin(self):
        try:
            while self.context.ok() and not self._stopping:
                self.executor.spin_once(timeout_sec=0.05)
                while not self._changes.empty():
                    change, done = self._changes.get()
                    change()
                    done.set()
        except Exception:   # noqa: BLE001 - shutdown of the context ends the spin
            pass

    # -- driving -----------------------------------------------------------------------
    def publish(self, topic: str, value: float) -> None:
        self.probe.publish(topic, value)

    def wait_until(self, predicate, timeout: float) -> bool:
        """Until `predicate()`, or `timeout` s of the joint's clock (sim time: a loaded
        machine stretches the deadline with the joint)."""
        return self.probe.wait_for(predicate, timeout)

    def sleep(self, seconds: float) -> None:
        """`seconds` of the joint's clock."""
        self.probe.sleep(seconds)

    def position(self) -> float:
        return self.probe.position()

    def settle(self) -> float:
        return self.probe.settle()

    def command_setpoint(self, stiffness: float, position: float) -> float:
        return self.probe.command(stiffness, position)

    def statuses(self, name_part: str):
        with self.probe.lock:
            return [s for s in self.probe.diagnostics if name_part in s.name]

    def diag_value(self, status, key):
        return next(kv.value for kv in status.values if kv.key == key)

    def close(self) -> None:
        self._stopping = True
        self._thread.join(timeout=5.0)
        self.executor.shutdown(timeout_sec=2.0)
        for node in list(self.nodes.values()) + [self.probe]:
            node.destroy_node()
        rclpy.shutdown(context=self.context)
