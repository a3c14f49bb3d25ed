"""hand_commander: every joint's stiffness/position setpoints and hand trajectories ->
the 18 motors' motor_commands, solved coupled; estimates per joint.

Thin over `vsa_ros.hand.commander.HandCommander` (the logic and its reactions) and
`vsa_ros.hand.coupled` (the coupled inverse and the estimate). Per joint, under the hand's
namespace: `<joint>/stiffness_setpoint`, `<joint>/position_setpoint` (Float64, as the
single joint's), `<joint>/stiffness_estimate`, `<joint>/torque_estimate` (Float64). For
the hand: `joint_trajectory` (columns `<joint>` and `<joint>_stiffness`; accepted,
rejected with the reason, succeeded, aborted come back on `trajectory_status`; what the
joints are asked for now on `trajectory_desired`: JointState `<joint>` and
`<joint>_stiffness`, position = desired q [rad] and k [N·m/rad], velocity = their rates),
`motor_commands` (JointState, all 18 motors, velocities along a trajectory),
`stiffness_matrix` (the model's K at the current setpoint, Float64MultiArray row-major),
`/diagnostics` (one status per finger), service `clear_faults`.
"""

from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

from vsa_ros.control.commander import Event, Level, Mode
from vsa_ros.control.params import build_commander_config
from vsa_ros.hand.build import build_coupled_hand
from vsa_ros.hand.commander import HandCommander
from vsa_ros.hand.params import build_hand_motion_limits, HAND_COMMANDER_PARAMS
from vsa_ros.hand.trajectory import STIFFNESS_SUFFIX
from vsa_ros.model.errors import ModelError
from vsa_ros.nodes._convert import (
    joint_positions,
    make_joint_state,
    MalformedMessage,
    matrix_message,
    trajectory_status_message,
)
from vsa_ros.nodes._ros import (
    ControlClock,
    declare_parameters,
    diagnostic_array,
    main_for,
    PlannedTrajectories,
    publisher,
    subscription,
    ThrottledEventLog,
)

#: An identical event is logged at most once per this many seconds (diagnostics: all).
LOG_THROTTLE_S = 2.0


class HandCommanderNode(PlannedTrajectories, Node):
    def __init__(self, **kwargs) -> None:
        super().__init__('hand_commander', **kwargs)
        v = declare_parameters(self, HAND_COMMANDER_PARAMS)
        hand = build_coupled_hand(v)
        self.core = HandCommander(hand, build_commander_config(v),
                                  build_hand_motion_limits(v))
        self._control_clock = ControlClock(self, 1.0 / float(v['rate_hz']))
        self._log = ThrottledEventLog(self, LOG_THROTTLE_S)
        self._start_planner()
        self._last_events: dict[str, Event] = {}          # finger -> its last event
        self._worst: dict[str, Level] = {}                 # finger -> worst since the report
        self._fingers = [f.name for f in hand.description.fingers]
        self._latest: dict[str, float] = {}                # newest angle of every name
        names = hand.joint_names
        self._lever_names = hand.description.lever_names
        self._commands = publisher(self, JointState, 'motor_commands')
        self._matrix = publisher(self, Float64MultiArray, 'stiffness_matrix')
        self._diagnostics = publisher(self, DiagnosticArray, '/diagnostics')
        self._status = publisher(self, DiagnosticStatus, 'trajectory_status')
        self._desired = publisher(self, JointState, 'trajectory_desired')
        self._desired_names = [*names, *(f'{n}{STIFFNESS_SUFFIX}' for n in names)]
        topic = hand.description.joint_topic
        self._stiffness_pub = {n: publisher(self, Float64, topic(n, 'stiffness_estimate'))
                               for n in names}
        self._torque_pub = {n: publisher(self, Float64, topic(n, 'torque_estimate'))
                            for n in names}
        for n in names:
            subscription(self, Float64, topic(n, 'stiffness_setpoint'),
                         lambda msg, joint=n: self._on_stiffness(joint, msg))
            subscription(self, Float64, topic(n, 'position_setpoint'),
                         lambda msg, joint=n: self._on_position(joint, msg))
        subscription(self, JointTrajectory, 'joint_trajectory', self._on_trajectory)
        subscription(self, JointState, 'motor_states', self._on_motor_states)
        subscription(self, JointState, 'joint_states', self._on_joint_states)
        self.create_service(Trigger, 'clear_faults', self._on_clear_faults)
        self.create_timer(self._control_clock.period_s, self._step)
        self.create_timer(float(v['diagnostics_period_s']), self._publish_diagnostics)
        sp = self.core.setpoint
        self.get_logger().info(
            f'hand of {len(names)} joints ({hand.description.routing_name} routing): holding '
            + ', '.join(f'{n} {k:.3g} N*m/rad' for n, k in zip(names, sp.stiffness_nm_per_rad,
                                                                 strict=True))
            + ' until setpoints arrive')

    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _report(self, events: list[Event]) -> None:
        self._log(events, self._now_s())
        updates, self.core.status_updates = self.core.status_updates, []
        for update in updates:
            self._status.publish(trajectory_status_message(
                update, self.get_namespace().strip('/') or 'hand', self._now_s()))
        for event in events:
            part = event.field.split('/')[0]
            finger = part if part in self._fingers else \
                self.core.hand.description.finger_of(part)
            # An event of no one finger (a malformed message, a trajectory) is every one's.
            for name in [finger] if finger in self._fingers else self._fingers:
                self._last_events[name] = event
                self._worst[name] = max(self._worst.get(name, Level.OK), event.level)
        if any(e.level > Level.OK for e in events):
            self._publish_diagnostics()

    def _on_stiffness(self, joint: str, msg: Float64) -> None:
        self._report(self.core.set_stiffness(joint, msg.data, self._now_s()))
        self._publish_matrix()

    def _on_position(self, joint: str, msg: Float64) -> None:
        self._report(self.core.set_position(joint, msg.data, self._now_s()))
        self._publish_matrix()

    def _states(self, msg: JointState, topic: str) -> dict[str, float] | None:
        try:          # the single joint's checks (lengths, duplicates); every name taken
            return joint_positions(msg, list(msg.name))
        except MalformedMessage as exc:
            self._report([Event(Level.WARN, f'{topic}.{exc.field}', exc.value,
                                f'{topic} rejected: {exc}')])
            return None

    def _on_motor_states(self, msg: JointState) -> None:
        values = self._states(msg, 'motor_states')
        if values is not None:
            self._report(self.core.on_motor_states(values, self._now_s()))

    def _on_joint_states(self, msg: JointState) -> None:
        values = self._states(msg, 'joint_states')
        if values is None:
            return
        self._report(self.core.on_joint_states(values, self._now_s()))
        # The estimate needs every angle; a front end may send them in several messages.
        self._latest.update(values)
        names = self.core.hand.joint_names
        if all(n in self._latest for n in (*names, *self._lever_names)):
            self._publish_estimates(self._latest)

    def _publish_estimates(self, values: dict[str, float]) -> None:
        names = self.core.hand.joint_names
        try:
            torque, stiffness = self.core.hand.estimate(
                np.array([values[n] for n in self._lever_names]),
                np.array([values[n] for n in names]))
        except ModelError as exc:
            self._report([Event(Level.WARN, f'joint_states.{exc.field}', exc.value,
                                f'joint_states: no estimate: {exc}')])
            return
        for i, n in enumerate(names):
            self._stiffness_pub[n].publish(Float64(data=float(stiffness[i, i])))
            self._torque_pub[n].publish(Float64(data=float(torque[i])))

    def _step(self) -> None:
        clock_now, now, dt = self._control_clock.tick()
        output, events = self.core.step(now, dt)
        self._report(events)
        self._publish_desired(clock_now, now)
        if output is None:
            return
        known = ~np.isnan(output)
        names = [n for n, k in zip(self.core.motor_names, known, strict=True) if k]
        velocity = self.core.output_velocity
        self._commands.publish(make_joint_state(
            clock_now.to_msg(), names, output[known],
            velocity[known] if velocity is not None else ()))

    def _publish_desired(self, clock_now, now: float) -> None:
        """trajectory_desired: every joint's desired position and stiffness, and rates."""
        q, k = self.core.desired(now)
        qd, kd = self.core.desired_rates(now)
        self._desired.publish(make_joint_state(
            clock_now.to_msg(), self._desired_names, np.concatenate([q, k]),
            np.concatenate([qd, kd])))

    def _publish_matrix(self) -> None:
        self._matrix.publish(matrix_message(self.core.setpoint.stiffness_matrix_nm_per_rad,
                                            'joint'))

    def _on_clear_faults(self, request: Trigger.Request, response: Trigger.Response):
        events = self.core.clear_faults()
        self._report(events)
        response.success = bool(events)
        response.message = '; '.join(e.message for e in events) if events else 'no fault'
        return response

    def _publish_diagnostics(self) -> None:
        core, sp = self.core, self.core.setpoint
        statuses = []
        for finger in core.fingers:
            j = finger.joints
            names = [core.hand.joint_names[i] for i in j]
            last = self._last_events.get(finger.name)
            level = Level.ERROR if finger.mode in (Mode.HOLDING, Mode.FAULT) else \
                self._worst.pop(finger.name, Level.OK)
            values = {'mode': finger.mode.value}
            for i, n in zip(j, names, strict=True):
                values[f'{n}.stiffness_requested_nm_per_rad'] = core.requested_stiffness[i]
                values[f'{n}.stiffness_applied_nm_per_rad'] = sp.stiffness_nm_per_rad[i]
                values[f'{n}.position_applied_rad'] = sp.position_rad[i]
            off = sp.off_diagonal_nm_per_rad[np.ix_(j, j)]
            values['off_diagonal_max_nm_per_rad'] = float(np.abs(off).max())
            values['last_event'] = last.message if last else ''
            message = last.message if level == Level.WARN and last else finger.mode.value
            statuses.append((f'{self.get_namespace().rstrip("/")}/hand_commander/{finger.name}',
                             level, message, values))
        self._diagnostics.publish(diagnostic_array(self, statuses))
        self._publish_matrix()


def main() -> None:
    main_for(HandCommanderNode)


if __name__ == '__main__':
    main()
