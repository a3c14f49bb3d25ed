"""A motion-stack client in the test's process, against a bringup in its own: a
FollowJointTrajectory action client (as MoveIt's or rqt's), a /tf and /tf_static listener
that chains the transforms itself, the latched robot_description. Waits on events (results,
messages), never on the machine's speed."""

from __future__ import annotations

import math
import threading
import time

from builtin_interfaces.msg import Duration
from control_msgs.action import FollowJointTrajectory
from control_msgs.msg import JointTolerance
import numpy as np
import rclpy
from rclpy.action import ActionClient
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String
from tf2_msgs.msg import TFMessage
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from vsa_ros.nodes._convert import stamp_s
from vsa_ros.nodes.spinner import Spinner

LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: How long a goal may take on a loaded machine (the sim slows down with it: waits stretch).
RESULT_S = 120.0
SUCCEEDED = 4                   # action_msgs GoalStatus
#: How long a succeeded goal's last feedback may trail its result.
FEEDBACK_CATCH_UP_S = 10.0


def duration(seconds: float) -> Duration:
    sec = math.floor(seconds)
    return Duration(sec=int(sec), nanosec=int(round((seconds - sec) * 1e9)))


def goal(points: list[tuple[float, dict[str, float]]], *, path=None, tolerance=None,
         goal_time_s: float = 0.0, stamp=None) -> FollowJointTrajectory.Goal:
    """A goal of (time_from_start [s], {column: value}) points, same columns in each;
    `path`/`tolerance`: {column: position tolerance}."""
    g = FollowJointTrajectory.Goal()
    g.trajectory.joint_names = list(points[0][1])
    for t, values in points:
        g.trajectory.points.append(JointTrajectoryPoint(
            positions=[float(values[n]) for n in g.trajectory.joint_names],
            time_from_start=duration(t)))
    if stamp is not None:
        g.trajectory.header.stamp = stamp
    g.path_tolerance = [JointTolerance(name=n, position=v) for n, v in (path or {}).items()]
    g.goal_tolerance = [JointTolerance(name=n, position=v)
                        for n, v in (tolerance or {}).items()]
    g.goal_time_tolerance = duration(goal_time_s)
    return g


def _at_last_point(outcome: 'Outcome', g: FollowJointTrajectory.Goal) -> bool:
    """The goal's latest feedback desires its last point, in every column it names."""
    fb = list(outcome.feedback)
    if not fb:
        return False
    last = fb[-1].feedback
    desired = dict(zip(last.joint_names, last.desired.positions, strict=True))
    return all(abs(desired.get(n, math.nan) - v) < 1e-9 for n, v in
               zip(g.trajectory.joint_names, g.trajectory.points[-1].positions, strict=True))


class Outcome:
    """One goal's life as its client saw it."""

    def __init__(self) -> None:
        self.handle = None
        self.feedback: list = []
        self.status: int | None = None
        self.result = None
        self.done = threading.Event()

    @property
    def code(self) -> int:
        return self.result.error_code

    @property
    def message(self) -> str:
        return self.result.error_string


class MotionClient:
    def __init__(self, namespace: str) -> None:
        self.tf: list[TFMessage] = []
        self.static: dict[str, object] = {}
        self.joint_states: dict[float, dict[str, float]] = {}
        self.description: str | None = None
        self._lock = threading.Lock()
        self._setpoints: dict[str, object] = {}
        self._spinner = Spinner(lambda context: self._build(namespace, context))
        self.context, self.executor = self._spinner.context, self._spinner.executor

    def _build(self, namespace: str, context: rclpy.Context) -> Node:
        """The client's node, every entity made before it spins."""
        n = self.node = rclpy.create_node('motion_client', namespace=namespace,
                                          context=context)
        self.client = ActionClient(n, FollowJointTrajectory, 'follow_joint_trajectory')
        n.create_subscription(TFMessage, '/tf', self._on_tf, 100)
        n.create_subscription(TFMessage, '/tf_static', lambda m: self.static.update(
            {t.child_frame_id: t for t in m.transforms}), LATCHED)
        n.create_subscription(String, 'robot_description',
                              lambda m: setattr(self, 'description', m.data), LATCHED)
        n.create_subscription(JointState, 'joint_states', self._on_joint_states, 100)
        self.trajectories = n.create_publisher(JointTrajectory, 'joint_trajectory', 10)
        return n

    def _on_executor(self, call) -> None:
        """Run `call` on the executor's thread, now (its next event, else)."""
        self.executor.create_task(call)
        self.executor.wake()

    def _on_tf(self, msg: TFMessage) -> None:
        with self._lock:
            self.tf.append(msg)
            del self.tf[:-2000]

    def _on_joint_states(self, msg: JointState) -> None:
        with self._lock:
            self.joint_states[stamp_s(msg.header.stamp)] = dict(zip(msg.name, msg.position,
                                                                    strict=True))
            if len(self.joint_states) > 2000:
                self.joint_states.pop(next(iter(self.joint_states)))

    def wait_until(self, condition, timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if condition():
                return True
            time.sleep(0.02)
        return bool(condition())

    # -- goals ----------------------------------------------------------------------------
    def send(self, g: FollowJointTrajectory.Goal) -> Outcome:
        """Send a goal; the returned Outcome fills in as it runs (`done` when ended)."""
        outcome = Outcome()

        def on_result(future) -> None:
            response = future.result()
            outcome.status, outcome.result = response.status, response.result
            outcome.done.set()

        def on_goal(future) -> None:
            outcome.handle = future.result()
            outcome.handle.get_result_async().add_done_callback(on_result)

        def send_now() -> None:
            self.client.send_goal_async(g, feedback_callback=outcome.feedback.append
                                        ).add_done_callback(on_goal)
        # From the executor's thread: rclpy's ActionClient notes a goal only after sending
        # it, and an answer taken in between by the executor thread is dropped ("unexpected
        # goal response"), the goal then never seen to end (CI, against a quick server).
        self._on_executor(send_now)
        return outcome

    def cancel(self, outcome: Outcome) -> None:
        """Cancel a running goal (from the executor's thread, as `send`)."""
        self._on_executor(outcome.handle.cancel_goal_async)

    def run(self, g: FollowJointTrajectory.Goal, timeout_s: float = RESULT_S) -> Outcome:
        outcome = self.send(g)
        assert outcome.done.wait(timeout_s), 'no result'
        if outcome.status == SUCCEEDED and g.trajectory.points:
            # The result and the feedback come on different DDS entities: on a loaded
            # machine the result may overtake the goal's last feedback (sent before it, at
            # the step that ended the goal, past the trajectory's end: its last point).
            self.wait_until(lambda: _at_last_point(outcome, g), FEEDBACK_CATCH_UP_S)
        return outcome

    def wait_running(self, column: str, value: float, timeout_s: float = 120.0) -> None:
        """Until the commander takes goals (sensors up): a small goal succeeds."""
        assert self.client.wait_for_server(timeout_s), 'no follow_joint_trajectory server'
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            outcome = self.run(goal([(0.5, {column: value})]))
            if outcome.code == 0:
                return
            assert 'not running' in outcome.message, outcome.message
            time.sleep(0.5)
        raise AssertionError('the commander never took a goal')

    def publish_setpoint(self, topic: str, value: float) -> None:
        if topic not in self._setpoints:
            self._setpoints[topic] = self.node.create_publisher(Float64, topic, 10)
            self.wait_until(lambda: self._setpoints[topic].get_subscription_count() > 0, 10)
        self._setpoints[topic].publish(Float64(data=float(value)))

    # -- tf -------------------------------------------------------------------------------
    def pose(self, frame: str, root: str, dynamic: dict[str, object]) -> np.ndarray:
        """`frame`'s pose in `root` (4 × 4), chaining /tf_static and the `dynamic`
        transforms (child -> TransformStamped) as a TF buffer does."""
        transforms = {**self.static, **dynamic}
        pose = np.eye(4)
        while frame != root:
            tf = transforms[frame]
            local = np.eye(4)
            r, t = tf.transform.rotation, tf.transform.translation
            local[:3, :3] = Rotation.from_quat([r.x, r.y, r.z, r.w]).as_matrix()
            local[:3, 3] = (t.x, t.y, t.z)
            pose = local @ pose
            frame = tf.header.frame_id
        return pose

    def check_tf(self, description, frames: set[str], messages: int = 20) -> dict[str, float]:
        """The last `messages` /tf messages, each matched with the joint_states message of
        the same stamp: every frame of `frames` where the description's forward kinematics
        put it at those angles (at least half of them matched). The last angles."""
        from vsa_ros.description.urdf import frame_poses, ROOT_LINK
        assert self.wait_until(lambda: len(self.tf) > messages, 30)
        checked, angles = 0, {}
        for msg in list(self.tf)[-messages:]:
            stamp = msg.transforms[0].header.stamp
            angles = self.joint_states.get(stamp_s(stamp), angles)
            if stamp_s(stamp) not in self.joint_states:
                continue
            dynamic = {t.child_frame_id: t for t in msg.transforms}
            expected = frame_poses(description, angles)
            for frame in frames:
                np.testing.assert_allclose(self.pose(frame, ROOT_LINK, dynamic),
                                           expected[frame], atol=1e-9)
            checked += 1
        assert checked >= messages // 2, checked
        return angles

    def close(self) -> None:
        self.client.destroy()           # (a node's destroy leaves its action clients)
        self._spinner.close()
