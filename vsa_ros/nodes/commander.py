"""commander: stiffness/position setpoints and trajectories -> motor_commands; estimates.

Thin over `vsa_ros.control.commander.Commander` (the logic and its reactions to bad
input), `vsa_ros.control.trajectory` (trajectories checked whole, planned, sampled) and
`vsa_ros.model` (the inverse solve and the torque sensor). A trajectory's progress goes
out on `trajectory_desired` (JointState) and `trajectory_status` (DiagnosticStatus).
"""

from __future__ import annotations

import math

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

from vsa_ros.control.commander import Commander, Event, Level
from vsa_ros.control.params import build_commander_config, build_motion_limits, COMMANDER_PARAMS
from vsa_ros.control.trajectory import POSITION_JOINT, STIFFNESS_JOINT
from vsa_ros.model.params import build_joint, MECHANISM_PARAMS
from vsa_ros.model.solver import stiffness_range
from vsa_ros.nodes._convert import (
    joint_positions,
    make_joint_state,
    MalformedMessage,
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

MOTOR_NAMES = ('motor_upper', 'motor_lower')
#: An identical event is logged at most once per this many seconds (diagnostics: all).
LOG_THROTTLE_S = 2.0
SENSOR_NAMES = ('lever_upper', 'lever_lower', 'finger_joint')
#: trajectory_status level per state (diagnostic_msgs/DiagnosticStatus levels).
class CommanderNode(PlannedTrajectories, Node):
    def __init__(self, **kwargs) -> None:
        super().__init__('commander', **kwargs)
        values = declare_parameters(self, MECHANISM_PARAMS + COMMANDER_PARAMS)
        self.core = Commander(build_joint(values), build_commander_config(values),
                              build_motion_limits(values))
        self._control_clock = ControlClock(self, 1.0 / float(values['rate_hz']))
        self._last_event: Event | None = None
        self._worst_since_report = Level.OK     # worst event level since the last status
        self._log = ThrottledEventLog(self, LOG_THROTTLE_S)
        self._estimate = (math.nan, math.nan)
        self._start_planner()

        self._commands = publisher(self, JointState, 'motor_commands')
        self._stiffness_pub = publisher(self, Float64, 'stiffness_estimate')
        self._torque_pub = publisher(self, Float64, 'torque_estimate')
        self._band_pub = publisher(self, Float64, 'torque_estimate_band')
        self._diagnostics = publisher(self, DiagnosticArray, '/diagnostics')
        self._desired = publisher(self, JointState, 'trajectory_desired')
        self._status = publisher(self, DiagnosticStatus, 'trajectory_status')
        subscription(self, JointTrajectory, 'joint_trajectory', self._on_trajectory)
        subscription(self, Float64, 'stiffness_setpoint', self._on_stiffness)
        subscription(self, Float64, 'position_setpoint', self._on_position)
        subscription(self, JointState, 'joint_states', self._on_joint_states)
        subscription(self, JointState, 'motor_states', self._on_motor_states)
        self.create_service(Trigger, 'clear_faults', self._on_clear_faults)
        self.create_timer(self._control_clock.period_s, self._on_timer)
        self.create_timer(float(values['diagnostics_period_s']), self._publish_diagnostics)

        span = stiffness_range(self.core.joint, 0.0)
        self.get_logger().info(
            f'reachable stiffness at q0 = 0: {span.minimum_nm_per_rad:.4f} ... '
            f'{span.maximum_nm_per_rad:.4f} N*m/rad (joint radius '
            f'{self.core.joint.joint_radius_m} m, lever limit '
            f'{math.degrees(self.core.joint.max_lever_angle_rad):.0f} deg); holding '
            f'{self.core.setpoint.stiffness_nm_per_rad:.4g} N*m/rad at '
            f'{self.core.setpoint.position_rad:.4g} rad until setpoints arrive')

    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _report(self, events: list[Event]) -> None:
        self._log(events, self._now_s())
        self._publish_status()
        for event in events:
            self._last_event = event
            self._worst_since_report = max(self._worst_since_report, event.level)
        if any(e.level > Level.OK for e in events):
            self._publish_diagnostics()

    def _on_stiffness(self, msg: Float64) -> None:
        self._report(self.core.set_stiffness(msg.data, self._now_s()))
        self._step()        # answer a setpoint at once, not at the next tick

    def _on_position(self, msg: Float64) -> None:
        self._report(self.core.set_position(msg.data, self._now_s()))
        self._step()

    def _positions(self, msg: JointState, topic: str, names, *, finite: bool = False
                   ) -> dict[str, float] | None:
        """Positions of `names`, or None after reporting why the message is unusable."""
        try:
            return joint_positions(msg, names, finite=finite)
        except MalformedMessage as exc:
            self._report([Event(Level.WARN, f'{topic}.{exc.field}', exc.value,
                                f'{topic} rejected: {exc}')])
            return None

    def _on_motor_states(self, msg: JointState) -> None:
        p = self._positions(msg, 'motor_states', MOTOR_NAMES, finite=True)
        if p is None:
            return
        self._report(self.core.on_motor_states(p['motor_upper'], p['motor_lower'],
                                               self._now_s()))

    def _on_joint_states(self, msg: JointState) -> None:
        p = self._positions(msg, 'joint_states', SENSOR_NAMES)
        if p is None:
            return
        estimate, events = self.core.on_joint_states(
            p['lever_upper'], p['lever_lower'], p['finger_joint'], self._now_s())
        self._report(events)
        if estimate is not None:
            self._estimate = (float(estimate.stiffness_nm_per_rad),
                              float(estimate.external_torque_nm))
            self._stiffness_pub.publish(Float64(data=self._estimate[0]))
            self._torque_pub.publish(Float64(data=self._estimate[1]))
            self._band_pub.publish(Float64(data=float(estimate.torque_band_nm)))

    def _on_timer(self) -> None:
        self._step()

    def _step(self) -> None:
        clock_now, now, dt = self._control_clock.tick()
        output, events = self.core.step(now, dt)
        self._report(events)
        stamp = clock_now.to_msg()        # the time the command and desired state are for
        if output is not None:
            self._commands.publish(make_joint_state(stamp, MOTOR_NAMES, output,
                                                    self.core.output_velocity or ()))
        desired = self.core.desired(now)
        self._desired.publish(make_joint_state(
            stamp, (POSITION_JOINT, STIFFNESS_JOINT),
            (desired.position_rad, desired.stiffness_nm_per_rad),
            (desired.velocity_rad_s, desired.stiffness_rate_nm_per_rad_s)))

    def _publish_status(self) -> None:
        """Every change of a trajectory's execution, in order."""
        updates, self.core.status_updates = self.core.status_updates, []
        for u in updates:
            self._status.publish(trajectory_status_message(
                u, self.get_namespace().strip('/') or 'vsa', self._now_s()))

    def _on_clear_faults(self, request: Trigger.Request, response: Trigger.Response):
        events = self.core.clear_fault()
        self._report(events)
        response.success = bool(events)
        response.message = events[0].message if events else f'no fault ({self.core.mode.value})'
        return response

    def _publish_diagnostics(self) -> None:
        core, sp = self.core, self.core.setpoint
        level = Level.ERROR if core.mode.name in ('HOLDING', 'FAULT') else \
            self._worst_since_report
        self._worst_since_report = Level.OK
        values = {
            'mode': core.mode.value,
            'stiffness_requested_nm_per_rad': core.requested_stiffness,
            'stiffness_applied_nm_per_rad': sp.stiffness_nm_per_rad,
            'position_requested_rad': core.requested_position,
            'position_applied_rad': sp.position_rad,
            'motor_upper_target_rad': sp.motor_upper_rad,
            'motor_lower_target_rad': sp.motor_lower_rad,
            'stiffness_estimate_nm_per_rad': self._estimate[0],
            'torque_estimate_nm': self._estimate[1],
            'last_event': self._last_event.message if self._last_event else '',
        }
        message = self._last_event.message if level == Level.WARN else core.mode.value
        self._diagnostics.publish(diagnostic_array(
            self, [(f'{self.get_namespace().rstrip("/")}/commander', level, message, values)]))


def main() -> None:
    main_for(CommanderNode)


if __name__ == '__main__':
    main()
