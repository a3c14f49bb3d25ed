"""CANopen master on a python-can bus: frame dispatch, SDO client, NMT, SYNC, heartbeats.

Takes a bus, never opens one. Frames come and go through its `link.FrameLink` (raw
can_frame packets where the bus is a socket of them); a `link.FrameReceiver`, its own or
one shared by every bus of the process, dispatches them by COB-ID to the per-node handlers
registered here.
"""

from __future__ import annotations

from collections.abc import Callable
import queue
import struct
import threading
import time

import can

from vsa_ros.epos4 import frames as f
from vsa_ros.epos4.errors import CommunicationTimeout, Epos4Error, SdoAbort
from vsa_ros.epos4.link import frame_link, FrameReceiver
from vsa_ros.epos4.objects import Obj

__all__ = ['CanopenMaster']

Handler = Callable[[int, bytes, float], None]     # (cob_id, data, monotonic time)
#: COB-IDs of the four TPDOs of every node, [first, past the last] (CiA 301 predefined set).
_PROCESS_DATA_COBS = (0x181, 0x500)


class CanopenMaster:
    """The master end of the bus.

    Args:
        bus: an open python-can bus.
        master_id: node id the master's heartbeat uses (drives watch it via 0x1016).
        receiver: the receive thread to share (every bus of a network); by default one of
            its own, stopped on `close`.
        name: the bus's name in errors (its channel by default).
    """

    SDO_TIMEOUT_S = 0.3
    SDO_RETRIES = 1
    BOOT_TIMEOUT_S = 2.0

    def __init__(self, bus: can.BusABC, master_id: int = 127, *,
                 receiver: FrameReceiver | None = None, name: str | None = None) -> None:
        self.bus, self.master_id = bus, master_id
        self.link = frame_link(bus)
        self.name = name or self.link.channel
        self._handlers: dict[int, Handler] = {}
        self._process_data: dict[int, Handler] = {}     # the TPDOs' handlers among them
        self._sdo_replies: dict[int, queue.Queue] = {}
        self._sdo_locks: dict[int, threading.Lock] = {}
        self._bootups: dict[int, threading.Event] = {}
        self._heartbeat_task: tuple[threading.Event, threading.Thread] | None = None
        #: Held by the cycle while it sends a cycle's SYNC and RPDOs: whoever stops a node's
        #: process data under it knows that no RPDO computed before is still on its way.
        self.process_data_lock = threading.Lock()
        self._own_receiver = receiver is None
        self._receiver = FrameReceiver() if receiver is None else receiver
        self._receiver.add(self.link, self._on_frame)
        self._send = self.link.send

    # -- sending ---------------------------------------------------------------------
    def send(self, frame: f.Frame) -> None:
        """Raises CommunicationTimeout (node 0) when the bus refuses the frame."""
        try:
            self._send(*frame)
        except can.CanError as exc:
            raise self._send_failed(frame[0], exc) from exc

    def _send_failed(self, cob: int, exc: can.CanError) -> CommunicationTimeout:
        return CommunicationTimeout(0, f'bus {self.name}: CAN send of 0x{cob:03X} failed: {exc}')

    def prepare(self, cob: int, packing: struct.Struct) -> Callable[..., None]:
        """A sender of one cyclic frame (`link.FrameLink.prepare`): its values packed in
        place. Raises CommunicationTimeout (node 0) when the bus refuses it."""
        return self.link.prepare(cob, packing, lambda exc: self._send_failed(cob, exc))

    def nmt(self, command: int, node_id: int = 0) -> None:
        self.send(f.nmt(command, node_id))

    def sync(self) -> None:
        self.send(f.sync())

    def start_heartbeat(self, period_s: float) -> None:
        """Produce the master heartbeat (state Operational) every `period_s`, from a thread
        of its own. A send that fails is not reported here (the cycle's own sends report
        the bus), and it goes on trying."""
        self.stop_heartbeat()
        stop = threading.Event()
        frame = f.heartbeat(self.master_id, 0x05)

        def produce() -> None:
            while not stop.is_set():
                try:
                    self.send(frame)
                except CommunicationTimeout:
                    pass
                stop.wait(period_s)
        self._heartbeat_task = (stop, threading.Thread(target=produce, name='epos4-heartbeat',
                                                       daemon=True))
        self._heartbeat_task[1].start()

    def stop_heartbeat(self) -> None:
        if self._heartbeat_task is not None:
            stop, thread = self._heartbeat_task
            stop.set()
            if thread is not threading.current_thread():
                thread.join(timeout=1.0)
            self._heartbeat_task = None

    # -- receiving -------------------------------------------------------------------
    def register(self, cob_id: int, handler: Handler) -> None:
        self._handlers[cob_id] = handler
        if _PROCESS_DATA_COBS[0] <= cob_id < _PROCESS_DATA_COBS[1]:
            self._process_data[cob_id] = handler

    def _on_frame(self, cob: int, data: bytes, now: float) -> None:
        handler = self._process_data.get(cob)
        if handler is not None:          # a TPDO (most frames): no service waits for one
            handler(cob, data, now)
            return
        node = cob & 0x7F
        if cob - node == f.COB.SDO_TX and node in self._sdo_replies:
            self._sdo_replies[node].put(data)
        elif cob - node == f.COB.HEARTBEAT and data[:1] == b'\x00' and node in self._bootups:
            self._bootups[node].set()
        handler = self._handlers.get(cob)
        if handler is not None:
            handler(cob, data, now)

    # -- services ----------------------------------------------------------------------
    def reset_and_wait_bootup(self, node_id: int, command: int = f.NMT_RESET_COMMUNICATION
                              ) -> None:
        """NMT reset (communication by default) and wait for the boot-up frame."""
        event = self._bootups.setdefault(node_id, threading.Event())
        event.clear()
        self.nmt(command, node_id)
        if not event.wait(self.BOOT_TIMEOUT_S):
            raise CommunicationTimeout(node_id, f'no boot-up within {self.BOOT_TIMEOUT_S} s of '
                                                f'NMT 0x{command:02X} (powered? node id?)')

    def _transfer(self, node_id: int, frame: f.Frame, index: int, subindex: int) -> bytes:
        replies = self._sdo_replies.setdefault(node_id, queue.Queue())
        lock = self._sdo_locks.setdefault(node_id, threading.Lock())
        with lock:
            for _attempt in range(self.SDO_RETRIES + 1):
                while not replies.empty():
                    replies.get_nowait()
                self.send(frame)
                deadline = time.monotonic() + self.SDO_TIMEOUT_S
                while (left := deadline - time.monotonic()) > 0:
                    try:
                        data = replies.get(timeout=left)
                    except queue.Empty:
                        break
                    try:
                        reply = f.decode_sdo_response(data)
                    except ValueError as exc:
                        raise Epos4Error(node_id, f'bad SDO reply: {exc}') from exc
                    if (reply.index, reply.subindex) != (index, subindex):
                        continue                         # a late reply to something else
                    if reply.abort_code is not None:
                        raise SdoAbort(node_id, index, subindex, reply.abort_code)
                    return reply.data
            self.send(f.sdo_abort(node_id, index, subindex, 0x05040000, from_server=False))
        raise CommunicationTimeout(node_id, f'SDO 0x{index:04X}:{subindex:02X} unanswered after '
                                            f'{self.SDO_RETRIES + 1} x {self.SDO_TIMEOUT_S} s')

    def read(self, node_id: int, obj: Obj) -> int:
        """SDO upload of one object."""
        data = self._transfer(node_id, f.sdo_upload_request(node_id, obj.index, obj.subindex),
                              obj.index, obj.subindex)
        if len(data) < obj.size:
            raise Epos4Error(node_id, f'0x{obj.index:04X}:{obj.subindex:02X}: {len(data)} bytes '
                                      f'for a {obj.size}-byte object')
        return obj.decode(data)

    def write(self, node_id: int, obj: Obj, value: int) -> None:
        """SDO download of one object."""
        self._transfer(node_id, f.sdo_download_request(node_id, obj.index, obj.subindex,
                                                       obj.encode(value)),
                       obj.index, obj.subindex)

    def close(self) -> None:
        """Stop heartbeat and the receive thread (the bus is the caller's to shut down)."""
        self.stop_heartbeat()
        if self._own_receiver:
            self._receiver.stop()
        else:
            self._receiver.remove(self.link)
