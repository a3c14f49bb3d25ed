"""A client of one joint's topics: sends setpoints and loads, watches what comes back.

Used by vsa-demo (and the experiment scripts and tests): it drives a running joint exactly
as a user would, over DDS, with bounded waits.
"""

from __future__ import annotations

import math
import threading
import time

from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from vsa_ros.nodes._ros import publisher, subscription

__all__ = ['JointClient', 'NotSettled']

SETPOINT_TOPICS = ('stiffness_setpoint', 'position_setpoint', 'sim/external_torque')
WATCHED = ('stiffness_estimate', 'torque_estimate', 'sim/stiffness')


class NotSettled(TimeoutError):
    """The joint did not come to rest within the time allowed."""


class JointClient(Node):
    """Spin it in an executor thread; its methods block with deadlines."""

    def __init__(self, namespace: str, name: str = 'joint_client', **kwargs) -> None:
        super().__init__(name, namespace=namespace, **kwargs)
        self.lock = threading.Lock()
        self.latest: dict[str, object] = {}
        self.pubs = {t: publisher(self, Float64, t) for t in SETPOINT_TOPICS}
        for topic in WATCHED:
            subscription(self, Float64, topic, lambda m, t=topic: self._keep(t, m.data))
        subscription(self, JointState, 'sim/ground_truth', lambda m: self._keep('truth', m))

    def _keep(self, key: str, value: object) -> None:
        with self.lock:
            self.latest[key] = value

    def get(self, key: str):
        with self.lock:
            return self.latest.get(key)

    def publish(self, topic: str, value: float) -> None:
        self.pubs[topic].publish(Float64(data=float(value)))

    @staticmethod
    def wait_until(predicate, timeout_s: float, period_s: float = 0.02) -> bool:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if predicate():
                return True
            time.sleep(period_s)
        return bool(predicate())

    def wait_for_joint(self, timeout_s: float = 20.0) -> bool:
        """Until every setpoint topic has a subscriber and estimates are flowing."""
        return self.wait_until(
            lambda: all(p.get_subscription_count() > 0 for p in self.pubs.values())
            and self.get('stiffness_estimate') is not None and self.get('truth') is not None,
            timeout_s)

    def position(self) -> float:
        """True joint angle from sim/ground_truth [rad] (NaN before the first message)."""
        truth = self.get('truth')
        return math.nan if truth is None else float(truth.position[0])

    def settle(self, timeout_s: float = 15.0, window_s: float = 0.5,
               tolerance_rad: float = 2e-4) -> float:
        """Wait until the joint stays within `tolerance_rad` for `window_s`; its angle.

        Raises:
            NotSettled: it did not within `timeout_s`.
        """
        deadline = time.monotonic() + timeout_s
        ref, since = self.position(), time.monotonic()
        while time.monotonic() < deadline:
            time.sleep(0.05)
            q = self.position()
            if not abs(q - ref) <= tolerance_rad:
                ref, since = q, time.monotonic()
            elif time.monotonic() - since >= window_s:
                return q
        raise NotSettled(f'joint did not settle within {timeout_s} s (q = {self.position()})')

    def command(self, stiffness_nm_per_rad: float, position_rad: float) -> float:
        """Send a setpoint pair and wait for the joint to settle; returns its angle."""
        self.publish('stiffness_setpoint', stiffness_nm_per_rad)
        self.publish('position_setpoint', position_rad)
        time.sleep(0.3)
        return self.settle()
