"""Foxglove bridge benchmark: joint_states from publish to a WebSocket client, and the CPU
of the bridge forwarding every topic of the simulated joint to that client.

The joint runs as ``vsa-bringup sim`` in one process, the bridge (``lib/vsa_ros/
foxglove_bridge``) in another, so its CPU is its own; this process is the client (plain
`websockets`, the protocol by hand) subscribed to every channel. Latency = arrival time at
the client − header.stamp of joint_states (pot_sensor stamps it just before publishing;
same machine, same clock: the joint runs with --wall-clock). Goals: latency median ≤ 5 ms,
CPU ≤ 15 % of one core. The bridge takes the messages in a forwarder thread of its own
(nodes/_forwarder.py), not through the executor.
Last line: one JSON object (bridge_latency_ms_median, bridge_latency_ms_p99,
bridge_cpu_pct, bridge_messages_per_s).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import signal
import socket
import struct
import subprocess
import sys
import threading
import time

import numpy as np
import psutil
from websockets.sync.client import connect

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(100 + os.getpid() % 50))

NS = 'bench_live'
MEASURE_S = 10.0
PREFIX = Path(sys.prefix)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


class _Client:
    """Subscribes to every advertised channel; keeps joint_states latencies."""

    def __init__(self, url: str) -> None:
        deadline = time.monotonic() + 30
        while True:
            try:
                self.ws = connect(url, subprotocols=['foxglove.sdk.v1']).__enter__()
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.3)
        self.channels: dict[int, str] = {}
        self.latencies_ms: list[float] = []
        self.count = 0
        self.measuring = False
        self._subscribed: set[int] = set()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        try:
            while True:
                frame = self.ws.recv()
                now = time.time()
                if isinstance(frame, str):
                    msg = json.loads(frame)
                    if msg['op'] == 'advertise':
                        self._subscribe(msg['channels'])
                elif frame[0] == 0x01 and self.measuring:
                    self.count += 1
                    sub_id = struct.unpack_from('<I', frame, 1)[0]
                    if self.channels.get(sub_id) == f'/{NS}/joint_states':
                        sec, nsec = struct.unpack_from('<iI', frame, 13 + 4)
                        self.latencies_ms.append((now - (sec + nsec * 1e-9)) * 1e3)
        except Exception:      # noqa: BLE001 - the connection closes at the end
            pass

    def _subscribe(self, channels: list[dict]) -> None:
        subs = []
        for ch in channels:
            if ch['id'] not in self._subscribed:
                self._subscribed.add(ch['id'])
                self.channels[ch['id']] = ch['topic']      # subscription id = channel id
                subs.append({'id': ch['id'], 'channelId': ch['id']})
        if subs:
            self.ws.send(json.dumps({'op': 'subscribe', 'subscriptions': subs}))


def main() -> None:
    port = _free_port()
    # On the wall clock: the latency is the client's wall time minus the header stamp.
    joint = subprocess.Popen([str(PREFIX / 'bin/vsa-bringup'), 'sim', '--namespace', NS,
                              '--wall-clock'],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    bridge = subprocess.Popen([str(PREFIX / 'lib/vsa_ros/foxglove_bridge'), '--ros-args',
                               '-r', f'__ns:=/{NS}', '-p', f'port:={port}'],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        client = _Client(f'ws://127.0.0.1:{port}')
        time.sleep(4.0)                                   # discovery, all channels subscribed
        process = psutil.Process(bridge.pid)
        process.cpu_percent()
        client.measuring = True
        time.sleep(MEASURE_S)
        cpu = process.cpu_percent()
        client.measuring = False
        lat = np.array(client.latencies_ms)
        figures = {
            'bridge_latency_ms_median': round(float(np.median(lat)), 3),
            'bridge_latency_ms_p99': round(float(np.percentile(lat, 99)), 3),
            'bridge_cpu_pct': round(cpu, 1),
            'bridge_messages_per_s': round(client.count / MEASURE_S, 1),
        }
        print(f'{len(client.channels)} channels subscribed, {len(lat)} joint_states samples')
        print(f'latency median {figures["bridge_latency_ms_median"]} ms '
              f'(goal <= 5), p99 {figures["bridge_latency_ms_p99"]} ms; '
              f'bridge CPU {figures["bridge_cpu_pct"]} % of one core (goal <= 15) for '
              f'{figures["bridge_messages_per_s"]} messages/s')
        client.ws.close()
    finally:
        for proc in (bridge, joint):
            proc.send_signal(signal.SIGINT)
        for proc in (bridge, joint):
            proc.wait(timeout=30)
    print(json.dumps(figures))


if __name__ == '__main__':
    main()
