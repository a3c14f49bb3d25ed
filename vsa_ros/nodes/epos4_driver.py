"""epos4_driver: two Maxon EPOS4 drives on one CAN bus <-> motor_commands / motor_states.

Thin over `vsa_ros.epos4` (CANopen, CiA 402, the cyclic SYNC/RPDO loop in its own thread).
Also publishes the drives' analog inputs as pot_raw/<channel> (V) and /diagnostics per
drive; services drives/{enable,disable,clear_faults,quick_stop} (std_srvs/Trigger).
Stale commands hold the motors; bad targets are rejected naming joint and value; on
shutdown the drives are quick-stopped and disabled before the bus closes.
"""

from __future__ import annotations

import time

import can
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from vsa_ros.epos4 import Epos4Bus, Epos4Error
from vsa_ros.epos4.cia402 import State
from vsa_ros.nodes._convert import joint_positions, make_joint_state, MalformedMessage
from vsa_ros.nodes._ros import (
    declare_parameters,
    diagnostic_array,
    main_for,
    publisher,
    subscription,
)
from vsa_ros.params import ANALOG_WIRING, build_drive_configs, EPOS4_DRIVER_PARAMS

MOTORS = ('motor_upper', 'motor_lower')


class Epos4DriverNode(Node):
    def __init__(self, **kwargs) -> None:
        super().__init__('epos4_driver', **kwargs)
        v = declare_parameters(self, EPOS4_DRIVER_PARAMS)
        configs = build_drive_configs(v)
        try:
            self._bus = can.Bus(interface=v['can.interface'], channel=v['can.channel'],
                                bitrate=int(v['can.bitrate']))
        except (can.CanError, OSError, ValueError, ImportError) as exc:
            raise FileNotFoundError(f'can.interface={v["can.interface"]!r} '
                                    f'can.channel={v["can.channel"]!r}: cannot open ({exc})'
                                    ) from exc
        self.drives = Epos4Bus(self._bus, configs, cycle_hz=float(v['cycle_hz']),
                               master_id=int(v['master_node_id']),
                               master_heartbeat_ms=int(v['master_heartbeat_ms']))
        try:
            positions = self.drives.start()
            if v['enable_on_start']:
                for drive in self.drives.drives.values():
                    drive.enable()
        except Epos4Error as exc:
            self.shutdown()
            raise FileNotFoundError(f'drives did not come up: {exc}') from exc
        self.get_logger().info(f'drives up at {positions} rad; '
                               f'{"enabled" if v["enable_on_start"] else "disabled"}')
        self._timeout_s = float(v['command_timeout_s'])
        self._auto_reset = bool(v['auto_reset_faults'])
        self._last_command = time.monotonic()
        self._stale = False
        self._reported: dict[str, str] = {}
        self._analog = {ch: tuple(str(v[f'analog.{ch}']).split(':')) for ch in ANALOG_WIRING
                        if v[f'analog.{ch}']}
        self._states = publisher(self, JointState, 'motor_states')
        self._pots = {ch: publisher(self, Float64, f'pot_raw/{ch}') for ch in self._analog}
        self._diagnostics = publisher(self, DiagnosticArray, '/diagnostics')
        subscription(self, JointState, 'motor_commands', self._on_commands)
        for name, action in (('enable', self._enable), ('disable', self._disable),
                             ('clear_faults', self._clear_faults),
                             ('quick_stop', self._quick_stop)):
            self.create_service(Trigger, f'drives/{name}',
                                lambda req, res, a=action, n=name: self._service(n, a, res))
        self.create_timer(1.0 / float(v['publish_rate_hz']), self._on_timer)
        self.create_timer(1.0, self._publish_diagnostics)

    def _on_commands(self, msg: JointState) -> None:
        try:
            targets = joint_positions(msg, MOTORS)
        except MalformedMessage as exc:
            self.get_logger().warning(f'motor_commands rejected: {exc}; targets kept')
            return
        for joint, target in targets.items():
            try:
                self.drives.drives[joint].set_target(target)
            except ValueError as exc:
                self.get_logger().warning(f'motor_commands rejected: {exc}; target kept')
                return
        self._last_command = time.monotonic()
        if self._stale:
            self._stale = False
            self.get_logger().info('motor_commands fresh again')

    def _on_timer(self) -> None:
        now = time.monotonic()
        if self._stale and now - self._last_command <= self._timeout_s:
            self._reported.pop('watchdog', None)
        if not self._stale and now - self._last_command > self._timeout_s:
            self._stale = True
            for drive in self.drives.drives.values():
                drive.hold()
            self._report('watchdog', f'motor_commands older than {self._timeout_s} s: '
                         'motors held where they are')
        while self.drives.errors:
            exc = self.drives.errors.pop(0)
            for drive in self.drives.drives.values():
                drive.hold()
            self._report(f'node{exc.node_id}', f'{exc}: motors held')
        statuses = [self.drives.drives[m].status(now) for m in MOTORS]
        for s in statuses:
            if s.state is State.FAULT:
                self._report(s.joint, f'{s.joint} (node {s.node_id}) in fault: {s.last_emcy}')
                if self._auto_reset:
                    self._service('clear_faults', self._clear_faults, Trigger.Response())
        self._states.publish(make_joint_state(
            self.get_clock().now().to_msg(), MOTORS, [s.position_rad for s in statuses],
            [s.velocity_rad_s for s in statuses]))
        by_joint = {s.joint: s for s in statuses}
        for ch, (motor, channel) in self._analog.items():
            self._pots[ch].publish(Float64(data=by_joint[motor].analog_v[int(channel) - 1]))

    def _report(self, key: str, message: str) -> None:
        if self._reported.get(key) != message:
            self._reported[key] = message
            self.get_logger().error(message)
            self._publish_diagnostics()

    def _service(self, name: str, action, response: Trigger.Response) -> Trigger.Response:
        try:
            action()
            response.success, response.message = True, f'{name}: done'
            self._reported.clear()
        except Epos4Error as exc:
            response.success, response.message = False, f'{name}: {exc}'
            self.get_logger().error(response.message)
        return response

    def _enable(self) -> None:
        for drive in self.drives.drives.values():
            drive.enable()

    def _disable(self) -> None:
        for drive in self.drives.drives.values():
            drive.disable()

    def _quick_stop(self) -> None:
        for drive in self.drives.drives.values():
            drive.quick_stop()

    def _clear_faults(self) -> None:
        for drive in self.drives.drives.values():
            if drive.state is State.FAULT or drive.heartbeat_lost:
                drive.clear_fault()
                drive.enable()

    def _publish_diagnostics(self) -> None:
        ns = self.get_namespace().rstrip('/')
        others = [m for k, m in self._reported.items() if k not in MOTORS]
        items = [(f'{ns}/epos4_driver', 2 if others else 0, others[-1] if others else 'ok',
                  {'commands_stale': self._stale, 'cycle_hz': self.drives.cycle_hz})]
        for joint in MOTORS:
            s = self.drives.drives[joint].status()
            bad = s.state in (State.FAULT, None) or not s.alive
            message = self._reported.get(joint) or (s.state.value if s.state else 'no status')
            if not s.alive:
                message = f'heartbeat lost ({s.heartbeat_age_s:.2f} s)'
            items.append((f'{ns}/epos4_driver/{joint}', 2 if bad else (1 if self._stale else 0),
                          message, {'node_id': s.node_id, 'state': s.state.value if s.state
                                    else 'unknown', 'position_rad': s.position_rad,
                                    'error_code': f'0x{s.error_code:04X}',
                                    'last_emcy': s.last_emcy,
                                    'heartbeat_age_s': f'{s.heartbeat_age_s:.3f}',
                                    'commands_stale': self._stale}))
        self._diagnostics.publish(diagnostic_array(self, items))

    def shutdown(self) -> None:
        """Safe state: quick stop, disable, stop the cycle, close the bus."""
        try:
            self.drives.close()
        finally:
            self._bus.shutdown()


def main() -> None:
    main_for(Epos4DriverNode)


if __name__ == '__main__':
    main()
