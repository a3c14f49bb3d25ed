"""commander: every joint's stiffness/position setpoints and trajectories -> motor_commands,
solved coupled; estimates per joint. One node for any description (the single joint by
default; `hand_commander` is the same node under the hand's name).

Thin over `vsa_ros.control.commander.Commander` (the logic and its reactions to bad
input), `vsa_ros.control.trajectory` (trajectories checked whole, planned, sampled) and
`vsa_ros.model.coupled` (the coupled inverse and the estimate). Per joint, under the
namespace (the description's topic naming: the single joint's have no folder):
`<joint>/stiffness_setpoint`, `<joint>/position_setpoint` (Float64), `<joint>/
stiffness_estimate`, `<joint>/torque_estimate`, `<joint>/torque_estimate_band` (Float64).
For all: `joint_trajectory` (columns `<joint>` and `<joint>_stiffness`; its progress on
`trajectory_status`, what the joints are asked for now on `trajectory_desired`),
`motor_commands` (JointState, velocities along a trajectory), `stiffness_matrix` (the
model's K at the setpoint, Float64MultiArray row-major), `/diagnostics` (one status per
finger; the single joint's `<ns>/commander`), service `clear_faults`.
"""

from __future__ import annotations

import math

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

from vsa_ros.control.commander import Commander, Estimate, Event, Level, Mode
from vsa_ros.control.params import (
    ACTION_PARAMS,
    build_commander_config,
    build_default_tolerances,
    build_motion_limits,
    COMMANDER_PARAMS,
)
from vsa_ros.control.trajectory import STIFFNESS_SUFFIX
from vsa_ros.description.params import description_of_values, DESCRIPTION_PARAMS
from vsa_ros.model.build import joint_prefixes, mechanism_specs, model_of_values
from vsa_ros.nodes._convert import (
    joint_positions,
    make_joint_state,
    MalformedMessage,
    matrix_message,
)
from vsa_ros.nodes._follow import TrajectoryActionServer
from vsa_ros.nodes._ros import (
    ControlClock,
    declare_parameters,
    diagnostic_array,
    PlannedTrajectories,
    publisher,
    subscription,
    ThrottledEventLog,
)
from vsa_ros.nodes._trajectory_msgs import trajectory_status_message

__all__ = ['CommanderNode', 'HandCommanderNode']

#: An identical event is logged at most once per this many seconds (diagnostics: all).
LOG_THROTTLE_S = 2.0
_ESTIMATES = ('stiffness_estimate', 'torque_estimate', 'torque_estimate_band')


class CommanderNode(PlannedTrajectories, Node):
    NAME, DEFAULT_DESCRIPTION = 'commander', 'joint.yaml'

    def __init__(self, **kwargs) -> None:
        super().__init__(self.NAME, **kwargs)
        v = declare_parameters(self, DESCRIPTION_PARAMS)
        description = description_of_values(v, self.DEFAULT_DESCRIPTION)
        v.update(declare_parameters(self, COMMANDER_PARAMS + ACTION_PARAMS +
                                    mechanism_specs(description)))
        hand = model_of_values(description, v)
        self.core = Commander(hand, build_commander_config(v), build_motion_limits(v))
        self._control_clock = ControlClock(self, 1.0 / float(v['rate_hz']))
        self._log = ThrottledEventLog(self, LOG_THROTTLE_S)
        self._start_planner()
        self._last_event: Event | None = None
        self._last_events: dict[str, Event] = {}          # finger -> its last event
        self._worst: dict[str, Level] = {}                 # finger -> worst since the report
        self._fingers = [f.name for f in self.core.fingers]
        self._estimate: Estimate | None = None
        # Per finger, the names a motor_states / joint_states message must give whole.
        channels = [*self.core.lever_names, *hand.joint_names]
        self._motor_groups = [[self.core.motor_names[c] for c in f.motors]
                              for f in self.core.fingers]
        self._pot_groups = [[channels[c] for c in f.channels] for f in self.core.fingers]
        names = hand.joint_names
        self._commands = publisher(self, JointState, 'motor_commands')
        self._matrix = publisher(self, Float64MultiArray, 'stiffness_matrix')
        self._diagnostics = publisher(self, DiagnosticArray, '/diagnostics')
        self._status = publisher(self, DiagnosticStatus, 'trajectory_status')
        self._desired = publisher(self, JointState, 'trajectory_desired')
        self._desired_names = [*names, *(f'{n}{STIFFNESS_SUFFIX}' for n in names)]
        topic = description.joint_topic
        self._estimate_pubs = [[publisher(self, Float64, topic(n, t)) for n in names]
                               for t in _ESTIMATES]
        for n in names:
            subscription(self, Float64, topic(n, 'stiffness_setpoint'),
                         lambda msg, joint=n: self._on_setpoint(self.core.set_stiffness,
                                                                joint, msg))
            subscription(self, Float64, topic(n, 'position_setpoint'),
                         lambda msg, joint=n: self._on_setpoint(self.core.set_position,
                                                                joint, msg))
        subscription(self, JointTrajectory, 'joint_trajectory', self._on_trajectory)
        subscription(self, JointState, 'motor_states', self._on_motor_states)
        subscription(self, JointState, 'joint_states', self._on_joint_states)
        self.create_service(Trigger, 'clear_faults', self._on_clear_faults)
        self._follow = TrajectoryActionServer(self, build_default_tolerances(v, len(names)))
        self.create_timer(self._control_clock.period_s, self._step)
        self.create_timer(float(v['diagnostics_period_s']), self._publish_diagnostics)
        self.get_logger().info(self._start_line())
        self._report(self.core.start_events)      # an initial setpoint clamped into reach

    def _start_line(self) -> str:
        """Each joint's setpoint and the band it lies in, the others held where they are."""
        hand, sp = self.core.hand, self.core.setpoint
        parts = []
        for name, k, q in zip(hand.joint_names, sp.stiffness_nm_per_rad, sp.position_rad,
                              strict=True):
            low, high = hand.stiffness_band(sp.position_rad, sp.stiffness_nm_per_rad, name)
            parts.append(f'{name} {k:.4g} N*m/rad at {q:.4g} rad (reachable {low:.4f} ... '
                         f'{high:.4f})')
        return f'{hand.size} joint(s), {hand.description.routing_name} routing: holding ' \
            f'{", ".join(parts)} until setpoints arrive'

    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _report(self, events: list[Event]) -> None:
        self._log(events, self._now_s())
        for update in self.core.take_status_updates():
            self._status.publish(trajectory_status_message(
                update, self.get_namespace().strip('/') or 'vsa', self._now_s()))
            self._follow.on_status(update)
        for event in events:
            self._last_event = event
            part = event.field.split('/')[0]
            finger = part if part in self._fingers else \
                self.core.hand.description.finger_of(part)
            # An event of no one finger (a malformed message, a trajectory) is every one's.
            for name in [finger] if finger in self._fingers else self._fingers:
                self._last_events[name] = event
                self._worst[name] = max(self._worst.get(name, Level.OK), event.level)
        if any(e.level > Level.OK for e in events):
            self._publish_diagnostics()

    def _on_setpoint(self, setter, joint: str, msg: Float64) -> None:
        events = setter(joint, msg.data, self._now_s())
        self._step()              # answered at once, not at the next tick
        self._report(events)
        self._publish_matrix()

    def _states(self, msg: JointState, topic: str, groups, *, finite: bool = False
                ) -> dict[str, float] | None:
        """The message's positions, or None after reporting why it is unusable: the
        single joint's checks (lengths, duplicates), and every group (a finger's motors or
        pots) it names named whole."""
        try:
            values = joint_positions(msg, list(msg.name), finite=finite)
            for group in groups:
                missing = [n for n in group if n not in values]
                if len(missing) < len(group) and missing:
                    raise MalformedMessage('name', list(msg.name), f'missing {missing}')
            if not any(n in values for group in groups for n in group):
                raise MalformedMessage('name', list(msg.name), f'missing {list(groups[0])}')
            return values
        except MalformedMessage as exc:
            self._report([Event(Level.WARN, f'{topic}.{exc.field}', exc.value,
                                f'{topic} rejected: {exc}')])
            return None

    def _on_motor_states(self, msg: JointState) -> None:
        values = self._states(msg, 'motor_states', self._motor_groups, finite=True)
        if values is not None:
            self._report(self.core.on_motor_states(values, self._now_s()))

    def _on_joint_states(self, msg: JointState) -> None:
        core = self.core
        values = self._states(msg, 'joint_states', self._pot_groups)
        if values is None:
            return
        estimate, events = core.on_joint_states(values, self._now_s())
        self._report(events)
        if estimate is None:
            return
        self._estimate = estimate
        rows = (np.diag(estimate.stiffness_matrix_nm_per_rad), estimate.torque_nm,
                estimate.torque_band_nm)
        # The joints of the fingers this message brought (a front end may send each
        # finger's pots on their own: the others' estimates went out with theirs).
        fresh = [i for f, group in zip(core.fingers, self._pot_groups, strict=True)
                 if any(n in values for n in group) for i in f.joints]
        for pubs, row in zip(self._estimate_pubs, rows, strict=True):
            for i in fresh:
                if pubs[i].get_subscription_count():    # (while anyone listens)
                    pubs[i].publish(Float64(data=float(row[i])))

    def _step(self) -> None:
        clock_now, now, dt = self._control_clock.tick()
        output, events = self.core.step(now, dt)
        self._report(events)
        stamp = clock_now.to_msg()        # the time the command and desired state are for
        if output is not None:
            known = ~np.isnan(output)
            names = [n for n, k in zip(self.core.motor_names, known, strict=True) if k]
            velocity = self.core.output_velocity
            self._commands.publish(make_joint_state(
                stamp, names, output[known], velocity[known] if velocity is not None else ()))
        if self._desired.get_subscription_count():          # (while anyone listens)
            self._publish_desired(now, stamp)
        self._follow.step(now, stamp)

    def _publish_desired(self, now: float, stamp) -> None:
        d = self.core.desired(now)
        self._desired.publish(make_joint_state(
            stamp, self._desired_names, np.concatenate([d.position_rad, d.stiffness_nm_per_rad]),
            np.concatenate([d.velocity_rad_s, d.stiffness_rate_nm_per_rad_s])))

    def _publish_matrix(self) -> None:
        self._matrix.publish(matrix_message(self.core.setpoint.stiffness_matrix_nm_per_rad,
                                            'joint'))

    def _on_clear_faults(self, request: Trigger.Request, response: Trigger.Response):
        events = self.core.clear_faults()
        self._report(events)
        response.success = bool(events)
        response.message = '; '.join(e.message for e in events) if events else \
            f'no fault ({self.core.mode.value})'
        return response

    def _publish_diagnostics(self) -> None:
        core, sp = self.core, self.core.setpoint
        base = f'{self.get_namespace().rstrip("/")}/{self.NAME}'
        estimate = self._estimate
        prefixes = joint_prefixes(core.hand.description)
        statuses = []
        for finger in core.fingers:
            last = self._last_events.get(finger.name)
            level = Level.ERROR if finger.mode in (Mode.HOLDING, Mode.FAULT) else \
                self._worst.pop(finger.name, Level.OK)
            values: dict[str, object] = {'mode': finger.mode.value}
            for i in finger.joints:
                key = prefixes[core.hand.joint_names[i]]
                values.update({
                    f'{key}stiffness_requested_nm_per_rad': core.requested_stiffness[i],
                    f'{key}stiffness_applied_nm_per_rad': sp.stiffness_nm_per_rad[i],
                    f'{key}position_requested_rad': core.requested_position[i],
                    f'{key}position_applied_rad': sp.position_rad[i],
                    f'{key}stiffness_estimate_nm_per_rad': math.nan if estimate is None else
                    estimate.stiffness_matrix_nm_per_rad[i, i],
                    f'{key}torque_estimate_nm': math.nan if estimate is None else
                    estimate.torque_nm[i]})
            for c in finger.motors:
                values[f'{core.motor_names[c]}_target_rad'] = sp.motor_rad[c]
            off = sp.off_diagonal_nm_per_rad[np.ix_(finger.joints, finger.joints)]
            values['off_diagonal_max_nm_per_rad'] = float(np.abs(off).max())
            values['last_event'] = last.message if last else ''
            message = last.message if level == Level.WARN and last else finger.mode.value
            statuses.append((f'{base}/{finger.name}' if core.hand.description.labelled
                             else base, level, message, values))
        self._diagnostics.publish(diagnostic_array(self, statuses))
        self._publish_matrix()


class HandCommanderNode(CommanderNode):
    """The commander under the hand's name (config/hand_commander.yaml; the hand by
    default)."""

    NAME, DEFAULT_DESCRIPTION = 'hand_commander', 'hand.yaml'
