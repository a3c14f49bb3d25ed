"""VirtualEpos4: an EPOS4 on a python-can bus (the ``virtual`` interface in tests and demos).

It answers NMT (with boot-up after a reset), produces its heartbeat (0x1017) and watches
the master's (0x1016), serves expedited SDO for the objects the driver uses (abort
0x06020000 unknown object, 0x06090011 bad subindex, 0x06090030 out of range, 0x06010002
read-only), maps RPDO/TPDO as configured over SDO (PDOs only in Operational, TPDOs every
N-th SYNC), runs the CiA 402 state machine on the controlword, moves in profile position
(trapezoid, set-point handshake) and cyclic synchronous position (per SYNC), checks the
following error, measures a motor current (from the load a plant sets, at the current
limit when stalled), and raises faults on request, with EMCY. Its thread owns all state.

It is strict where a real EPOS4 is (msg_docs/virtual_epos4.md): a new PPM set-point (rising
bit 4) counts only in Operation enabled (otherwise ignored, no acknowledge); PDOs reach it
only in NMT Operational and to an enabled COB-ID (otherwise ignored); a lost master
heartbeat raises EMCY 0x8130, Fault and Pre-operational. What it ignored is counted
(`ignored_setpoints`, `ignored_rpdos`) so tests can see it.

Several emulated drives can share one bus object and one thread (`VirtualEpos4Rack`): 18
drives in one process then cost 18 handlers, not 18 polling threads.
"""

from __future__ import annotations

import dataclasses
import math
import struct
import threading
import time

import can

from vsa_ros.epos4 import frames as f
from vsa_ros.epos4.cia402 import (
    Cw,
    decode_state,
    State,
    STATUSWORD,
    SW_FOLLOWING_ERROR,
    SW_SETPOINT_ACK,
    SW_TARGET_REACHED,
)
from vsa_ros.epos4.dictionary import DictEntry, drive_dictionary
from vsa_ros.epos4.objects import (
    EPOS4_PRODUCT_CODE,
    EPOS4_REVISION,
    MAX_PDO_BITS,
    MAX_PDO_ENTRIES,
    MAXON_VENDOR_ID,
    Mode,
    OBJECTS,
)
from vsa_ros.sim.motors import csp_step, profile_step

__all__ = ['VirtualEpos4', 'VirtualEpos4Rack', 'EPOS4_PRODUCT_CODE', 'MOTOR_DATA']

#: The motor data (0x3001) of an emulated drive, as EPOS Studio would have set them: an
#: example small DC motor (k_t 17.8 mN·m/A, 1 A nominal, 2 A limit).
MOTOR_DATA = {'torque_constant': 17_800, 'nominal_current': 1000, 'output_current_limit': 2000}


@dataclasses.dataclass
class _Entry:
    """An object's value, and what the drive's dictionary says of it."""

    value: int
    spec: DictEntry

    @property
    def fmt(self) -> str:
        return self.spec.fmt

    @property
    def writable(self) -> bool:
        return self.spec.writable

    @property
    def low(self) -> int | None:
        return self.spec.low

    @property
    def high(self) -> int | None:
        return self.spec.high

    @property
    def mappable(self) -> bool:
        return self.spec.pdo_mapping


def _default_od(node_id: int, encoder_pulses: int, supported_modes: int,
                product_code: int) -> dict:
    """Every object the emulator has, with the drive's access, limits, mappability and
    factory default (`vsa_ros.epos4.dictionary`), then this drive's own values."""
    entries = drive_dictionary()
    od = {}
    for o in OBJECTS.values():
        d = entries[(o.index, o.subindex)]
        od[(o.index, o.subindex)] = _Entry(d.default or 0, d)

    def put(name, value):
        o = OBJECTS[name]
        od[(o.index, o.subindex)].value = value
    put('device_type', 0x00020192)
    put('vendor_id', MAXON_VENDOR_ID)
    put('product_code', product_code)
    put('revision_number', EPOS4_REVISION)
    put('serial_number', 0x4A000000 + node_id)
    put('supported_drive_modes', supported_modes)
    put('statusword', STATUSWORD[State.SWITCH_ON_DISABLED])
    put('modes_display', 1)
    put('encoder_pulses', encoder_pulses)
    put('main_sensor_resolution', 4 * encoder_pulses)
    # factory PDO set (simplified): RPDO1 = controlword, TPDO1 = statusword
    put('rpdo1_cob_id', 0x200 + node_id)
    put('rpdo1_transmission', 255)
    put('rpdo1_count', 1)
    put('rpdo1_entry1', 0x60400010)
    put('tpdo1_cob_id', 0x40000180 + node_id)
    put('tpdo1_transmission', 255)
    put('tpdo1_count', 1)
    put('tpdo1_entry1', 0x60410010)
    put('tpdo2_cob_id', 0xC0000280 + node_id)
    put('tpdo2_transmission', 255)
    put('tpdo3_cob_id', 0xC0000380 + node_id)
    put('tpdo3_count', 0)
    for name, value in MOTOR_DATA.items():
        put(name, value)
    return od


#: Object name -> its (index, subindex) in an emulated drive's dictionary (a hot lookup).
_KEY = {name: (o.index, o.subindex) for name, o in OBJECTS.items()}


class VirtualEpos4:
    """An emulated EPOS4 (see the module docstring).

    Args:
        bus: its own python-can bus (a ``virtual`` bus on the driver's channel).
        node_id: CANopen node id 1-127.
        encoder_pulses: encoder lines per motor turn (the drive counts 4 per line).
        supported_modes: 0x6502 (default: PPM, PVM, HMM, CSP, CSV, CST as in the maxon DCF).
        max_csp_speed_inc_s: how fast the motor can follow CSP demands [inc/s].
        product_code: its 0x1018:02 (another product: commissioning names it).
    """

    UPDATE_PERIOD_S = 0.001       # motion and timers at most this often, at a frame
    #: The longest it waits for a frame before it steps its motion and timers anyway (the
    #: heartbeat, the master's heartbeat timeout, a PPM move): frames, a SYNC above all,
    #: wake it sooner. (Waking every UPDATE_PERIOD_S cost 9 racks ~40 % of a core.)
    IDLE_WAKE_S = 0.005

    def __init__(self, bus: can.BusABC, node_id: int, *, encoder_pulses: int = 512,
                 supported_modes: int = 0x3A5, max_csp_speed_inc_s: float = 2.0e6,
                 product_code: int = EPOS4_PRODUCT_CODE) -> None:
        if not 1 <= node_id <= 127:
            raise ValueError(f'node_id={node_id}: must be 1-127')
        self.bus, self.node_id = bus, node_id
        self._send_frame = getattr(bus, 'send_frame', None)
        self._encoder_pulses, self._supported = encoder_pulses, supported_modes
        self._product = product_code
        self._max_csp = max_csp_speed_inc_s
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None
        self._running = False
        self.position = 0.0           # motor position [inc], float internally
        self.velocity = 0.0           # [inc/s]
        self.stalled = False          # fault injection: the motor cannot move
        self.load_torque_nm = 0.0     # on the motor shaft, from a plant (`set_load`)
        self.jam_torque_nm = 0.0      # fault injection: a jammed cable's extra load [N·m]
        self._pushing = 0.0           # stalled: the sign it pushes with (current at limit)
        self.reply_sdo = True         # fault injection: SDO server silent
        self.send_heartbeat = True    # fault injection: heartbeat producer silent
        self.ignored_setpoints = 0    # PPM set-points raised outside Operation enabled
        self.ignored_rpdos = 0        # RPDOs while not Operational or to a disabled COB-ID
        self.bad_frames = 0           # frames it could not process (`handle`)
        self.last_bad_frame = ''
        self._last_update = time.monotonic()
        self._mappings: dict[int, list] = {}   # cache: by 0x1600/0x1Axx, -1 the SYNC TPDOs,
        #                                        -2 the RPDO's packer
        self._reset_communication()
        self._stored: dict[str, int] = {}       # `configure`d: held over resets
        self._od = self._fresh_od()
        self._bind()
        self.nmt_state = 0x00

    # -- public, thread-safe ---------------------------------------------------------
    def start(self) -> None:
        """Power on: boot-up frame, Pre-operational, then serve the bus in a thread."""
        self._running = True
        self.power_on()
        self._thread = threading.Thread(target=self._run, name=f'epos4-{self.node_id}',
                                        daemon=True)
        self._thread.start()

    def stop(self) -> None:
        self._running = False
        if self._thread is not None:
            self._thread.join(timeout=2.0)

    def power_on(self) -> None:
        """Boot-up frame and Pre-operational (`start` does it; a rack calls it)."""
        with self._lock:
            self._boot()

    def handle(self, msg: can.Message | None, now: float) -> None:
        """The motion and timers up to `now` if an update period has passed, then one frame
        (or none) (what its own thread or a rack calls; frames come far more often than
        updates).
        A frame it cannot process is counted (`bad_frames`, `last_bad_frame`), never fatal:
        a drive does not die of process data."""
        self.handle_frame(*_frame_of(msg), now)

    def handle_frame(self, cob: int | None, data: bytes, now: float) -> None:
        """`handle` for a frame as its id and data (None: only the time step), without a
        message object (the emulator's reactor)."""
        with self._lock:
            # The motion up to now first: a SYNC's TPDOs carry the position at the SYNC.
            dt = now - self._last_update
            if dt >= self.UPDATE_PERIOD_S:
                self._update(now, dt)
                self._last_update = now
            if cob is not None:
                try:
                    self._on_frame(cob, data, now)
                except (ValueError, KeyError, struct.error) as exc:
                    self.bad_frames += 1
                    self.last_bad_frame = f'0x{cob:03X} {data.hex()}: {exc}'

    def configure(self, name: str, value: int) -> None:
        """Set an object as a drive configured otherwise holds it (stored, as EPOS Studio
        saves it: it survives resets), e.g. another velocity unit or sensor resolution."""
        with self._lock:
            self._stored[name] = value
            self._set(name, value)

    def _fresh_od(self) -> dict:
        od = _default_od(self.node_id, self._encoder_pulses, self._supported, self._product)
        for name, value in self._stored.items():
            o = OBJECTS[name]
            od[(o.index, o.subindex)].value = value
        return od

    def inject_fault(self, error_code: int, error_register: int = 0x01) -> None:
        """Raise a device error now (e.g. 0x3210 overvoltage)."""
        with self._lock:
            self._fault(error_code, error_register)

    def set_load(self, torque_nm: float) -> None:
        """The load torque on the motor shaft [N·m] (a plant's cable through gear and
        pulley): the current the drive measures holds it (0x30D1)."""
        with self._lock:
            self.load_torque_nm = torque_nm

    def set_analog_input(self, channel: int, volts: float) -> None:
        """What the analog input `channel` (1 or 2) reads, as 0x3160:0channel [mV]."""
        with self._lock:
            self._od[(0x3160, channel)].value = int(round(volts * 1000))

    @property
    def state(self) -> State:
        with self._lock:
            return decode_state(self._sw())

    def position_rad(self, gear_ratio: float) -> float:
        """Output angle the motor is at [rad] (for a plant closing the loop)."""
        with self._lock:
            return self.position * 2 * math.pi / (4 * self._encoder_pulses * gear_ratio)

    # -- internals (own thread, or under the lock) -------------------------------------
    def _reset_communication(self) -> None:
        self._last_master_hb: float | None = None
        self._master_hb_judged_from = 0.0     # (monotonic s: see `_update`)
        self._last_hb_sent = 0.0
        self._sync_count = 0
        self._prev_cw = 0
        self._ppm_target: float | None = None

    def _bind(self) -> None:
        """Name each entry of the dictionary in force, and hold the ones every frame or
        step reads (a cycle at 1 kHz on 18 drives: one lookup each instead of two)."""
        od = self._od
        self._by_name = {name: od[key] for name, key in _KEY.items()}
        by_name = self._by_name
        self._statusword, self._mode = by_name['statusword'], by_name['modes_display']
        self._rpdo_cob = by_name['rpdo1_cob_id']
        self._consumer_hb, self._producer_hb = by_name['consumer_heartbeat_time'], \
            by_name['producer_heartbeat_time']
        self._settled_cw: tuple[int, int] | None = None

    def _val(self, name: str) -> int:
        return self._by_name[name].value

    def _set(self, name: str, value: int) -> None:
        self._by_name[name].value = value

    def _sw(self) -> int:
        return self._statusword.value

    def _enabled(self) -> bool:
        """Operation enabled (statusword xxxx xxxx x01x 0111), without decoding the rest."""
        return self._statusword.value & 0x6F == 0x27

    def _state(self) -> State:
        return decode_state(self._sw())

    def _set_state(self, state: State, extra: int = 0) -> None:
        self._set('statusword', STATUSWORD[state] | extra)

    def _send(self, frame: f.Frame) -> None:
        cob, data = frame
        try:
            if self._send_frame is not None:
                self._send_frame(cob, data)       # an emulator's bus: no message object
            else:
                self.bus.send(can.Message(arbitration_id=cob, data=data, is_extended_id=False))
        except can.CanError:
            pass

    def _boot(self) -> None:
        self._send(f.heartbeat(self.node_id, 0x00))
        self.nmt_state = 0x7F

    def _run(self) -> None:
        while self._running:
            self.handle(self.bus.recv(timeout=self.IDLE_WAKE_S), time.monotonic())

    def _on_frame(self, cob: int, data: bytes, now: float) -> None:
        if cob == f.COB.NMT and len(data) == 2 and data[1] in (0, self.node_id):
            self._on_nmt(data[0])
        elif cob == f.COB.SYNC:
            self._on_sync()
        elif cob == f.COB.SDO_RX + self.node_id and self.nmt_state in (0x7F, 0x05):
            if self.reply_sdo:
                self._on_sdo(data)
        elif cob == f.COB.RPDO1 + self.node_id or cob == self._rpdo_cob.value & 0x7FF:
            rpdo_cob = self._rpdo_cob.value
            if self.nmt_state == 0x05 and not rpdo_cob & 0x80000000 and \
                    cob == rpdo_cob & 0x7FF:
                self._on_rpdo(data)
            else:
                self.ignored_rpdos += 1                # CiA 301: no PDOs outside Operational
        elif cob == f.COB.HEARTBEAT + ((self._consumer_hb.value >> 16) & 0x7F):
            self._last_master_hb = now

    def _on_nmt(self, command: int) -> None:
        if command == f.NMT_START:
            self.nmt_state = 0x05
        elif command == f.NMT_STOP:
            self.nmt_state = 0x04
        elif command == f.NMT_PRE_OPERATIONAL:
            self.nmt_state = 0x7F
        elif command in (f.NMT_RESET_COMMUNICATION, f.NMT_RESET_NODE):
            keep = {k: v for k, v in self._od.items() if k[0] >= 0x2000}
            self._od = self._fresh_od()
            if command == f.NMT_RESET_COMMUNICATION:      # application objects survive
                self._od.update(keep)
            self._bind()
            self._mappings.clear()
            self._reset_communication()
            self._boot()

    # SDO server
    def _on_sdo(self, data: bytes) -> None:
        try:
            req = f.decode_sdo_request(data)
        except ValueError:
            self._send(f.sdo_abort(self.node_id, 0, 0, 0x05040001))
            return
        key = (req.index, req.subindex)
        entry = self._od.get(key)
        if entry is None:
            code = 0x06090011 if any(k[0] == req.index for k in self._od) else 0x06020000
            self._send(f.sdo_abort(self.node_id, req.index, req.subindex, code))
            return
        size = struct.calcsize('<' + entry.fmt)
        if req.upload:
            self._send(f.sdo_upload_response(
                self.node_id, req.index, req.subindex,
                struct.pack('<' + entry.fmt, entry.value)))
            return
        if not entry.writable:
            self._send(f.sdo_abort(self.node_id, req.index, req.subindex, 0x06010002))
            return
        if len(req.data) != size:
            self._send(f.sdo_abort(self.node_id, req.index, req.subindex, 0x06070010))
            return
        value = struct.unpack('<' + entry.fmt, req.data)[0]
        # A mapping's own refusal first (a count of 13 exceeds the PDO: 0x06040042), then
        # the dictionary's limits (0x06090030), then the modes this drive has.
        code = self._mapping_error(req.index, req.subindex, value) \
            if (req.index & 0xFFFC) in (0x1600, 0x1A00) else 0
        if not code and (not entry.spec.accepts(value) or (
                key == (0x6060, 0) and value not in Mode.SUPPORTED_BIT)):
            code = 0x06090030
        if code:
            self._send(f.sdo_abort(self.node_id, req.index, req.subindex, code))
            return
        entry.value = value
        if 0x1400 <= req.index <= 0x1BFF:
            self._mappings.clear()
        self._send(f.sdo_download_response(self.node_id, req.index, req.subindex))
        if key == (0x6040, 0):
            self._on_controlword(value)
        elif key == (0x6060, 0):
            self._set('modes_display', value)
        elif key == (0x3010, 1):              # the resolution follows the encoder's lines
            self._set('main_sensor_resolution', 4 * value)

    # PDOs
    def _mapping_error(self, index: int, subindex: int, value: int) -> int:
        """The abort code an EPOS4 answers a PDO mapping write with (0: accepted): a count
        above 12 entries or 64 bits (0x06040042); an entry of no object, of one no PDO may
        map, of a read-only one in an RPDO (0x06040041), or of another length than the
        object's (0x06040043)."""
        receive = index & 0xFFFC == 0x1600
        if subindex != 0:
            return self._entry_error(receive, value) if value else 0
        if value > MAX_PDO_ENTRIES:
            return 0x06040042
        bits = 0
        for sub in range(1, value + 1):
            entry = self._od.get((index, sub))
            mapped = entry.value if entry is not None else 0
            if mapped and (code := self._entry_error(receive, mapped)):
                return code
            bits += mapped & 0xFF
        return 0x06040042 if bits > MAX_PDO_BITS else 0

    def _entry_error(self, receive: bool, mapped: int) -> int:
        index, subindex, bits = mapped >> 16, (mapped >> 8) & 0xFF, mapped & 0xFF
        target = self._od.get((index, subindex))
        if target is None or not target.mappable or (receive and not target.writable):
            return 0x06040041
        return 0x06040043 if bits != 8 * struct.calcsize('<' + target.fmt) else 0

    def _mapping(self, count_index: int) -> list[tuple[int, int, str]]:
        """The objects a PDO maps (cached; SDO writes to the PDO objects clear the cache)."""
        cached = self._mappings.get(count_index)
        if cached is not None:
            return cached
        self._mappings[count_index] = out = self._read_mapping(count_index)
        return out

    def _read_mapping(self, count_index: int) -> list[tuple[int, int, str]]:
        count = self._od[(count_index, 0)].value
        out = []
        for sub in range(1, count + 1):
            entry = self._od.get((count_index, sub))
            if entry is None:
                break
            index, subindex = entry.value >> 16, (entry.value >> 8) & 0xFF
            target = self._od.get((index, subindex))
            if target is not None:
                out.append((index, subindex, target.fmt))
        return out

    def _on_rpdo(self, data: bytes) -> None:
        packer, entries, controlword_at = self._rpdo_layout()
        if len(data) != packer.size:
            self._fault(0x8210, 0x10)              # CAN PDO length error
            return
        values = packer.unpack(data)
        for entry, value in zip(entries, values, strict=True):
            entry.value = value
        if controlword_at is not None:
            self._on_controlword(values[controlword_at])

    def _rpdo_layout(self) -> tuple[struct.Struct, list[_Entry], int | None]:
        """RPDO1 as mapped: its packer, the entries it writes, where the controlword is in
        it (cached with the mappings)."""
        cached = self._mappings.get(-2)
        if cached is None:
            mapping = self._mapping(0x1600)
            keys = [m[:2] for m in mapping]
            cached = self._mappings[-2] = (
                struct.Struct('<' + ''.join(m[2] for m in mapping)),
                [self._od[k] for k in keys],
                keys.index((0x6040, 0)) if (0x6040, 0) in keys else None)
        return cached

    def _on_sync(self) -> None:
        self._sync_count += 1
        if self._mode.value == Mode.CYCLIC_SYNC_POSITION and self._enabled():
            self._csp_demand = float(self._val('target_position'))
        if self.nmt_state != 0x05:
            return
        for cob, every, packer, entries in self._sync_tpdos():
            if not self._sync_count % every:
                self._send((cob, packer.pack(*[e.value for e in entries])))

    def _sync_tpdos(self) -> list[tuple[int, int, struct.Struct, list[_Entry]]]:
        """The enabled SYNC-triggered TPDOs: (COB-ID, every N SYNCs, packer, mapped entries);
        cached with the mappings (SDO writes to the PDO objects clear both)."""
        cached = self._mappings.get(-1)
        if cached is not None:
            return cached
        out = []
        for cob_name, trans_name, count_index in (('tpdo1_cob_id', 'tpdo1_transmission', 0x1A00),
                                                  ('tpdo2_cob_id', 'tpdo2_transmission', 0x1A01),
                                                  ('tpdo3_cob_id', 'tpdo3_transmission', 0x1A02)):
            cob, every = self._val(cob_name), self._val(trans_name)
            if cob & 0x80000000 or not 1 <= every <= 240:
                continue
            mapping = self._mapping(count_index)
            out.append((cob & 0x7FF, every, struct.Struct('<' + ''.join(m[2] for m in mapping)),
                        [self._od[m[:2]] for m in mapping]))
        self._mappings[-1] = out
        return out

    # CiA 402
    def _on_controlword(self, cw: int) -> None:
        # The controlword is a level, sent every cycle: the same word on the state it left
        # changes nothing (every transition below is idempotent), so it is not judged again.
        if cw == self._prev_cw and self._settled_cw == (cw, self._statusword.value & 0x6F):
            return
        self._judge_controlword(cw)
        self._settled_cw = (cw, self._statusword.value & 0x6F)

    def _judge_controlword(self, cw: int) -> None:
        state, rising = self._state(), cw & ~self._prev_cw
        self._prev_cw = cw
        if state is State.FAULT:
            if rising & Cw.FAULT_RESET and not self._fault_persists():
                self._set('error_code', 0)
                self._set('error_register', 0)
                self._send(f.emcy(self.node_id, 0x0000, 0x00))
                self._set_state(State.SWITCH_ON_DISABLED)
            return
        if state is State.FAULT_REACTION_ACTIVE:
            return
        low = cw & 0x8F
        if cw & 0x02 == 0:                                     # disable voltage
            new = State.SWITCH_ON_DISABLED
        elif cw & 0x06 == 0x02:                                # quick stop
            new = State.QUICK_STOP_ACTIVE if state in (State.OPERATION_ENABLED,
                                                       State.QUICK_STOP_ACTIVE) \
                else State.SWITCH_ON_DISABLED
        elif low & 0x0F == 0x06:                               # shutdown
            new = State.READY_TO_SWITCH_ON if state is not State.QUICK_STOP_ACTIVE else state
        elif low & 0x0F == 0x07:                               # switch on / disable op
            new = {State.READY_TO_SWITCH_ON: State.SWITCHED_ON,
                   State.OPERATION_ENABLED: State.SWITCHED_ON}.get(state, state)
        elif low & 0x0F == 0x0F:                               # enable operation
            new = {State.READY_TO_SWITCH_ON: State.OPERATION_ENABLED,
                   State.SWITCHED_ON: State.OPERATION_ENABLED,
                   State.QUICK_STOP_ACTIVE: State.OPERATION_ENABLED}.get(state, state)
        else:
            new = state
        if new is State.OPERATION_ENABLED and state is not State.OPERATION_ENABLED:
            self._csp_demand = self.position                  # hold where it is
            self._ppm_target = None
        extra = self._sw() & (SW_SETPOINT_ACK | SW_TARGET_REACHED)
        self._set_state(new, extra)
        if self._val('modes_display') != Mode.PROFILE_POSITION:
            return
        if rising & Cw.NEW_SETPOINT:
            # CiA 402: a set-point is taken only in Operation enabled, judged by the state
            # before this controlword. A 0x3F that also enables operation is lost.
            if state is State.OPERATION_ENABLED and new is State.OPERATION_ENABLED:
                self._ppm_target = float(self._val('target_position'))
                self._set('statusword', self._sw() | SW_SETPOINT_ACK)
            else:
                self.ignored_setpoints += 1
        elif not cw & Cw.NEW_SETPOINT:
            self._set('statusword', self._sw() & ~SW_SETPOINT_ACK)

    def _fault_persists(self) -> bool:
        return self.stalled and self._val('error_code') == 0x8611

    def _fault(self, code: int, register: int) -> None:
        self._set('error_code', code)
        self._set('error_register', register)
        self._set_state(State.FAULT)
        self.velocity = 0.0
        self._send(f.emcy(self.node_id, code, register))

    # time
    def _update(self, now: float, dt: float) -> None:
        hb = self._producer_hb.value
        if hb and self.send_heartbeat and now - self._last_hb_sent >= hb / 1000.0 \
                and self.nmt_state != 0x00:
            self._send(f.heartbeat(self.node_id, self.nmt_state))
            self._last_hb_sent = now
        consumer = self._consumer_hb.value & 0xFFFF
        # A drive's watchdog is never late, an emulator is: after a wait of half the
        # timeout or more, the master's heartbeats that came meanwhile are still queued
        # behind other frames, so the timeout is judged one timeout later, after them (the
        # catching up itself takes steps: judged at the next one, a loaded machine faulted
        # a drive whose master was alive).
        if consumer and dt >= consumer / 2000.0:
            self._master_hb_judged_from = now + consumer / 1000.0
        if consumer and self._last_master_hb is not None and \
                now >= self._master_hb_judged_from and \
                now - self._last_master_hb > consumer / 1000.0:
            self._last_master_hb = None                    # one EMCY per loss
            if self._state() is not State.FAULT:
                self._fault(0x8130, 0x10)
            self.nmt_state = 0x7F                          # 0x1029 default: to Pre-op
        self._move(dt)
        self._measure_current()
        self._set('position_actual', int(round(self.position)))
        self._set('velocity_actual', int(round(self.velocity * 60 / (4 * self._encoder_pulses))))

    def _measure_current(self) -> None:
        """0x30D1: the current that holds the load (k_t from 0x3001:05), the limit
        (0x3001:02) when stalled against its demand; none with the power stage off."""
        limit = self._val('output_current_limit')
        kt = self._val('torque_constant') * 1e-6
        if not self._enabled():
            ma = 0
        elif self._pushing:
            ma = int(math.copysign(limit, self._pushing))
        else:
            load = self.load_torque_nm + self.jam_torque_nm
            ma = 0 if kt <= 0 else int(round(min(max(load / kt * 1000, -limit), limit)))
        self._set('current_actual_averaged', ma)
        self._set('current_actual', ma)

    def _move(self, dt: float) -> None:
        self._pushing = 0.0
        if not self._enabled() or dt <= 0:
            self.velocity = 0.0
            return
        mode = self._mode.value
        if mode == Mode.PROFILE_POSITION:
            demand = self._profile_step(dt)
        elif mode == Mode.CYCLIC_SYNC_POSITION:
            demand = getattr(self, '_csp_demand', self.position)
        else:
            demand = self.position
        if self.stalled:
            step = 0.0
            self._pushing = demand - self.position if abs(demand - self.position) > 1 else 0.0
        elif mode == Mode.CYCLIC_SYNC_POSITION:    # dead-beat: the demand within the limit
            step = float(csp_step(self.position, demand, 0.0, self._max_csp, dt, dt)[0]) \
                - self.position
        else:
            step = demand - self.position
        self.velocity = step / dt
        self.position += step
        if abs(demand - self.position) > self._val('following_error_window'):
            self._set('statusword', self._sw() | SW_FOLLOWING_ERROR)
            self._fault(0x8611, 0x80)
            return
        reached = mode != Mode.PROFILE_POSITION or self._ppm_target is None or \
            abs(self._ppm_target - self.position) < 1.0
        sw = self._sw() & ~(SW_TARGET_REACHED | SW_FOLLOWING_ERROR)
        self._set('statusword', sw | (SW_TARGET_REACHED if reached else 0))

    def _profile_step(self, dt: float) -> float:
        """Trapezoid toward the accepted PPM target [inc]; returns the new demand."""
        target = self._ppm_target
        demand = getattr(self, '_ppm_demand', self.position)
        speed = getattr(self, '_ppm_speed', 0.0)
        if target is None:
            self._ppm_demand, self._ppm_speed = self.position, 0.0
            return self.position
        inc_per_rev = 4 * self._encoder_pulses
        demand, speed = (float(x) for x in profile_step(
            demand, speed, target, self._val('profile_velocity') / 60 * inc_per_rev,
            self._val('profile_acceleration') / 60 * inc_per_rev, dt))
        self._ppm_demand, self._ppm_speed = demand, speed
        return demand


class VirtualEpos4Rack:
    """Several VirtualEpos4 on one python-can bus object, served by one thread.

    Args:
        bus: the rack's own bus (a ``virtual`` bus on the driver's channel).
        node_ids: one emulated drive per id.
        encoder_pulses: for all drives, or node id -> lines.
        kwargs: go to each VirtualEpos4.
    """

    def __init__(self, bus: can.BusABC, node_ids, *, encoder_pulses=512, **kwargs) -> None:
        self.bus = bus
        pulses = encoder_pulses if isinstance(encoder_pulses, dict) else \
            dict.fromkeys(node_ids, encoder_pulses)
        self.drives = {n: VirtualEpos4(bus, n, encoder_pulses=pulses[n], **kwargs)
                       for n in node_ids}
        self._running = False
        self._thread: threading.Thread | None = None

    def start(self) -> None:
        self._running = True
        for drive in self.drives.values():
            drive.power_on()
        self._thread = threading.Thread(target=self._run, name='epos4-rack', daemon=True)
        self._thread.start()

    def _run(self) -> None:
        drives = list(self.drives.values())
        while self._running:
            msg = self.bus.recv(timeout=VirtualEpos4.IDLE_WAKE_S)
            dispatch(self.drives, drives, msg, time.monotonic())

    def stop(self) -> None:
        self._running = False
        if self._thread is not None:
            self._thread.join(timeout=2.0)


def addressed_drive(by_id: dict[int, VirtualEpos4], cob: int) -> VirtualEpos4 | None:
    """The one drive a frame is for (an RPDO, an SDO), None for a frame to all (NMT,
    SYNC, the master's heartbeat) or to no drive of the bus."""
    return None if cob & 0x780 in (0x000, 0x700) else by_id.get(cob & 0x7F)


def dispatch(by_id: dict[int, VirtualEpos4], drives: list[VirtualEpos4],
             msg: can.Message | None, now: float) -> None:
    """One frame (or none) to the drives of one bus at `now` (`dispatch_frame`)."""
    dispatch_frame(by_id, drives, *_frame_of(msg), now)


def _frame_of(msg: can.Message | None) -> tuple[int | None, bytes]:
    """A python-can message as a drive takes a frame: (id, data), (None, b'') for none or
    an error frame."""
    if msg is None or msg.is_error_frame:
        return None, b''
    return msg.arbitration_id, bytes(msg.data)


def dispatch_frame(by_id: dict[int, VirtualEpos4], drives: list[VirtualEpos4],
                   cob: int | None, data: bytes, now: float) -> None:
    """One frame as id and data (None: none) to the drives of one bus at `now`. Frames
    addressed to one node go to that drive only; broadcasts (NMT, SYNC) and the master's
    heartbeat to all; every drive still gets its time step."""
    target = None if cob is None else addressed_drive(by_id, cob)
    if target is not None:
        for drive in drives:
            if drive is target:
                drive.handle_frame(cob, data, now)
            else:
                drive.handle_frame(None, b'', now)
    else:
        for drive in drives:
            drive.handle_frame(cob, data, now)
