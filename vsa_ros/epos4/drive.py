"""Epos4Drive (one axis) and Epos4Bus (all axes on one bus, the cyclic SYNC/RPDO loop).

The PDO set written at boot (in Pre-operational) is `pdo.LAYOUT`: RPDO1 (controlword,
target) every cycle, TPDO1 (statusword, position) every SYNC, TPDO2 (velocity, analog
inputs) and TPDO3 (current) every `slow_tpdo_every` SYNCs.
Positions are rad at the gearhead output; the zero offset is applied here (the drive's own
position is never modified). The first target is the measured position: no jerk.

Wire rules kept (CiA 301 / 402; test/epos4/wire_audit.py checks them on a trace):
- process data (RPDO1) goes to a node only after it was started (NMT) following its last
  boot-up, and once its TPDO1 shows it Operational; a heartbeat reporting any other NMT
  state stops the RPDOs until the node is booted and started again (`drive_link`);
- a PPM set-point (bit 4) is raised only while the statusword shows Operation enabled, held
  until the drive acknowledges it (bit 12), then dropped (`setpoints`);
- shutdown: quick stop, disable, stop the cycle, switch off each drive's watch of the
  master heartbeat (0x1016), NMT pre-operational, and only then stop the master heartbeat.
"""

from __future__ import annotations

from collections.abc import Sequence
import dataclasses
import math
import statistics
import struct
import time

import can

from vsa_ros.epos4 import frames as f
from vsa_ros.epos4.cia402 import Cw, decode_state, next_controlword, State
from vsa_ros.epos4.cycle import Cycler
from vsa_ros.epos4.dictionary import drive_dictionary, type_range
from vsa_ros.epos4.drive_boot import DriveBoot, MODES
from vsa_ros.epos4.drive_link import DriveLink
from vsa_ros.epos4.errors import (
    COMMUNICATION_FAULTS,
    CommunicationTimeout,
    DriveFault,
    Epos4Error,
    HeartbeatLost,
)
from vsa_ros.epos4.link import FrameReceiver
from vsa_ros.epos4.master import CanopenMaster
from vsa_ros.epos4.motor_load import MotorLoad
from vsa_ros.epos4.objects import (
    OBJECTS,
)
from vsa_ros.epos4.pdo import RPDO1
from vsa_ros.epos4.setpoints import CspSetpoints, PpmSetpoints
from vsa_ros.epos4.units import AxisUnits

__all__ = ['DriveConfig', 'DriveStatus', 'Epos4Drive', 'Epos4Bus']

OD = OBJECTS
#: The SYNC: a frame without data.
_NO_DATA = struct.Struct('<')
#: Heartbeat timeouts are checked every this many cycles, not every cycle.
HEARTBEAT_CHECK_EVERY = 10


@dataclasses.dataclass(frozen=True)
class DriveConfig:
    """One drive (see config/hardware.yaml for units and defaults)."""

    node_id: int
    joint: str
    mode: str = 'csp'
    encoder_pulses: int = 512
    gear_ratio: float = 150.0
    zero_offset_inc: int = 0
    min_rad: float = -0.5
    max_rad: float = 8.0
    profile_velocity_rad_s: float = 3.0
    profile_acceleration_rad_s2: float = 30.0
    quick_stop_deceleration_rad_s2: float = 60.0
    following_error_window_rad: float = 0.05
    heartbeat_ms: int = 50
    master_heartbeat_timeout_ms: int = 300
    pulley_radius_m: float = 0.011972
    gear_efficiency: float = 0.7
    jam_tension_n: float = 65.0

    def __post_init__(self) -> None:
        if not 1 <= self.node_id <= 127:
            raise ValueError(f'{self.joint}.node_id={self.node_id}: must be 1-127')
        if self.mode not in MODES:
            raise ValueError(f'{self.joint}.mode={self.mode!r}: must be one of {sorted(MODES)}')
        if not self.min_rad < self.max_rad:
            raise ValueError(f'{self.joint}.max_rad={self.max_rad}: must be above min_rad')
        if not 0 < self.gear_efficiency <= 1:
            raise ValueError(f'{self.joint}.gear_efficiency={self.gear_efficiency}: must be in '
                             '(0, 1]')
        if not self.pulley_radius_m > 0:
            raise ValueError(f'{self.joint}.pulley_radius_m={self.pulley_radius_m}: must be '
                             'above 0')
        self._check_drive_ranges()

    def drive_settings(self) -> list[tuple[str, str, int, float, str]]:
        """What boot writes from this config, in the drive's units: (parameter, object,
        value, SI per drive unit, SI unit) each."""
        u = self.units
        per_rpm, per_inc = u.rad_s_from_rpm(1), 1 / u.inc_per_rad
        return [
            ('profile_velocity_rad_s', 'profile_velocity',
             u.rpm_from_rad_s(self.profile_velocity_rad_s), per_rpm, 'rad/s'),
            ('profile_acceleration_rad_s2', 'profile_acceleration',
             u.rpm_from_rad_s(self.profile_acceleration_rad_s2), per_rpm, 'rad/s^2'),
            ('profile_acceleration_rad_s2', 'profile_deceleration',
             u.rpm_from_rad_s(self.profile_acceleration_rad_s2), per_rpm, 'rad/s^2'),
            ('quick_stop_deceleration_rad_s2', 'quick_stop_deceleration',
             u.rpm_from_rad_s(self.quick_stop_deceleration_rad_s2), per_rpm, 'rad/s^2'),
            ('min_rad', 'software_limit_min', u.to_inc(self.min_rad), per_inc, 'rad'),
            ('max_rad', 'software_limit_max', u.to_inc(self.max_rad), per_inc, 'rad'),
            ('following_error_window_rad', 'following_error_window',
             max(1, round(self.following_error_window_rad * u.inc_per_rad)), per_inc, 'rad')]

    def _check_drive_ranges(self) -> None:
        """Every value boot writes within what the drive takes (its dictionary's limits,
        else its type's), said in the parameter's own unit."""
        entries = drive_dictionary()
        for param, obj, value, scale, unit in self.drive_settings():
            o = OBJECTS[obj]
            entry = entries[(o.index, o.subindex)]
            low, high = type_range(entry)
            if not low <= value <= high:
                raise ValueError(
                    f'{self.joint}.{param}={getattr(self, param)}: {value} {o.unit} at the '
                    f'drive (0x{o.index:04X} {entry.name}), beyond its {low} ... {high}: at '
                    f'most {high * scale:.4g} {unit} with gear_ratio {self.gear_ratio:g} and '
                    f'{self.encoder_pulses} encoder lines')

    @property
    def units(self) -> AxisUnits:
        return AxisUnits(self.encoder_pulses, self.gear_ratio, self.zero_offset_inc)


@dataclasses.dataclass(frozen=True)
class DriveStatus:
    joint: str
    node_id: int
    state: State | None
    position_rad: float
    velocity_rad_s: float
    analog_v: tuple[float, float]        # [V]; NaN until the drive has sent them
    analog_age_s: float                  # since the last TPDO2 (inf: none yet)
    current_a: float                     # motor current [A]; NaN until the first TPDO3
    tension_n: float                     # the cable tension it implies (NaN: no k_t)
    lag_rad: float                       # demand - position [rad] (0 before a demand)
    error_code: int
    last_emcy: str
    heartbeat_age_s: float
    alive: bool


#: TPDO2 (velocity, analog inputs) comes every this many SYNCs.
SLOW_TPDO_EVERY = 10


class Epos4Drive:
    """One EPOS4 axis. Call `boot` once, then run it inside an `Epos4Bus` cycle.

    Made of three parts, each with its own lock: `link` (what the drive last said: its
    state cache and the process-data gate, written by the receive thread), the boot
    configurator (`drive_boot.DriveBoot`, SDO) and the setpoint generator of its mode
    (`setpoints`: CSP slew or PPM handshake, which the cycle reads).
    """

    STATE_TIMEOUT_S = 0.5
    HEARTBEAT_TIMEOUT_FACTOR = 3.0
    MAX_FAULT_RESETS = 3          # per FAULT_RESET_WINDOW_S, then stay faulted
    FAULT_RESET_WINDOW_S = 60.0

    def __init__(self, master: CanopenMaster, config: DriveConfig, *,
                 slow_tpdo_every: int = SLOW_TPDO_EVERY, cycle_hz: float = 500.0) -> None:
        self.master, self.config, self.units = master, config, config.units
        self.link = DriveLink(master, config.node_id)
        self._boot = DriveBoot(master, config, self.link, cycle_hz=cycle_hz,
                               slow_tpdo_every=slow_tpdo_every)
        self.setpoints = CspSetpoints(config.profile_velocity_rad_s * self.units.inc_per_rad) \
            if config.mode == 'csp' else PpmSetpoints()
        self.load = MotorLoad(0.0, config.gear_ratio, config.gear_efficiency,
                              config.pulley_radius_m)      # k_t read at boot
        self.current_limit_a = 0.0                          # 0x3001:02, read at boot
        self.controlword = Cw.DISABLE_VOLTAGE
        self._reset_times: list[float] = []

    # -- state (the link's) -------------------------------------------------------------
    @property
    def state(self) -> State | None:
        return self.link.state

    @property
    def error_code(self) -> int:
        return self.link.error_code

    @property
    def last_emcy(self) -> str:
        return self.link.last_emcy

    @property
    def heartbeat_lost(self) -> bool:
        return self.link.heartbeat_lost

    def status(self, now: float | None = None) -> DriveStatus:
        now = time.monotonic() if now is None else now
        demand = self.setpoints.demand_inc
        k, u = self.link, self.units
        with k.lock:
            pos = math.nan if k.position_inc is None else u.to_rad(k.position_inc)
            age = math.inf if k.last_heartbeat is None else now - k.last_heartbeat
            state = None if k.statusword is None else decode_state(k.statusword)
            current = math.nan if k.current_ma is None else k.current_ma / 1000.0
            lag = 0.0 if demand is None or k.position_inc is None else \
                (demand - k.position_inc) / u.inc_per_rad
            return DriveStatus(
                self.config.joint, self.config.node_id, state, pos,
                u.rad_s_from_rpm(k.velocity_rpm),
                (math.nan, math.nan) if k.analog_mv is None else
                (k.analog_mv[0] / 1000.0, k.analog_mv[1] / 1000.0),
                math.inf if k.analog_time is None else now - k.analog_time,
                current, self.load.tension_n(current), lag, k.error_code, k.last_emcy,
                age, not k.heartbeat_lost)

    def check_heartbeat(self, now: float) -> None:
        """Raises HeartbeatLost once when the drive's heartbeat has stopped."""
        limit = self.HEARTBEAT_TIMEOUT_FACTOR * self.config.heartbeat_ms / 1000.0
        age = self.link.heartbeat_silence_s(now, limit)
        if age is not None:
            raise HeartbeatLost(self.config.node_id, f'no heartbeat for {age:.2f} s (limit '
                                                     f'{limit:.2f} s)')

    # -- boot (the configurator's) --------------------------------------------------------
    def boot(self) -> None:
        """Reset communication, check identity and modes, configure, start, hold position.

        Raises:
            CommunicationTimeout: no boot-up or SDO answer.
            SdoAbort: the drive refused a setting (names object and abort code).
            Epos4Error: not a CiA 402 drive, mode unsupported, encoder mismatch.
        """
        result = self._boot.run()
        self.load = dataclasses.replace(
            self.load, torque_constant_nm_per_a=result.torque_constant_nm_per_a)
        self.current_limit_a = result.current_limit_a
        self.controlword = Cw.DISABLE_VOLTAGE
        self.link.mark_started()
        self.master.nmt(f.NMT_START, self.config.node_id)

    @property
    def found_faulted(self) -> bool:
        """In Fault now (read at boot, or an EMCY since)."""
        return self.state in (State.FAULT, State.FAULT_REACTION_ACTIVE)

    def release_master_watch(self) -> None:
        """See `DriveBoot.release_master_watch`."""
        self._boot.release_master_watch()

    def wait_first_position(self, timeout_s: float = 1.0) -> float:
        """After start: block until TPDO1 arrives (SYNC must be running); hold there."""
        if not self.link.first_position.wait(timeout_s):
            raise CommunicationTimeout(self.config.node_id, 'no TPDO1 after start (SYNC?)')
        position = self.link.position_inc
        self.setpoints.start_at(position)
        return self.units.to_rad(position)

    # -- commands (the setpoint generator's) -----------------------------------------------
    def check_target(self, angle_rad: float) -> None:
        """Raises ValueError when `angle_rad` is not finite or outside min_rad ... max_rad
        (names joint and value)."""
        c = self.config
        if not math.isfinite(angle_rad):
            raise ValueError(f'{c.joint} target {angle_rad!r}: not a finite number')
        if not c.min_rad <= angle_rad <= c.max_rad:
            raise ValueError(f'{c.joint} target {angle_rad:.4f} rad outside {c.min_rad} ... '
                             f'{c.max_rad} rad')

    def set_target(self, angle_rad: float, velocity_rad_s: float | None = None) -> None:
        """New position target [rad at the output]; in CSP, with the velocity the stream
        moves at [rad/s], the cycle's demand follows target + velocity · age between
        commands (for at most MAX_EXTRAPOLATION_S) instead of stepping at each command.

        Raises:
            ValueError: see `check_target`; a velocity that is not finite.
        """
        self.check_target(angle_rad)
        if velocity_rad_s is not None and not math.isfinite(velocity_rad_s):
            raise ValueError(f'{self.config.joint} velocity {velocity_rad_s!r}: not a finite '
                             'number')
        self.setpoints.set_target(
            self.units.to_inc(angle_rad),
            0.0 if velocity_rad_s is None else velocity_rad_s * self.units.inc_per_rad,
            time.monotonic())

    def hold(self) -> None:
        """Make the measured position the target (stop where it is)."""
        position = self.link.position_inc
        if position is not None:
            self.setpoints.hold(position)

    def _wait_state(self, wanted: set[State], timeout_s: float, *,
                    fault_is_error: bool = True) -> State:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            state = self.state
            if state in wanted:
                return state
            if state is State.FAULT and fault_is_error:
                raise DriveFault(self.config.node_id, self.error_code, self.last_emcy)
            time.sleep(0.002)
        raise CommunicationTimeout(self.config.node_id, f'state {self.state} did not reach '
                                   f'{sorted(s.value for s in wanted)} in {timeout_s} s')

    def enable(self) -> None:
        """Walk the CiA 402 machine to OPERATION ENABLED (never out of FAULT).

        Raises:
            DriveFault: the drive is in Fault (reset it first: `clear_fault`).
            CommunicationTimeout: a transition did not happen in time.
        """
        for _ in range(4):
            state = self._wait_state(set(State) - {State.NOT_READY_TO_SWITCH_ON,
                                                   State.FAULT_REACTION_ACTIVE, State.FAULT},
                                     self.STATE_TIMEOUT_S)
            if state is State.OPERATION_ENABLED:
                return
            self.hold()
            self.controlword = next_controlword(state)
            after = {State.SWITCH_ON_DISABLED: State.READY_TO_SWITCH_ON,
                     State.READY_TO_SWITCH_ON: State.SWITCHED_ON,
                     State.SWITCHED_ON: State.OPERATION_ENABLED,
                     State.QUICK_STOP_ACTIVE: State.SWITCH_ON_DISABLED}[state]
            self._wait_state({after}, self.STATE_TIMEOUT_S)
        raise CommunicationTimeout(self.config.node_id, 'did not reach operation enabled')

    def disable(self) -> None:
        self.controlword = Cw.DISABLE_VOLTAGE

    def quick_stop(self) -> None:
        self.controlword = Cw.QUICK_STOP

    def clear_fault(self) -> None:
        """Fault reset, bounded: communication faults, a lost heartbeat and a drive of unknown
        state first re-boot the node.

        Raises:
            DriveFault: too many resets recently, or the fault persists after the reset.
        """
        now, n = time.monotonic(), self.config.node_id
        self._reset_times = [t for t in self._reset_times if now - t < self.FAULT_RESET_WINDOW_S]
        if len(self._reset_times) >= self.MAX_FAULT_RESETS:
            raise DriveFault(n, self.error_code, f'{self.MAX_FAULT_RESETS} resets within '
                             f'{self.FAULT_RESET_WINDOW_S:.0f} s: staying faulted, check the '
                             'drive')
        self._reset_times.append(now)
        if self.error_code in COMMUNICATION_FAULTS or self.heartbeat_lost or self.state is None:
            self.boot()                     # (None: never booted, or a boot cut short)
            self.wait_first_position()
        self.controlword = Cw.DISABLE_VOLTAGE
        time.sleep(0.02)
        self.controlword = Cw.FAULT_RESET
        try:
            self._wait_state({State.SWITCH_ON_DISABLED}, self.STATE_TIMEOUT_S,
                             fault_is_error=False)
        except CommunicationTimeout as exc:
            raise DriveFault(n, self.error_code, 'still faulted after a reset: the cause '
                             'persists') from exc
        finally:
            self.controlword = Cw.DISABLE_VOLTAGE
        self.link.clear_error()

    # -- cyclic ----------------------------------------------------------------------------
    def rpdo(self, dt_s: float, now: float) -> tuple[int, int] | None:
        """The RPDO1 values of the cycle at `now` [monotonic s], (controlword, target
        [inc]) (None before the first position is known, and while the node is not started
        and Operational: no process data then)."""
        setpoints, link = self.setpoints, self.link
        if setpoints.target_inc is None or not link.process_data:
            return None
        return setpoints.next(self.controlword, link.statusword, dt_s, now)


class Epos4Bus:
    """All drives on one bus and the cycle: SYNC, then every drive's RPDO1.

    Heartbeat timeouts are checked every HEARTBEAT_CHECK_EVERY cycles, and not for a while
    after the cycle itself was late by more than STALL_S.

    Args:
        bus: an open python-can bus (the caller shuts it down).
        configs: one per drive.
        cycle_hz: SYNC rate (1 kHz / 500 Hz for CSP; 100 Hz is plenty for PPM).
        master_id: the master's node id (its heartbeat is watched by the drives).
        master_heartbeat_ms: period of the master heartbeat.
        name: the bus's name in errors (its channel by default).
        receiver, cycler: the receive and cycle threads to share with the other buses of
            a network (`Epos4Network`); by default the bus has its own.
    """

    STALL_S = 0.05

    def __init__(self, bus: can.BusABC, configs: Sequence[DriveConfig], *, cycle_hz: float = 500.0,
                 master_id: int = 127, master_heartbeat_ms: int = 100, name: str | None = None,
                 receiver: FrameReceiver | None = None, cycler: Cycler | None = None) -> None:
        ids = [c.node_id for c in configs]
        if len(set(ids)) != len(ids):
            raise ValueError(f'node ids {ids}: must differ')
        self.master = CanopenMaster(bus, master_id, receiver=receiver, name=name)
        self.name = self.master.name
        self.drives = {c.joint: Epos4Drive(self.master, c, cycle_hz=cycle_hz) for c in configs}
        self.cycle_hz, self._period_s = cycle_hz, 1.0 / cycle_hz
        self._master_heartbeat_s = master_heartbeat_ms / 1000.0
        self._own_cycler = cycler is None
        self._cycler = Cycler() if cycler is None else cycler
        self.errors: list[Epos4Error] = []       # heartbeat losses seen by the cycle
        self.cycle_periods_s: list[float] = []
        self.record_timing = False
        self._sync = self.master.prepare(f.COB.SYNC, _NO_DATA)
        self._rpdos = [(d, self.master.prepare(RPDO1.cob + d.config.node_id, RPDO1.packing))
                       for d in self.drives.values()]
        self._drive_list = list(self.drives.values())
        self._last = self._check_after = 0.0
        self._count = 0
        self._last_send_error = ''

    def start(self) -> dict[str, float]:
        """Boot every drive, start heartbeat and cycle; returns the measured positions.

        Raises:
            RealtimeRefused: the cycle thread's real-time settings (of a shared cycler).
        """
        self.master.start_heartbeat(self._master_heartbeat_s)
        for drive in self.drives.values():
            drive.boot()
        self._last = time.monotonic()
        self._cycler.add(self)
        return {joint: d.wait_first_position() for joint, d in self.drives.items()}

    def cycle_once(self, now: float) -> None:
        """One cycle at `now` (the cycler's thread): SYNC, the RPDOs, the heartbeat check."""
        if self.record_timing:
            self.cycle_periods_s.append(now - self._last)
        if now - self._last > self.STALL_S:
            # This process stalled (GIL, GC, a start-up elsewhere): received heartbeats
            # may still be queued. A gap in our own loop is not the drive's silence.
            self._check_after = now + self.STALL_S + (now - self._last)
        self._last = now
        self._count += 1
        period = self._period_s
        try:
            with self.master.process_data_lock:
                self._sync()
                for drive, send in self._rpdos:
                    values = drive.rpdo(period, now)
                    if values is not None:
                        send(*values)
            self._last_send_error = ''
        except CommunicationTimeout as exc:
            if str(exc) != self._last_send_error:      # once per failure, not per cycle
                self._last_send_error = str(exc)
                self.errors.append(exc)
        # (also while sends fail: a bus gone silent is every drive's heartbeat lost)
        if self._count % HEARTBEAT_CHECK_EVERY == 0 and now >= self._check_after:
            for drive in self._drive_list:
                try:
                    drive.check_heartbeat(now)
                except HeartbeatLost as exc:
                    self.errors.append(exc)

    def timing(self) -> tuple[float, float]:
        """(mean cycle rate [Hz], p99 jitter [ms]) of the recorded cycle periods."""
        periods = self.cycle_periods_s[1:]
        if not periods:
            return math.nan, math.nan
        mean = statistics.fmean(periods)
        jitter = sorted(abs(p - 1.0 / self.cycle_hz) for p in periods)
        return 1.0 / mean, jitter[int(0.99 * (len(jitter) - 1))] * 1e3

    def close(self) -> None:
        """Safe state, in the order a drive accepts (module docstring): quick stop, disable,
        stop the cycle, release each drive's master watch, NMT pre-op, master heartbeat."""
        drives = self._drive_list
        for drive in drives:
            drive.quick_stop()
        self._wait_all(drives, {State.QUICK_STOP_ACTIVE, State.SWITCH_ON_DISABLED}, 0.3)
        for drive in drives:
            drive.disable()
        self._wait_all(drives, {State.SWITCH_ON_DISABLED}, 0.2)
        self._cycler.remove(self)
        if self._own_cycler:
            self._cycler.stop()
        for drive in drives:
            try:
                drive.release_master_watch()
            except Epos4Error:
                pass              # gone or silent: it will fault on its own, as it should
        try:
            self.master.nmt(f.NMT_PRE_OPERATIONAL)
        except CommunicationTimeout:
            pass
        self.master.close()

    @staticmethod
    def _wait_all(drives: Sequence[Epos4Drive], states: set[State], timeout_s: float) -> None:
        """Wait until every drive that reports a state is in `states` (or faulted)."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if all(d.state in states | {State.FAULT, None} for d in drives):
                return
            time.sleep(0.002)
