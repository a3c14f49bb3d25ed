"""Append-only recovery journal written beside a bag while it is recorded.

rosbags writes metadata.yaml (and, for MCAP, the summary) only at close, so a recorder
killed with SIGKILL or by a power cut leaves a bag nobody can open. Every message is also
appended here, flushed to the OS at least every `FLUSH_PERIOD_S` and fsync'ed every
`SYNC_PERIOD_S`; `vsa-bag repair` rebuilds the bag from it. A torn last record (the
process died mid-write) is ignored.

Record: kind (u8) | length (u32 LE) | payload. Kind 1, a connection: JSON
{id, topic, msgtype, qos}. Kind 2, a message: connection id (u16) | timestamp ns (i64) | CDR.
"""

from __future__ import annotations

from collections.abc import Iterator
import dataclasses
import json
import os
from pathlib import Path
import struct
import time

__all__ = ['JournalWriter', 'JournalConnection', 'read_journal', 'JOURNAL_NAME']

JOURNAL_NAME = 'recording.journal'
_HEADER = struct.Struct('<BI')
_MESSAGE = struct.Struct('<Hq')
_CONNECTION, _MSG = 1, 2


@dataclasses.dataclass(frozen=True)
class JournalConnection:
    id: int
    topic: str
    msgtype: str
    qos: str


class JournalWriter:
    """Buffered append-only journal.

    Args:
        path: the journal file (created; must not exist).
        clock: monotonic time source [s] (injectable for tests).
    """

    FLUSH_PERIOD_S = 0.2
    SYNC_PERIOD_S = 1.0
    FLUSH_BYTES = 1 << 16

    def __init__(self, path: Path, clock=time.monotonic) -> None:
        self.path = path
        self._fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        self._buffer = bytearray()
        self._clock = clock
        self._flushed_at = self._synced_at = clock()

    def add_connection(self, connection: JournalConnection) -> None:
        payload = json.dumps(dataclasses.asdict(connection)).encode()
        self._buffer += _HEADER.pack(_CONNECTION, len(payload)) + payload
        self.flush(sync=True)

    def write(self, connection_id: int, timestamp_ns: int, data: bytes | memoryview) -> None:
        self._buffer += _HEADER.pack(_MSG, _MESSAGE.size + len(data))
        self._buffer += _MESSAGE.pack(connection_id, timestamp_ns)
        self._buffer += data
        now = self._clock()
        if len(self._buffer) >= self.FLUSH_BYTES or now - self._flushed_at >= self.FLUSH_PERIOD_S:
            self.flush(sync=now - self._synced_at >= self.SYNC_PERIOD_S)

    def flush(self, sync: bool = False) -> None:
        """Hand the buffer to the OS (survives the process); `sync` also survives power loss.

        Raises:
            OSError: the disk is full or the file went away.
        """
        pending, self._buffer = bytes(self._buffer), bytearray()
        while pending:
            written = os.write(self._fd, pending)
            pending = pending[written:]
        self._flushed_at = self._clock()
        if sync:
            os.fsync(self._fd)
            self._synced_at = self._flushed_at

    def close(self) -> None:
        try:
            self.flush(sync=True)
        finally:
            os.close(self._fd)


def read_journal(path: Path) -> Iterator[JournalConnection | tuple[int, int, bytes]]:
    """Connections and (connection id, timestamp ns, data) messages, in file order.

    Stops quietly at a torn final record.
    """
    data = path.read_bytes()
    offset = 0
    while offset + _HEADER.size <= len(data):
        kind, length = _HEADER.unpack_from(data, offset)
        start = offset + _HEADER.size
        if start + length > len(data):
            return                                   # torn tail: the writer died here
        payload = data[start:start + length]
        offset = start + length
        if kind == _CONNECTION:
            yield JournalConnection(**json.loads(payload))
        elif kind == _MSG:
            cid, stamp = _MESSAGE.unpack_from(payload)
            yield cid, stamp, bytes(payload[_MESSAGE.size:])
        else:
            return                                   # garbage: stop at the last good record
