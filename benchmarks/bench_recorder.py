"""Recorder benchmark: lossless message rate from another process, CPU, bag bytes/message.

The recorder runs as its own process (``python -m vsa_ros.nodes.entry recorder``) recording
four Float64 topics; this process publishes to them at increasing aggregate rates for a
few seconds each, then stops the recorder with SIGINT and counts what is in the bag.
The rate reached is what the publisher really sent per second of the wall (its loop may
fall short of the rate asked on a busy machine); the recorder is lossless at a rate when
every message sent is in the bag.
Last line: one JSON object (recorder_msgs_per_s_lossless_reached: the highest rate reached
with nothing lost [msg/s], recorder_msgs_per_s_asked: the rate asked of that run [msg/s],
cpu_pct_per_1k_msgs, bytes_per_msg, machine_busy_pct: the other processes' CPU before the
run).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import tempfile
import time

from _cpu import load_line, machine_busy_pct
import psutil

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(200 + os.getpid() % 30))

import rclpy  # noqa: E402
from rosbags.rosbag2 import Reader  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402

TOPICS = [f'bench/t{i}' for i in range(4)]
RATES = (1000, 2500, 5000, 7500, 10000)
SECONDS = 3.0


def run(rate: int, out: Path, node) -> tuple[int, float, int, float, int]:
    """One run at `rate` asked: (sent, rate reached [msg/s], in the bag, recorder CPU [%],
    bag bytes)."""
    proc = subprocess.Popen(
        [sys.executable, '-m', 'vsa_ros.nodes.entry', 'recorder', '--ros-args', '-p',
         f'output_dir:={out}', '-p', f'experiment:=rate{rate}', '-p',
         'topics:=[' + ','.join(f'/{t}' for t in TOPICS) + ']', '-p',
         'discovery_period_s:=0.1'], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    pubs = [node.create_publisher(Float64, '/' + t, 1000) for t in TOPICS]
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline and any(p.get_subscription_count() == 0 for p in pubs):
        time.sleep(0.05)
    time.sleep(0.5)
    recorder = psutil.Process(proc.pid)
    recorder.cpu_percent()
    n, start = int(rate * SECONDS), time.perf_counter()
    for i in range(n):
        pubs[i % len(pubs)].publish(Float64(data=float(i)))
        lag = start + (i + 1) / rate - time.perf_counter()
        if lag > 0:
            time.sleep(lag)
    elapsed = time.perf_counter() - start
    cpu = recorder.cpu_percent()
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=30)
    for p in pubs:
        node.destroy_publisher(p)
    bag = next(out.glob(f'*_rate{rate}'))
    with Reader(bag) as reader:
        count = reader.message_count
    size = sum(f.stat().st_size for f in bag.iterdir() if f.is_file())
    return n, n / elapsed, count, cpu * SECONDS / elapsed if elapsed > SECONDS else cpu, size


def main() -> None:
    busy = machine_busy_pct()
    print(load_line(busy))
    rclpy.init()
    node = rclpy.create_node('bench_publisher')
    best, asked, cpu_per_1k, bytes_per_msg = 0.0, 0, float('nan'), float('nan')
    with tempfile.TemporaryDirectory() as tmp:
        for rate in RATES:
            sent, reached, got, cpu, size = run(rate, Path(tmp), node)
            lossless = got == sent
            print(f'{rate:6d} msg/s asked, {reached:7.0f} reached: sent {sent}, in bag {got} '
                  f'({"lossless" if lossless else f"lost {sent - got}"}), recorder CPU {cpu:.0f} %'
                  f', {size / max(got, 1):.1f} bytes/msg')
            if not lossless:
                break
            if reached > best:
                best, asked = reached, rate
                cpu_per_1k, bytes_per_msg = cpu / (reached / 1000), size / got
    node.destroy_node()
    rclpy.try_shutdown()
    print(json.dumps({'recorder_msgs_per_s_lossless_reached': round(best),
                      'recorder_msgs_per_s_asked': asked,
                      'cpu_pct_per_1k_msgs': round(cpu_per_1k, 2),
                      'bytes_per_msg': round(bytes_per_msg, 1),
                      'machine_busy_pct': round(busy, 1)}))


if __name__ == '__main__':
    main()
