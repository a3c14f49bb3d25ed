"""A client of one joint of a running stack (the single joint's, or a description's):
sends its setpoints and loads, watches its estimates and angle, waits for it to settle;
a `TrajectoryClient` besides (`nodes.stack_client`).

The command-line programs (vsa-ctl, vsa-demo, vsa-zero, the experiments, the calibration
check) and the tests drive a running joint through it exactly as a user would, over DDS,
with bounded waits. It is the only place they touch ROS.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
import math

import numpy as np
from std_msgs.msg import Float64

from vsa_ros.description.description import JointChannels, SINGLE_JOINT
from vsa_ros.nodes._ros import publisher
from vsa_ros.nodes.stack_client import TrajectoryClient

__all__ = ['JointClient', 'NotSettled']

SETPOINT_TOPICS = ('stiffness_setpoint', 'position_setpoint')
#: What it watches of its joint (its own topics: the single joint's are the namespace's).
WATCHED = ('stiffness_estimate', 'torque_estimate', 'sim/stiffness')
#: The sim's external torque on the joint (Float64, its own topic).
LOAD_TOPIC = 'sim/external_torque'


class NotSettled(TimeoutError):
    """The joint did not come to rest within the time allowed."""


class JointClient(TrajectoryClient):
    """`channels` picks the joint of a description (default: the single joint's names):
    its setpoints, estimates, angle and load. `watched`: other Float64 topics to keep
    instead of its own (`WATCHED`)."""

    def __init__(self, namespace: str, name: str = 'joint_client', sim_time: bool = False,
                 watched: Iterable[str] | None = None,
                 channels: JointChannels = SINGLE_JOINT, **kwargs) -> None:
        super().__init__(namespace, name, sim_time=sim_time, joint=channels.joint, **kwargs)
        self.channels = channels
        for topic in SETPOINT_TOPICS:
            self.pubs[topic] = publisher(self, Float64, channels.topic(topic))
        self.load = publisher(self, Float64, channels.topic(LOAD_TOPIC))
        self.watch_floats([channels.topic(t) for t in WATCHED] if watched is None else watched)

    def wait_for_joint(self, timeout_s: float = 20.0, *, sim: bool = True) -> bool:
        """Until the setpoint topics have subscribers and estimates are flowing (with
        `sim`, also its load topic and the ground truth)."""
        return self.wait_until(
            lambda: all(self.pubs[t].get_subscription_count() > 0 for t in SETPOINT_TOPICS)
            and self.get(self.channels.topic('stiffness_estimate')) is not None
            and (self.load.get_subscription_count() > 0 and self.get('truth') is not None
                 if sim else self.get('measured') is not None),
            timeout_s)

    def apply_torque(self, torque_nm: float) -> None:
        """An external torque on the joint in the sim [N·m, + toward +q], held until the
        next (its own sim/external_torque)."""
        self.load.publish(Float64(data=float(torque_nm)))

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
