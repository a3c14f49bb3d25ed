"""Every emulated bus of a process in one reactor: the `VirtualEpos4` drives of each bus
served from one thread, woken by frames (a SYNC, the RPDOs before it) and otherwise every
`VirtualEpos4.IDLE_WAKE_S` for the drives' timers. No per-bus thread, no polling. No ROS.

Each bus is a unix seqpacket socket the emulator listens on (`socket_bus`: python-can's
``vsa_socket`` interface connects to it): the emulator is that bus's medium, handing every
frame a client sends to the bus's drives and to its other clients, and every frame of its
drives to all clients. The drives are the same `VirtualEpos4` as on python-can's virtual
bus, with every wire rule and the OD audit.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
import dataclasses
import os
from pathlib import Path
import selectors
import socket
import threading
import time

from vsa_ros.epos4.socket_bus import ERR, FRAME
from vsa_ros.epos4.virtual_drive import addressed_drive, dispatch_frame, VirtualEpos4

__all__ = ['BusSpec', 'Emulator']


@dataclasses.dataclass(frozen=True)
class BusSpec:
    """One emulated bus: its name, the socket path it is served on, and its drives as
    (node id, encoder lines per turn)."""

    name: str
    path: str
    drives: tuple[tuple[int, int], ...]


class _Hub:
    """One bus: its listening socket, the clients connected, its drives. The drives send
    through it (it is their `bus`)."""

    def __init__(self, spec: BusSpec) -> None:
        self.spec = spec
        path = Path(spec.path)
        if path.exists():
            path.unlink()                    # a socket left by an emulator that died
        self.listener = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        self.listener.bind(spec.path)
        self.listener.listen(8)
        self.listener.setblocking(False)
        self.clients: list[socket.socket] = []
        self.drives = {node: VirtualEpos4(self, node, encoder_pulses=pulses)
                       for node, pulses in spec.drives}
        self.drive_list = list(self.drives.values())
        self.stepped_at = 0.0
        self._pack = FRAME.pack

    def send_frame(self, cob: int, data: bytes) -> None:
        """A drive's frame to every client, without a message object (`VirtualEpos4`)."""
        self.broadcast(self._pack(cob, len(data), data), None)

    def broadcast(self, packet: bytes, sender: socket.socket | None) -> None:
        for client in self.clients:
            if client is not sender:
                try:
                    client.send(packet)
                except BlockingIOError:
                    pass                     # a listener that does not read loses frames
                except OSError:
                    pass                     # gone: the selector drops it on its EOF

    def close(self) -> None:
        for client in self.clients:
            client.close()
        self.listener.close()
        try:
            os.unlink(self.spec.path)
        except FileNotFoundError:
            pass


#: A client's queue of frames from its bus [bytes of socket buffer; a 16-byte frame takes
#: about 1 kB of it]: a master that has not read for a while (a starved machine) still
#: finds every frame, as a SocketCAN receive queue holds them.
CLIENT_QUEUE_BYTES = 4 << 20
_SO_SNDBUFFORCE_LINUX = 32               # (not in Python's socket module)


def _deep_send_queue(client: socket.socket) -> None:
    for option in (getattr(socket, 'SO_SNDBUFFORCE', _SO_SNDBUFFORCE_LINUX), socket.SO_SNDBUF):
        try:
            client.setsockopt(socket.SOL_SOCKET, option, CLIENT_QUEUE_BYTES)
            return
        except OSError:
            pass                              # SO_SNDBUFFORCE needs CAP_NET_ADMIN


class Emulator:
    """The reactor over every bus of `buses`.

    Args:
        buses: one BusSpec per bus.
        on_tick: called with the time (time.monotonic) at most every `tick_s`, from the
            reactor's thread, whenever it wakes (a plant link exchanging motor positions,
            loads and analog inputs with the drives).
        tick_s: see on_tick.
    """

    def __init__(self, buses: Sequence[BusSpec],
                 on_tick: Callable[[float], None] | None = None, tick_s: float = 0.001) -> None:
        self._hubs = [_Hub(spec) for spec in buses]
        self.buses = {hub.spec.name: hub.drives for hub in self._hubs}
        self.on_tick, self._tick_s, self._ticked = on_tick, tick_s, 0.0
        self._selector = selectors.DefaultSelector()
        for hub in self._hubs:
            self._selector.register(hub.listener, selectors.EVENT_READ, (hub, None))
        self._wake_r, self._wake_w = socket.socketpair()
        self._wake_r.setblocking(False)
        self._selector.register(self._wake_r, selectors.EVENT_READ, (None, None))
        self._running = False
        self._thread: threading.Thread | None = None
        self.frames_in = 0                   # frames clients sent, every bus
        self.bad_packets = 0                 # packets that were not a can_frame

    @property
    def drives(self) -> list[VirtualEpos4]:
        return [d for hub in self._hubs for d in hub.drive_list]

    def clients(self, bus: str) -> int:
        """How many clients are connected to a bus now."""
        return next(len(h.clients) for h in self._hubs if h.spec.name == bus)

    def power_on(self) -> None:
        """Every drive's boot-up frame (no client hears it unless connected before)."""
        for drive in self.drives:
            drive.power_on()

    def start(self) -> None:
        """Power on and serve in a thread of its own."""
        self.power_on()
        self._running = True
        self._thread = threading.Thread(target=self.run, name='epos4-emulator', daemon=True)
        self._thread.start()

    def request_stop(self) -> None:
        """End `run` at its next wake, which this brings about (a signal handler may call
        it)."""
        self._running = False
        try:
            self._wake_w.send(b'x')
        except OSError:
            pass

    def stop_on_eof(self, stream) -> None:
        """End `run` when `stream` (a pipe from a parent process) reaches its end."""
        self._selector.register(stream, selectors.EVENT_READ, (False, None))

    def stop(self) -> None:
        self.request_stop()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        self.close()

    def close(self) -> None:
        for hub in self._hubs:
            hub.close()
        self._selector.close()
        self._wake_r.close()
        self._wake_w.close()

    def run(self) -> None:
        """Serve until `stop` / `request_stop` (or the end of a `stop_on_eof` stream)."""
        self._running = True
        idle = VirtualEpos4.IDLE_WAKE_S
        while self._running:
            events = self._selector.select(idle)
            now = time.monotonic()
            for key, _ in events:
                hub, client = key.data
                if hub is False:
                    if not os.read(key.fd, 4096):
                        self._running = False
                elif hub is None:
                    self._drain_wake()
                elif client is None:
                    self._accept(hub)
                else:
                    self._serve(hub, client)
            for hub in self._hubs:
                if now - hub.stepped_at >= idle:     # the drives' timers, frames or not
                    dispatch_frame(hub.drives, hub.drive_list, None, b'', now)
                    hub.stepped_at = now
            if self.on_tick is not None and now - self._ticked >= self._tick_s:
                self._ticked = now
                self.on_tick(now)

    def _drain_wake(self) -> None:
        try:
            while self._wake_r.recv(64):
                pass
        except BlockingIOError:
            pass

    def _accept(self, hub: _Hub) -> None:
        try:
            client, _ = hub.listener.accept()
        except BlockingIOError:
            return
        client.setblocking(False)
        _deep_send_queue(client)
        hub.clients.append(client)
        self._selector.register(client, selectors.EVENT_READ, (hub, client))

    def _serve(self, hub: _Hub, client: socket.socket) -> None:
        """Every frame the client has sent so far (a cycle's RPDOs and SYNC together), each
        at the time it is read: after a stall (a starved machine, a drive held up) the
        frames queued meanwhile are not dated to before it."""
        unpack, clock = FRAME.unpack, time.monotonic
        while True:
            try:
                packet = client.recv(FRAME.size)
                now = clock()
            except BlockingIOError:
                return
            except OSError:
                packet = b''
            if not packet:
                self._selector.unregister(client)
                hub.clients.remove(client)
                client.close()
                return
            if len(packet) != FRAME.size:
                self.bad_packets += 1            # not a can_frame: no drive sees it
                continue
            self.frames_in += 1
            if len(hub.clients) > 1:
                hub.broadcast(packet, client)
            can_id, length, data = unpack(packet)
            if can_id & ERR:
                continue                         # an error frame: no drive reads it
            cob = can_id & 0x1FFFFFFF
            target = addressed_drive(hub.drives, cob)
            if target is not None:               # one node's frame (an RPDO, an SDO)
                target.handle_frame(cob, data[:length], now)
            else:                                # a SYNC, NMT, the master's heartbeat
                dispatch_frame(hub.drives, hub.drive_list, cob, data[:length], now)
                hub.stepped_at = now
