"""The hand's client for vsa-demo hand: a `JointClient` that also watches the sim's
ground truth of every joint, the contact forces, the object's pose and the stiffness
probe, and pushes the object. Spin it with `Spinner`."""

from __future__ import annotations

import math
import time

from geometry_msgs.msg import PoseStamped, Vector3
import numpy as np
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

from vsa_ros.nodes._ros import publisher, subscription
from vsa_ros.nodes.joint_client import JointClient

__all__ = ['HandClient']


class HandClient(JointClient):
    """On the hand's clock (vsa-bringup hand sim drives /clock): waits are in its time."""

    def __init__(self, namespace: str, **kwargs) -> None:
        # What the plant measured by probing: a matrix (each joint's sim/stiffness: a Float64).
        super().__init__(namespace, name='hand_demo', sim_time=True, watched=(), **kwargs)
        self.contacts: dict[str, float] = {}
        self.object_xyz = np.full(3, math.nan)
        self.object_quat = np.array([1.0, 0.0, 0.0, 0.0])
        self.history: list[tuple[float, dict[str, float]]] = []
        self.probed: list[np.ndarray] = []
        self._start = time.monotonic()
        subscription(self, JointState, 'sim/contact_forces', self._on_contacts)
        subscription(self, PoseStamped, 'sim/object_pose', self._on_pose)
        subscription(self, Float64MultiArray, 'sim/stiffness_matrix', self._on_probed)
        self.force = publisher(self, Vector3, 'sim/object_force')

    def _on_contacts(self, msg: JointState) -> None:
        with self.lock:
            self.contacts = dict(zip(msg.name, msg.effort, strict=True))
            self.history.append((time.monotonic() - self._start, dict(self.contacts)))

    def _on_probed(self, msg: Float64MultiArray) -> None:
        size = msg.layout.dim[0].size
        with self.lock:
            self.probed.append(np.array(msg.data).reshape(size, size))

    def _on_pose(self, msg: PoseStamped) -> None:
        p, o = msg.pose.position, msg.pose.orientation
        with self.lock:
            self.object_xyz = np.array([p.x, p.y, p.z])
            self.object_quat = np.array([o.w, o.x, o.y, o.z])

    def object_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """(xyz [m], quaternion w, x, y, z) of the object, copies."""
        with self.lock:
            return self.object_xyz.copy(), self.object_quat.copy()

    def positions(self, names: list[str]) -> np.ndarray:
        """The sim's true angle of each joint [rad] (NaN before the first message)."""
        truth = self.get('truth')
        known = dict(zip(truth.name, truth.position, strict=True)) if truth else {}
        return np.array([known.get(n, math.nan) for n in names])

    def refusals(self) -> list[str]:
        """Every status message of a trajectory that was rejected or aborted."""
        with self.lock:
            return [text for entries in self.status.values() for state, text in entries
                    if state in ('rejected', 'aborted')]

    def push(self, force) -> None:
        self.force.publish(Vector3(x=float(force[0]), y=float(force[1]), z=float(force[2])))

    def measure_stiffness(self) -> np.ndarray:
        """K as the sim measures it: each joint pushed with ±5 mN·m, motors held."""
        with self.lock:
            before = len(self.probed)
        if self.call(Trigger, 'sim/measure_stiffness', Trigger.Request(), 60.0) is None:
            raise RuntimeError('sim/measure_stiffness not offered or not answered')
        if not self.wait_until(lambda: len(self.probed) > before, 10.0):
            raise RuntimeError('no sim/stiffness_matrix after sim/measure_stiffness')
        with self.lock:
            return self.probed[-1]
