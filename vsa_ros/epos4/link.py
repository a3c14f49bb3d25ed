"""The master's end of a bus as frames, (COB-ID, data), and one receive thread for every
bus of a process. No ROS.

A bus whose frames are Linux ``struct can_frame`` packets on a socket (the emulator's
``vsa_socket`` bus) is read and written raw: a precompiled struct, no python-can message
per frame, and every bus of the process watched by one thread that sleeps until a frame
comes. Any other python-can bus (socketcan, pcan, the in-process ``virtual`` one) goes
through python-can's messages and a `can.Notifier` of its own: the master's code above is
the same either way.
"""

from __future__ import annotations

from collections.abc import Callable
import selectors
import socket
import struct
import threading
import time

import can

from vsa_ros.epos4.socket_bus import EFF, ERR, FRAME, RTR, SocketBus

__all__ = ['FrameHandler', 'FrameLink', 'FrameReceiver', 'frame_link', 'SendFailure',
           'SocketFrameLink']

#: (COB-ID, data, monotonic time of receipt).
FrameHandler = Callable[[int, bytes, float], None]
#: The error a cyclic send raises for the bus's own (`FrameLink.prepare`).
SendFailure = Callable[[can.CanError], Exception]
#: The most frames read from one bus at a wake before the other buses get their turn.
_BURST = 64
#: How often a bus whose far end went away is opened again [s] (an emulator restarted).
RECONNECT_S = 0.5


class FrameLink:
    """Frames over a python-can bus (`can.Message` per frame).

    Args:
        bus: an open python-can bus (the caller shuts it down).
    """

    def __init__(self, bus: can.BusABC) -> None:
        self.bus = bus
        self.channel = str(getattr(bus, 'channel_info', '') or getattr(bus, 'channel', ''))

    def send(self, cob: int, data: bytes) -> None:
        """Raises can.CanError (the bus's own)."""
        self.bus.send(can.Message(arbitration_id=cob, data=data, is_extended_id=False))

    def prepare(self, cob: int, packing: struct.Struct, failed: SendFailure
                ) -> Callable[..., None]:
        """A sender of one cyclic frame: its values packed by `packing` into a frame made
        once (python-can copies it on send where it must). A can.CanError of the send is
        raised as `failed(error)`: one call per frame, no wrapper around it."""
        msg = can.Message(arbitration_id=cob, data=bytearray(packing.size),
                          is_extended_id=False)
        pack_into, data, send = packing.pack_into, msg.data, self.bus.send

        def send_frame(*values: int) -> None:
            pack_into(data, 0, *values)
            try:
                send(msg)
            except can.CanError as exc:
                raise failed(exc) from exc
        return send_frame

    def fileno(self) -> int | None:
        """A socket of can_frame packets to wait on, or None (frames come by python-can)."""
        return None

    def reconnect(self) -> bool:
        """Open the bus again after its far end went away (False: not now, or never)."""
        return False


class SocketFrameLink(FrameLink):
    """Frames as can_frame packets on the bus's own socket."""

    def __init__(self, bus: SocketBus) -> None:
        super().__init__(bus)
        self._socket: socket.socket = bus.socket
        self._pack = FRAME.pack
        self._send_packet = bus.send_packet     # a full queue waited out, errors named
        self._buffer = bytearray(FRAME.size)

    def prepare(self, cob: int, packing: struct.Struct, failed: SendFailure
                ) -> Callable[..., None]:
        """A sender of one cyclic frame: the can_frame packed in place in a buffer made
        once, no object per frame. A send the emulator does not take is raised as
        `failed(can.CanOperationError)`."""
        layout = struct.Struct(f'<IB3x{packing.format[1:]}{8 - packing.size}x')
        buffer = bytearray(FRAME.size)
        pack_into, size, sock = layout.pack_into, packing.size, self._socket
        dontwait, slow = socket.MSG_DONTWAIT, self._send_packet

        def send_frame(*values: int) -> None:
            pack_into(buffer, 0, cob, size, *values)
            try:
                sock.send(buffer, dontwait)
            except OSError:                     # its queue full: waited out, or named
                try:
                    slow(buffer)
                except can.CanError as exc:
                    raise failed(exc) from exc
        return send_frame

    def send(self, cob: int, data: bytes) -> None:
        """Raises can.CanOperationError: the emulator is gone or does not read."""
        self._send_packet(self._pack(cob, len(data), data))

    def reconnect(self) -> bool:
        """The emulator restarted: the same socket (its descriptor) on a new connection."""
        return self.bus.reconnect()

    def fileno(self) -> int | None:
        return self._socket.fileno()

    def read_into(self, handler: FrameHandler) -> bool:
        """Every frame queued now (at most a burst) to `handler`; False once the other end
        has closed (the sends then say so, naming the bus)."""
        sock, buffer, unpack = self._socket, self._buffer, FRAME.unpack_from
        now = time.monotonic()
        for _ in range(_BURST):
            try:
                n = sock.recv_into(buffer, FRAME.size, socket.MSG_DONTWAIT)
            except BlockingIOError:
                return True
            except OSError:
                return False
            if n == 0:
                return False
            if n != FRAME.size:
                continue
            can_id, length, data = unpack(buffer)
            if can_id & (RTR | ERR | EFF):
                continue                       # not a CANopen frame of ours
            handler(can_id, data[:length], now)
        return True


def frame_link(bus: can.BusABC) -> FrameLink:
    """The raw link where the bus is a socket of can_frame packets, else python-can's."""
    return SocketFrameLink(bus) if isinstance(bus, SocketBus) else FrameLink(bus)


class FrameReceiver:
    """One thread that hands every frame of its socket links to their handlers, woken by
    frames only (selectors); links without a socket get a `can.Notifier` each."""

    def __init__(self) -> None:
        self._selector = selectors.DefaultSelector()
        self._notifiers: dict[FrameLink, can.Notifier] = {}
        self._lock = threading.Lock()
        self._wake_r, self._wake_w = socket.socketpair()
        self._wake_r.setblocking(False)
        self._selector.register(self._wake_r, selectors.EVENT_READ, None)
        self._thread: threading.Thread | None = None
        self._running = False
        self._lost: dict[FrameLink, FrameHandler] = {}   # far end gone: retried
        self._retried_at = 0.0

    def add(self, link: FrameLink, handler: FrameHandler) -> None:
        """Deliver `link`'s frames to `handler` (from the receive thread) from now on."""
        if link.fileno() is None:
            def on_message(msg: can.Message) -> None:
                if not (msg.is_error_frame or msg.is_remote_frame or msg.is_extended_id):
                    handler(msg.arbitration_id, bytes(msg.data), time.monotonic())
            self._notifiers[link] = can.Notifier(link.bus, [on_message], timeout=0.05)
            return
        with self._lock:
            self._selector.register(link.fileno(), selectors.EVENT_READ, (link, handler))
            if self._thread is None:
                self._running = True
                self._thread = threading.Thread(target=self._run, name='epos4-receive',
                                                daemon=True)
                self._thread.start()
        self._wake()

    @property
    def disconnected(self) -> list[str]:
        """The channels of links whose far end went away and has not come back."""
        with self._lock:
            return [link.channel for link in self._lost]

    def remove(self, link: FrameLink) -> None:
        """No more frames from `link` (returns once the thread no longer reads it)."""
        notifier = self._notifiers.pop(link, None)
        if notifier is not None:
            notifier.stop()
            return
        with self._lock:
            self._lost.pop(link, None)
            try:
                self._selector.unregister(link.fileno())
            except (KeyError, ValueError, OSError):
                pass

    def stop(self) -> None:
        for link in list(self._notifiers):
            self.remove(link)
        self._running = False
        self._wake()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=1.0)
        self._selector.close()
        self._wake_r.close()
        self._wake_w.close()

    def _wake(self) -> None:
        try:
            self._wake_w.send(b'x')
        except OSError:
            pass

    def _run(self) -> None:
        while self._running:
            events = self._selector.select(RECONNECT_S if self._lost else 1.0)
            with self._lock:
                for key, _ in events:
                    if key.data is None:
                        try:
                            while self._wake_r.recv(64):
                                pass
                        except BlockingIOError:
                            pass
                        continue
                    link, handler = key.data
                    if not link.read_into(handler):
                        self._selector.unregister(key.fd)   # its sends say why, named
                        self._lost[link] = handler
                if self._lost and time.monotonic() - self._retried_at >= RECONNECT_S:
                    self._retried_at = time.monotonic()
                    self._reconnect()

    def _reconnect(self) -> None:
        """Links whose far end went away, opened again where it is back (under the lock)."""
        for link, handler in list(self._lost.items()):
            if link.reconnect():
                del self._lost[link]
                self._selector.register(link.fileno(), selectors.EVENT_READ, (link, handler))
