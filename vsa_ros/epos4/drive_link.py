"""What one EPOS4 last said over the bus: its TPDOs, EMCYs and heartbeats, kept for the
driver (`DriveLink`), and whether process data may go to it. No ROS.

The receive thread writes it, everyone else reads it; its lock is its own (the setpoint
generators and the boot hold theirs).
"""

from __future__ import annotations

import threading

from vsa_ros.epos4 import frames as f
from vsa_ros.epos4.cia402 import decode_state, State
from vsa_ros.epos4.errors import COMMUNICATION_FAULTS, error_text
from vsa_ros.epos4.master import CanopenMaster
from vsa_ros.epos4.pdo import TPDO1, TPDO2, TPDO3

__all__ = ['DriveLink']

_TPDO1, _TPDO2, _TPDO3 = TPDO1.packing, TPDO2.packing, TPDO3.packing


class DriveLink:
    """The state cache of one node: registered on `master` for its frames.

    Process data (RPDOs) may go to the node only after an NMT start since its last
    boot-up and once a TPDO1 has shown it Operational; a heartbeat reporting any other NMT
    state, or a communication EMCY, closes that gate until it is booted and started again.
    """

    def __init__(self, master: CanopenMaster, node_id: int) -> None:
        self.lock = threading.Lock()
        self.statusword: int | None = None
        self.position_inc: int | None = None
        self.velocity_rpm = 0
        self.analog_mv: tuple[int, int] | None = None     # None until the first TPDO2
        self.analog_time: float | None = None
        self.current_ma: int | None = None                # None until the first TPDO3
        self.error_code = 0
        self.last_emcy = ''
        self.last_heartbeat: float | None = None
        self.heartbeat_lost = False
        self.nmt_state: int | None = None                 # from the drive's heartbeat
        self.started = False          # NMT start sent since the last boot-up
        self.process_data = False     # RPDOs allowed: started and seen Operational
        self.first_position = threading.Event()
        master.register(f.COB.TPDO1 + node_id, self._on_tpdo1)
        master.register(f.COB.TPDO2 + node_id, self._on_tpdo2)
        master.register(f.COB.TPDO3 + node_id, self._on_tpdo3)
        master.register(f.COB.EMCY + node_id, self._on_emcy)
        master.register(f.COB.HEARTBEAT + node_id, self._on_heartbeat)

    # -- receive handlers (the receive thread) --------------------------------------------
    def _on_tpdo1(self, _cob, data, _now):
        if len(data) != _TPDO1.size:
            return
        sw, pos = _TPDO1.unpack(data)
        with self.lock:
            self.statusword, self.position_inc = sw, pos
            # TPDOs flow only in Operational: after our NMT start this is the confirmation.
            self.process_data = self.started
        if not self.first_position.is_set():
            self.first_position.set()

    def _on_tpdo2(self, _cob, data, now):
        if len(data) != _TPDO2.size:
            return
        vel, ai1, ai2 = _TPDO2.unpack(data)
        with self.lock:
            self.velocity_rpm, self.analog_mv, self.analog_time = vel, (ai1, ai2), now

    def _on_tpdo3(self, _cob, data, _now):
        if len(data) == _TPDO3.size:
            with self.lock:
                self.current_ma = _TPDO3.unpack(data)[0]

    def _on_emcy(self, _cob, data, _now):
        try:
            e = f.decode_emcy(data)
        except ValueError:
            return
        with self.lock:
            self.error_code = e.error_code
            self.last_emcy = f'0x{e.error_code:04X} {error_text(e.error_code)} (error register ' \
                             f'0x{e.error_register:02X})'
            if e.error_code and e.error_register and self.statusword is not None:
                # A faulted drive may have left Operational (0x1029) and send no more TPDOs:
                # the EMCY is the last word, so the cached state becomes FAULT now.
                self.statusword = (self.statusword & ~0x4F) | 0x08
            if e.error_code in COMMUNICATION_FAULTS:
                # 0x1029:01 default: a communication error sends the node to Pre-operational
                # at once; its heartbeat says so only up to one period later.
                self.started = self.process_data = False

    def _on_heartbeat(self, _cob, data, now):
        with self.lock:
            self.last_heartbeat = now
            self.heartbeat_lost = False
            if data:
                self.nmt_state = data[0] & 0x7F
                if self.nmt_state != f.NMT_STATE_OPERATIONAL and self.process_data:
                    # Booted or left Operational on its own (0x1029): no process data until
                    # it is booted and started again. (Before the first TPDO1 after our NMT
                    # start, a pre-operational heartbeat is one sent before the start.)
                    self.started = self.process_data = False

    # -- what the others ask and set ----------------------------------------------------
    @property
    def state(self) -> State | None:
        sw = self.statusword
        return None if sw is None else decode_state(sw)

    def forget(self) -> None:
        """Before a boot: nothing known, no process data, no heartbeat watched yet."""
        self.first_position.clear()
        with self.lock:
            self.started = self.process_data = False
            self.statusword = self.position_inc = None
            self.last_heartbeat, self.heartbeat_lost = None, False

    def mark_started(self) -> None:
        """The NMT start is about to go out: its first TPDO1 opens the process data."""
        with self.lock:
            self.started = True

    def found_in_fault(self, statusword: int, code: int) -> None:
        """What boot read by SDO (0x6041, 0x603F): a drive in Fault keeps its code."""
        with self.lock:
            self.statusword = statusword
            if decode_state(statusword) in (State.FAULT, State.FAULT_REACTION_ACTIVE):
                self.error_code = code
                self.last_emcy = f'0x{code:04X} {error_text(code)} (found in fault at boot)'

    def clear_error(self) -> None:
        with self.lock:
            self.error_code = 0

    def heartbeat_silence_s(self, now: float, limit_s: float) -> float | None:
        """How long the heartbeat has been silent, once, when that is beyond `limit_s`
        (None otherwise, before the first and while already reported lost)."""
        with self.lock:
            if self.last_heartbeat is None or self.heartbeat_lost or \
                    now - self.last_heartbeat <= limit_s:
                return None
            self.heartbeat_lost = True
            return now - self.last_heartbeat
