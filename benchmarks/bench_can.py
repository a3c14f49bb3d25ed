"""CAN benchmark: frames and bits per cycle for 2 drives in CSP, bus load, and the cycle
rate / jitter the driver sustains against two VirtualEpos4 in one process.

Last line: one JSON object (bus_load_1khz_pct, bus_load_500hz_pct, cycle_hz, jitter_ms_p99).
"""

from __future__ import annotations

import json
import time

import can

from vsa_ros.epos4 import DriveConfig, Epos4Bus, VirtualEpos4
from vsa_ros.epos4.busload import bus_load_pct, cycle_bits, frame_bits

SECONDS = 4.0


def measure(cycle_hz: float) -> tuple[float, float, float]:
    channel = f'bench_can_{time.monotonic_ns()}'
    buses = [can.Bus(interface='virtual', channel=channel) for _ in range(4)]
    drives = [VirtualEpos4(buses[i], i + 1) for i in range(2)]
    for d in drives:
        d.start()
    bus = Epos4Bus(buses[2], [DriveConfig(1, 'motor_upper'), DriveConfig(2, 'motor_lower')],
                   cycle_hz=cycle_hz)
    bus.start()
    for d in bus.drives.values():
        d.enable()
    monitor = buses[3]
    while monitor.recv(0) is not None:
        pass
    bus.record_timing = True
    frames, start = 0, time.monotonic()
    while time.monotonic() - start < SECONDS:
        t = time.monotonic() - start
        for d in bus.drives.values():
            d.set_target(0.5 + 0.5 * (t % 1.0))       # a CSP stream
        while monitor.recv(0) is not None:
            frames += 1
        time.sleep(0.002)
    bus.record_timing = False
    rate, jitter = bus.timing()
    cycles = len(bus.cycle_periods_s)
    bus.close()
    for d in drives:
        d.stop()
    for b in buses:
        b.shutdown()
    return rate, jitter, frames / max(cycles, 1)


def main() -> None:
    worst, nominal = cycle_bits(2), cycle_bits(2, worst_case=False)
    print(f'per CSP cycle, 2 drives: SYNC + 2 RPDO1 (6 B) + 2 TPDO1 (6 B) + 2 TPDO2 (8 B) every '
          f'10th = 5.2 frames, {nominal:.0f} bits nominal, {worst:.0f} bits worst-case stuffing '
          f'(8-byte frame {frame_bits(8)} bits)')
    load_1k, load_500 = bus_load_pct(worst, 1000), bus_load_pct(worst, 500)
    print(f'bus load at 1 Mbit/s (worst case): {load_1k:.1f} % at 1 kHz, {load_500:.1f} % at '
          f'500 Hz; at 500 kbit/s: {bus_load_pct(worst, 1000, 5e5):.0f} % at 1 kHz')
    rate, jitter, frames = measure(1000.0)
    print(f'driver cycle against 2 VirtualEpos4 in one process (1 kHz asked): {rate:.0f} Hz, '
          f'jitter p99 {jitter:.3f} ms, {frames:.2f} frames seen per cycle')
    print(json.dumps({'bus_load_1khz_pct': round(load_1k, 1),
                      'bus_load_500hz_pct': round(load_500, 1),
                      'cycle_hz': round(rate, 1), 'jitter_ms_p99': round(jitter, 3)}))


if __name__ == '__main__':
    main()
