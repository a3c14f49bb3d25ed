"""A Foxglove WebSocket protocol client for the tests, written from the protocol, not the SDK.

Speaks subprotocol ``foxglove.sdk.v1`` over the `websockets` library: JSON text frames for
serverInfo / advertise / advertiseServices / status / serviceCallFailure, binary frames for
message data (opcode 1), service responses (3); sends subscribe, advertise, client message
data (binary opcode 1) and service call requests (binary opcode 2).
"""

from __future__ import annotations

import json
import queue
import socket
import struct
import threading
import time

from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

SUBPROTOCOL = 'foxglove.sdk.v1'


class FoxgloveClient:
    def __init__(self, url: str, timeout: float = 10.0) -> None:
        # Entered by hand: the connection lives as long as this client.
        self.ws = connect(url, subprotocols=[SUBPROTOCOL], open_timeout=timeout).__enter__()
        self.server_info: dict | None = None
        self.channels: dict[str, dict] = {}          # topic -> advertised channel
        self.services: dict[str, dict] = {}          # name -> advertised service
        self.statuses: list[dict] = []
        self.messages: dict[int, queue.Queue] = {}    # subscription id -> (time, bytes)
        self.responses: queue.Queue = queue.Queue()
        self._lock = threading.Lock()
        self._next_sub = 1
        self._next_channel = 1
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        try:
            while True:
                frame = self.ws.recv()
                received = time.monotonic()
                if isinstance(frame, str):
                    self._on_text(json.loads(frame))
                elif frame[0] == 0x01:
                    sub_id, _stamp = struct.unpack_from('<IQ', frame, 1)
                    self.messages.setdefault(sub_id, queue.Queue()).put((received, frame[13:]))
                elif frame[0] == 0x03:
                    service_id, call_id, n = struct.unpack_from('<III', frame, 1)
                    encoding = frame[13:13 + n].decode()
                    self.responses.put(('ok', call_id, encoding, frame[13 + n:]))
        except ConnectionClosed:
            pass

    def _on_text(self, msg: dict) -> None:
        op = msg['op']
        with self._lock:
            if op == 'serverInfo':
                self.server_info = msg
            elif op == 'advertise':
                self.channels.update({c['topic']: c for c in msg['channels']})
            elif op == 'advertiseServices':
                self.services.update({s['name']: s for s in msg['services']})
            elif op == 'status':
                self.statuses.append(msg)
            elif op == 'serviceCallFailure':
                self.responses.put(('failure', msg['callId'], '', msg['message']))

    # -- waiting ------------------------------------------------------------------------
    def wait_for(self, predicate, timeout: float = 10.0) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self._lock:
                if predicate(self):
                    return True
            time.sleep(0.02)
        return False

    def status_containing(self, text: str, timeout: float = 5.0) -> dict | None:
        found: list[dict] = []

        def has(c):
            found[:] = [s for s in c.statuses if text in s['message']]
            return bool(found)
        return found[0] if self.wait_for(has, timeout) else None

    # -- sending ------------------------------------------------------------------------
    def subscribe(self, topic: str) -> int:
        sub_id, self._next_sub = self._next_sub, self._next_sub + 1
        self.messages.setdefault(sub_id, queue.Queue())
        self.ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
            {'id': sub_id, 'channelId': self.channels[topic]['id']}]}))
        return sub_id

    def unsubscribe(self, sub_id: int) -> None:
        self.ws.send(json.dumps({'op': 'unsubscribe', 'subscriptionIds': [sub_id]}))

    def next_message(self, sub_id: int, timeout: float = 5.0) -> tuple[float, bytes]:
        return self.messages[sub_id].get(timeout=timeout)

    def advertise(self, topic: str, encoding: str, schema_name: str) -> int:
        channel_id, self._next_channel = self._next_channel, self._next_channel + 1
        self.ws.send(json.dumps({'op': 'advertise', 'channels': [
            {'id': channel_id, 'topic': topic, 'encoding': encoding,
             'schemaName': schema_name}]}))
        return channel_id

    def publish(self, channel_id: int, payload: bytes) -> None:
        self.ws.send(b'\x01' + struct.pack('<I', channel_id) + payload)

    def call_service(self, name: str, payload: bytes, encoding: str = 'cdr',
                     call_id: int = 1, timeout: float = 10.0) -> tuple[str, bytes | str]:
        service_id = self.services[name]['id']
        self.ws.send(b'\x02' + struct.pack('<III', service_id, call_id, len(encoding))
                     + encoding.encode() + payload)
        while True:
            kind, cid, _encoding, body = self.responses.get(timeout=timeout)
            if cid == call_id:
                return kind, body

    def close(self) -> None:
        self.ws.close()
        self._reader.join(timeout=5.0)


def free_port() -> int:
    """A TCP port nobody listens on now (for a bridge to be started on)."""
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def connect_when_listening(port: int, timeout_s: float = 30.0) -> FoxgloveClient | None:
    """A client of the bridge on `port` once it listens (None if it never does)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            return FoxgloveClient(f'ws://127.0.0.1:{port}')
        except OSError:
            time.sleep(0.3)
    return None
