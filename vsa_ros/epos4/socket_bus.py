"""A CAN bus between processes of one machine: python-can's interface ``vsa_socket`` over a
unix seqpacket socket to the emulator (`epos4.emulator`) that serves the bus. No ROS.

python-can's ``virtual`` interface connects bus objects of one process only, and this
machine has no vcan. Each packet is one Linux ``struct can_frame`` (16 bytes: the CAN id
with its flag bits, the length, the data), as a SocketCAN socket reads and writes it: the
driver's code is the same over socketcan and here. The emulator is the medium: it hands
each frame a client sends to the drives of that bus and to every other client (a master,
a listener), and each frame of its drives to every client.
"""

from __future__ import annotations

import os
import select
import socket
import struct
import time

import can

__all__ = ['SocketBus', 'pack_frame', 'unpack_frame', 'FRAME', 'EFF', 'RTR', 'ERR']

#: struct can_frame: can_id (u32: EFF 0x80000000, RTR 0x40000000, ERR 0x20000000), len,
#: 3 bytes of padding, 8 of data.
FRAME = struct.Struct('<IB3x8s')
EFF, RTR, ERR = 0x80000000, 0x40000000, 0x20000000


def pack_frame(msg: can.Message) -> bytes:
    """One python-can message as a can_frame."""
    can_id = msg.arbitration_id | (EFF if msg.is_extended_id else 0) | \
        (RTR if msg.is_remote_frame else 0) | (ERR if msg.is_error_frame else 0)
    return FRAME.pack(can_id, msg.dlc, bytes(msg.data))


def unpack_frame(packet: bytes, channel: str | None = None) -> can.Message:
    """A can_frame as a python-can message (stamped by the caller's clock: python-can's
    ``timestamp`` is set on receipt)."""
    can_id, length, data = FRAME.unpack(packet)
    extended = bool(can_id & EFF)
    return can.Message(arbitration_id=can_id & (0x1FFFFFFF if extended else 0x7FF),
                       is_extended_id=extended, is_remote_frame=bool(can_id & RTR),
                       is_error_frame=bool(can_id & ERR), dlc=length,
                       data=data[:length], channel=channel, check=False)


class SocketBus(can.BusABC):
    """python-can bus on the emulator's socket for one CAN bus.

    Args:
        channel: the socket's path (what the emulator names the bus by).

    Raises:
        can.CanInitializationError: no emulator serves that path (names it and why).
    """

    SEND_WAIT_S = 0.5

    def __init__(self, channel: str, **kwargs) -> None:
        self._socket = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        try:
            self._socket.connect(channel)
        except OSError as exc:
            self._socket.close()
            raise can.CanInitializationError(
                f'vsa_socket bus {channel}: no emulator serves it ({exc.strerror or exc}); '
                'is the emulator process running?') from exc
        self.channel_info = f'emulated CAN bus {channel}'
        self._channel = channel
        super().__init__(channel=channel, **kwargs)

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        """Queue one frame (`send_packet`)."""
        self.send_packet(pack_frame(msg), timeout)

    def send_packet(self, packet: bytes | bytearray, timeout: float | None = None) -> None:
        """Queue one can_frame packet; waits up to `timeout` (default SEND_WAIT_S) while the
        emulator has not yet read what came before, as a full transmit queue makes a
        SocketCAN sender wait.

        Raises:
            can.CanOperationError: the emulator is gone, or still had not read after that.
        """
        wait = self.SEND_WAIT_S if timeout is None else timeout
        deadline = None
        while True:
            try:
                self._socket.send(packet, socket.MSG_DONTWAIT)
                return
            except BlockingIOError:
                now = time.monotonic()
                deadline = now + wait if deadline is None else deadline
                if now >= deadline:
                    raise can.CanOperationError(
                        f'vsa_socket bus {self._channel}: transmit queue full for {wait:g} s '
                        '(the emulator does not read)') from None
                select.select([], [self._socket], [], deadline - now)
            except OSError as exc:
                raise can.CanOperationError(f'vsa_socket bus {self._channel}: the emulator '
                                            f'is gone ({exc.strerror or exc})') from exc

    def _recv_internal(self, timeout: float | None) -> tuple[can.Message | None, bool]:
        try:
            ready, _, _ = select.select([self._socket], [], [], timeout)
            if not ready:
                return None, False
            packet = self._socket.recv(FRAME.size)
        except OSError as exc:
            raise can.CanOperationError(f'vsa_socket bus {self._channel}: {exc}') from exc
        if not packet:
            raise can.CanOperationError(f'vsa_socket bus {self._channel}: the emulator closed '
                                        'the bus')
        msg = unpack_frame(packet, self._channel)
        msg.timestamp = time.time()
        return msg, False

    def reconnect(self) -> bool:
        """Connect again to the emulator at the same path (one that was restarted), keeping
        the socket's file descriptor: whatever holds the socket or waits on it goes on with
        the new connection. False while nothing serves the path."""
        fresh = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        try:
            fresh.connect(self._channel)
            os.dup2(fresh.fileno(), self._socket.fileno())
        except OSError:
            return False
        finally:
            fresh.close()
        return True

    @property
    def socket(self) -> socket.socket:
        """The bus's socket of can_frame packets (the driver's raw link reads it)."""
        return self._socket

    def fileno(self) -> int:
        return self._socket.fileno()

    def shutdown(self) -> None:
        super().shutdown()
        self._socket.close()
