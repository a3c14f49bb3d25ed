"""epos4_driver: Maxon EPOS4 drives on one or more CAN buses <-> motor_commands / motor_states.

Thin over `vsa_ros.epos4` (CANopen, CiA 402, one SYNC/RPDO cycle thread per bus). The bus
plan (`buses`, `bus.<name>.*`) is checked against the CAN bit budget before any bus opens.
Also publishes the drives' analog inputs as pot_raw/<channel> (V; to subscribers, and to
`vsa-bringup`'s pots node in process) and /diagnostics per drive; services
drives/{enable,disable,clear_faults,quick_stop} (std_srvs/Trigger).
Stale commands hold the motors; bad targets are rejected naming drive and value; a stall
or a jammed cable (from the motor current, `epos4.motor_load`) holds that motor and ignores
its commands until drives/clear_faults; motor_states effort is the torque each cable puts
on its motor pulley [N·m] as the motor current implies it (tension and band in
/diagnostics); a drive
found in fault at start is reported (a communication fault, left by an absent master, is
reset within the recovery policy); on shutdown the drives go to their safe state in the
order a drive accepts (Epos4Bus.close) before the buses close.
"""

from __future__ import annotations

from collections.abc import Callable
import math
import time

import can
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from vsa_ros.epos4 import Epos4Error, Epos4Network
from vsa_ros.epos4.cia402 import State
from vsa_ros.epos4.cycle import RealtimeRefused
from vsa_ros.epos4.drive import SLOW_TPDO_EVERY
from vsa_ros.epos4.errors import COMMUNICATION_FAULTS
from vsa_ros.epos4.motor_load import LoadWatch
from vsa_ros.epos4.params import (
    analog_wiring,
    build_bus_configs,
    check_bus_plan,
    declare_epos4_driver,
    realtime_settings,
)
from vsa_ros.nodes._convert import (
    joint_positions,
    joint_velocities,
    make_joint_state,
    MalformedMessage,
)
from vsa_ros.nodes._pot_outlet import PotOutlet
from vsa_ros.nodes._ros import (
    declare_parameters,
    diagnostic_array,
    publisher,
    subscription,
)
from vsa_ros.sensing.feed import VoltsFeed

#: The shortest age after which an analog reading counts as stale [s].
ANALOG_MIN_AGE_S = 0.05


class Epos4DriverNode(Node):
    def __init__(self, node_name: str = 'epos4_driver', volts_feed: VoltsFeed | None = None,
                 **kwargs) -> None:
        """`volts_feed` (not a ROS parameter: `vsa-bringup`): the pot front end in this
        process, handed the analog inputs (pot_raw/<channel> then goes only to
        subscribers)."""
        super().__init__(node_name, **kwargs)
        v = declare_epos4_driver(lambda specs: declare_parameters(self, specs))
        configs = build_bus_configs(v)
        loads = check_bus_plan(configs, v)
        realtime = realtime_settings(v)
        self._buses: list[can.BusABC] = []
        try:
            for c in configs:
                self._buses.append(self._open(c))
            self.network = Epos4Network(zip(self._buses, configs, strict=True),
                                        master_id=int(v['master_node_id']),
                                        load_limit_pct=float(v['bus_load_limit_pct']),
                                        realtime=realtime)
            positions = self.network.start()
        except FileNotFoundError:
            self._close_buses()
            raise
        except RealtimeRefused as exc:
            self._close_buses()
            raise FileNotFoundError(str(exc)) from exc
        except Epos4Error as exc:
            self._close_buses()
            raise FileNotFoundError(f'drives did not come up: {exc}') from exc
        try:
            self._set_up(v, configs, loads, positions, volts_feed)
        except BaseException:
            self.shutdown()            # the drives are up: back to their safe state first
            raise

    def _set_up(self, v, configs, loads, positions, volts_feed) -> None:
        self.drives = self.network.drives
        self._motors = tuple(self.drives)
        self._auto_reset = bool(v['auto_reset_faults'])
        self._reported: dict[str, str] = {}
        self._recover_found_faults()
        self._watches = {name: LoadWatch(name, d.current_limit_a, d.config.jam_tension_n)
                         for name, d in self.drives.items()}
        self._latched: set[str] = set()           # held for a stall / jam until cleared
        unknown = [n for n, d in self.drives.items() if not d.load.known]
        if unknown:
            self.get_logger().warning(
                f'{unknown}: torque constant (0x3001:05) 0, the motor data are not set (EPOS '
                'Studio): motor_states effort NaN, no stall or jam watch')
        if v['enable_on_start']:
            for name, drive in self.drives.items():
                if not drive.found_faulted:
                    self._try(f'enable {name}', drive.enable)
        self.get_logger().info(
            f'{len(self.drives)} drives up on {len(configs)} bus(es) '
            f'({", ".join(f"{c.name} {c.cycle_hz:g} Hz {loads[c.name]:.0f} %" for c in configs)})'
            f' at {positions} rad; {"enabled" if v["enable_on_start"] else "disabled"}')
        self._timeout_s = float(v['command_timeout_s'])
        now = time.monotonic()
        self._last_command = dict.fromkeys(self._motors, now)
        self._stale: set[str] = set()
        self._ignore_others = bool(v['ignore_other_motors'])
        self._analog = analog_wiring(v)
        # A pot reading older than three TPDO2 periods is not republished as if new: its
        # pot front end then sees the silence (and says so) instead of a frozen value.
        self._analog_max_age_s = {
            d.joint: max(ANALOG_MIN_AGE_S, 3 * SLOW_TPDO_EVERY / c.cycle_hz)
            for c in configs for d in c.drives}
        self._states = publisher(self, JointState, 'motor_states')
        self._pots = PotOutlet(self, list(self._analog), volts_feed)
        self._diagnostics = publisher(self, DiagnosticArray, '/diagnostics')
        subscription(self, JointState, 'motor_commands', self._on_commands)
        for name, action in (('enable', self._each('enable')),
                             ('disable', self._each('disable')),
                             ('clear_faults', self._clear_faults),
                             ('quick_stop', self._each('quick_stop'))):
            self.create_service(Trigger, f'drives/{name}',
                                lambda req, res, a=action, n=name: self._service(n, a, res))
        self.create_timer(1.0 / float(v['publish_rate_hz']), self._on_timer)
        self.create_timer(1.0, self._publish_diagnostics)

    @staticmethod
    def _open(config) -> can.BusABC:
        try:
            return can.Bus(interface=config.interface, channel=config.channel,
                           bitrate=config.bitrate)
        except (can.CanError, OSError, ValueError, ImportError) as exc:
            raise FileNotFoundError(
                f'bus.{config.name}.interface={config.interface!r} '
                f'bus.{config.name}.channel={config.channel!r}: cannot open ({exc})') from exc

    def _recover_found_faults(self) -> None:
        """Drives in Fault at start: named; a communication fault (the master was away: a
        power cut, a crash) is reset within the policy, others only with auto_reset_faults
        or on request (drives/clear_faults)."""
        for name, drive in self.drives.items():
            if not drive.found_faulted:
                continue
            s = drive.status()
            self._report(name, f'{name} (node {s.node_id}) in fault at start: {s.last_emcy}')
            if s.error_code in COMMUNICATION_FAULTS or self._auto_reset:
                if self._try(f'reset {name}', drive.clear_fault):
                    self._reported.pop(name, None)
                    self.get_logger().info(f'{name} (node {s.node_id}): fault 0x'
                                           f'{s.error_code:04X} reset at start')

    def _try(self, what: str, action) -> bool:
        try:
            action()
            return True
        except Epos4Error as exc:
            self._report(what.split()[-1], f'{what}: {exc}')
            return False

    def _on_commands(self, msg: JointState) -> None:
        try:
            names = list(msg.name)
            unknown = [n for n in names if n not in self.drives]
            if unknown and not self._ignore_others:
                raise MalformedMessage('name', names, f'{unknown}: not a drive of '
                                       f'this driver ({list(self._motors)})')
            mine = [n for n in names if n in self.drives]
            if not mine:
                return
            targets = joint_positions(msg, mine)
            velocities = joint_velocities(msg, mine) or {}
            for name, target in targets.items():     # all checked before any is applied
                self.drives[name].check_target(target)
        except ValueError as exc:
            self.get_logger().warning(f'motor_commands rejected: {exc}; targets kept')
            return
        now = time.monotonic()
        for name, target in targets.items():
            self._last_command[name] = now
            if name not in self._latched:
                self.drives[name].set_target(target, velocities.get(name))
        fresh = self._stale & targets.keys()
        if fresh:
            self._stale -= fresh
            self.get_logger().info(f'motor_commands fresh again for {sorted(fresh)}')

    def _on_timer(self) -> None:
        now = time.monotonic()
        if not self._stale:
            self._reported.pop('watchdog', None)
        newly = {n for n, t in self._last_command.items() if now - t > self._timeout_s} - \
            self._stale
        if newly:
            self._stale |= newly
            for name in newly:
                self.drives[name].hold()
            self._report('watchdog', f'motor_commands older than {self._timeout_s} s for '
                         f'{sorted(self._stale)}: held where they are')
        for exc in self.network.pop_errors():
            for drive in self.drives.values():
                drive.hold()
            self._report(f'node{exc.node_id}', f'{exc}: motors held')
        statuses = [self.drives[m].status(now) for m in self._motors]
        for s in statuses:
            self._watch_load(s, now)
            if s.state is State.FAULT:
                self._report(s.joint, f'{s.joint} (node {s.node_id}) in fault: {s.last_emcy}')
                if self._auto_reset:
                    self._service('clear_faults', self._clear_faults, Trigger.Response())
        self._states.publish(make_joint_state(
            self.get_clock().now().to_msg(), self._motors, [s.position_rad for s in statuses],
            [s.velocity_rad_s for s in statuses],
            [self.drives[s.joint].load.pulley_torque_nm(s.current_a) for s in statuses]))
        by_joint = {s.joint: s for s in statuses}
        volts = {}
        for ch, (motor, channel) in self._analog.items():
            status = by_joint[motor]
            if status.analog_age_s <= self._analog_max_age_s[motor]:   # none before the first
                volts[ch] = status.analog_v[channel - 1]
        self._pots.put(volts)

    def _watch_load(self, s, now: float) -> None:
        """A stall or a jammed cable (`LoadWatch`): hold the motor and name it."""
        if s.state is not State.OPERATION_ENABLED or math.isnan(s.current_a):
            return
        problem = self._watches[s.joint].update(now, s.current_a, s.tension_n, s.lag_rad)
        if problem:
            self.drives[s.joint].hold()
            self._latched.add(s.joint)
            self._report(s.joint, problem + ' (its commands ignored until drives/clear_faults)')

    def _report(self, key: str, message: str) -> None:
        if self._reported.get(key) != message:
            self._reported[key] = message
            self.get_logger().error(message)
            if hasattr(self, '_diagnostics'):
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

    def _each(self, method: str) -> Callable[[], None]:
        """A service's action: `method` of every drive, in plan order."""
        def action() -> None:
            for drive in self.drives.values():
                getattr(drive, method)()
        return action

    def _clear_faults(self) -> None:
        self._latched.clear()
        for drive in self.drives.values():
            # (None: a boot cut short, e.g. by a bus that went away again, is tried again)
            if drive.state in (State.FAULT, None) or drive.heartbeat_lost:
                drive.clear_fault()
                drive.enable()

    def _publish_diagnostics(self) -> None:
        ns = self.get_namespace().rstrip('/')
        others = [m for k, m in self._reported.items() if k not in self.drives]
        items = [(f'{ns}/epos4_driver', 2 if others else 0, others[-1] if others else 'ok',
                  {'commands_stale': sorted(self._stale),
                   **{f'{b}.cycle_hz': bus.cycle_hz for b, bus in self.network.buses.items()},
                   **{f'{b}.load_pct': f'{load:.1f}'
                      for b, load in self.network.loads_pct.items()}})]
        for joint in self._motors:
            drive = self.drives[joint]
            s = drive.status()
            low, high = drive.load.band_n(s.current_a)
            bad = s.state in (State.FAULT, None) or not s.alive or joint in self._latched
            message = self._reported.get(joint) or (s.state.value if s.state else 'no status')
            if not s.alive:
                message = f'heartbeat lost ({s.heartbeat_age_s:.2f} s)'
            stale = joint in self._stale
            items.append((f'{ns}/epos4_driver/{joint}', 2 if bad else (1 if stale else 0),
                          message, {'node_id': s.node_id, 'state': s.state.value if s.state
                                    else 'unknown', 'position_rad': s.position_rad,
                                    'error_code': f'0x{s.error_code:04X}',
                                    'last_emcy': s.last_emcy,
                                    'heartbeat_age_s': f'{s.heartbeat_age_s:.3f}',
                                    'current_a': f'{s.current_a:.3f}',
                                    'tension_n': f'{s.tension_n:.2f}',
                                    'tension_band_n': f'{low:.2f} ... {high:.2f}',
                                    'commands_stale': stale}))
        self._diagnostics.publish(diagnostic_array(self, items))

    def _close_buses(self) -> None:
        for bus in self._buses:
            bus.shutdown()
        self._buses = []

    def shutdown(self) -> None:
        """Safe state on every bus (Epos4Bus.close), then close the buses."""
        try:
            self.network.close()
        finally:
            self._close_buses()
