"""A passive CAN listener and the CiA 301 / 402 ordering rules, checked on its trace.

Test-side and independent of both the driver and the emulator: it decodes raw frames with
its own masks, so a regression that the emulator would tolerate still fails here.

Rules (each violation is one line naming the frame index, node and what was wrong):
- R1 process data: no RPDO to a node between its boot-up (or an NMT reset / pre-op / stop
  addressed to it) and the next NMT start; none after the second heartbeat in a row in
  which the node reports a state other than Operational (the first may cross the master's
  cycle in flight, and one sent just before an NMT start arrives after it; by the second
  the master has had a whole heartbeat period to stop). An Operational heartbeat ends the
  row. Counted in frames, not seconds: a slow machine delays both alike.
- R2 PPM set-point: controlword bit 4 rises only while the node's last statusword shows
  Operation enabled, and falls only after a statusword with bit 12 (acknowledge) was seen.
- R3 enable chain: a change to "enable operation" (low nibble 0xF) goes only to a node that
  reports
  Ready to switch on, Switched on, Operation enabled or Quick stop active (the controlword
  is a level, repeated every cycle: only a change is a command).
- R4 shutdown: the master heartbeat outlives, for every node that was started, both the
  switch-off of its heartbeat consumer (SDO 0x1016:01 = 0) and an NMT pre-op or stop to it:
  each of those comes within 1.5 master heartbeat periods (the median gap) of a master
  heartbeat, and the last one of them comes after the last silence of the master.
"""

from __future__ import annotations

import dataclasses
import struct
import threading
import time

import can

NMT, SYNC, EMCY, TPDO1, RPDO1, SDO_RX, HEARTBEAT = 0x000, 0x080, 0x080, 0x180, 0x200, 0x600, \
    0x700
OPERATION_ENABLED = (0x6F, 0x27)
ENABLE_FROM = {(0x6F, 0x21), (0x6F, 0x23), (0x6F, 0x27), (0x6F, 0x07)}


@dataclasses.dataclass(frozen=True)
class Frame:
    time_s: float
    cob: int
    data: bytes


class Trace:
    """Every frame on a python-can virtual channel, in bus order, from its own bus object."""

    def __init__(self, channel: str) -> None:
        self.frames: list[Frame] = []
        self._bus = can.Bus(interface='virtual', channel=channel)
        self._running = True
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while self._running:
            msg = self._bus.recv(timeout=0.01)
            if msg is not None:
                self.frames.append(Frame(time.monotonic(), msg.arbitration_id, bytes(msg.data)))

    def stop(self) -> list[Frame]:
        self._running = False
        self._thread.join(timeout=2.0)
        self._bus.shutdown()
        return self.frames

    def emcy_codes(self, node_id: int) -> list[int]:
        return [struct.unpack_from('<H', f.data)[0] for f in self.frames
                if f.cob == EMCY + node_id and len(f.data) == 8]


def _state_is(statusword: int | None, masks) -> bool:
    return statusword is not None and any(statusword & m == v for m, v in masks)


def audit(frames: list[Frame], *, ppm_nodes: frozenset[int] | set[int] = frozenset(),
          master_id: int = 127) -> list[str]:
    """The rule violations in `frames` (module docstring); [] when the trace is clean."""
    out: list[str] = []
    started: dict[int, bool] = {}
    ever_started: set[int] = set()
    not_operational: dict[int, list[int]] = {}      # node -> its row of such heartbeats
    statusword: dict[int, int] = {}
    last_cw: dict[int, int] = {}
    ack_seen: dict[int, bool] = {}
    released: dict[int, int] = {}       # node -> frame index of consumer switch-off
    parked: dict[int, int] = {}         # node -> frame index of NMT pre-op / stop
    known: set[int] = set(ppm_nodes)
    for i, fr in enumerate(frames):
        cob, data, node = fr.cob, fr.data, fr.cob & 0x7F
        if cob - node in (HEARTBEAT, TPDO1, SDO_RX, RPDO1) and node != master_id:
            known.add(node)
        if cob == NMT and len(data) == 2:
            targets = [data[1]] if data[1] else sorted(known)
            for n in targets:
                if data[0] == 0x01:
                    started[n] = True
                    ever_started.add(n)
                    not_operational.pop(n, None)
                else:
                    started[n] = False
                    if data[0] in (0x80, 0x02):
                        parked[n] = i
        elif cob - node == HEARTBEAT and data:
            if node == master_id:
                pass
            elif data[0] == 0x00:
                started[node] = False                         # boot-up
                statusword.pop(node, None)
            elif data[0] & 0x7F != 0x05:
                not_operational.setdefault(node, []).append(i)
            else:
                not_operational.pop(node, None)
        elif cob - node == TPDO1 and len(data) >= 2:
            statusword[node] = struct.unpack_from('<H', data)[0]
            if statusword[node] & (1 << 12):
                ack_seen[node] = True
        elif cob - node == SDO_RX and len(data) == 8:
            if data[0] == 0x23 and data[1:4] == b'\x16\x10\x01' and data[4:] == bytes(4):
                released[node] = i
            if data[0] == 0x2B and data[1:4] == b'\x40\x60\x00':     # controlword by SDO
                _check_controlword(out, i, node, data[4] | data[5] << 8, last_cw, statusword,
                                   ack_seen, node in ppm_nodes)
        elif cob - node == RPDO1 and len(data) >= 2:
            if not started.get(node, False):
                out.append(f'R1 frame {i}: RPDO to node {node}, not started since its '
                           'boot-up / last NMT')
            elif len(row := not_operational.get(node, [])) >= 2:
                out.append(f'R1 frame {i}: RPDO to node {node}, which reported a '
                           f'non-Operational state in heartbeats {row[0]} and {row[1]}')
            _check_controlword(out, i, node, struct.unpack_from('<H', data)[0], last_cw,
                               statusword, ack_seen, node in ppm_nodes)
    hb_times = [fr.time_s for fr in frames if fr.cob == HEARTBEAT + master_id]
    gaps = sorted(b - a for a, b in zip(hb_times, hb_times[1:], strict=False))
    max_gap = 1.5 * gaps[len(gaps) // 2] if gaps else 0.0

    def master_alive_at(index: int) -> bool:
        t = frames[index].time_s
        before = [h for h in hb_times if h <= t]
        return bool(before) and t - before[-1] <= max_gap
    for n in sorted(ever_started):
        for what, index in (('its consumer (0x1016:01) was switched off', released.get(n)),
                            ('NMT pre-operational / stop', parked.get(n))):
            if index is None or not master_alive_at(index):
                out.append(f'R4: node {n}: master heartbeat stopped before {what}')
    return out


def _check_controlword(out: list[str], i: int, node: int, cw: int, last_cw: dict[int, int],
                       statusword: dict[int, int], ack_seen: dict[int, bool],
                       ppm: bool) -> None:
    before = last_cw.get(node, 0)
    last_cw[node] = cw
    sw = statusword.get(node)
    rising, falling = cw & ~before, before & ~cw
    if cw != before and cw & 0x8F == 0x0F and not _state_is(sw, ENABLE_FROM):
        out.append(f'R3 frame {i}: enable operation to node {node} while it reports '
                   f'{"nothing" if sw is None else f"0x{sw:04X}"}')
    if not ppm:
        return
    if rising & 0x10:
        ack_seen[node] = False
        if not _state_is(sw, {OPERATION_ENABLED}):
            out.append(f'R2 frame {i}: new set-point to node {node} while it reports '
                       f'{"nothing" if sw is None else f"0x{sw:04X}"}, not Operation enabled')
    if falling & 0x10 and not ack_seen.get(node, False) and cw & 0x0F == 0x0F:
        out.append(f'R2 frame {i}: set-point bit dropped on node {node} before acknowledge')
