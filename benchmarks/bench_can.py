"""CAN benchmark: frames and bits per cycle for 2 drives in CSP, bus load, and the cycle
rate / jitter the driver sustains against two VirtualEpos4 in one process; then the hand:
18 drives at 1 kHz on the buses the plan needs, emulated in a process of their own (one
reactor for every bus, as `vsa-bringup virtual_can` runs them), every bus cycling.

Keys (last line, one JSON object):
- bus_load_1khz_pct, bus_load_500hz_pct: the formula (`busload.cycle_bits`, worst-case
  stuffing) for the 2-drive bus; bus_load_1khz_pct_measured: the frames a listener really
  saw on that bus during the 1 kHz run, each frame's bits from its length with stuffing
  bounded as in the formula, per second of the run [% of 1 Mbit/s];
  bus_load_1khz_pct_measured_unstuffed the same without stuffing (the lower bound);
- cycle_hz: the cycle rate reached [Hz]; cycle_jitter_us_p99: p99 of |period - 1 ms| [µs];
- hand_cycle_rate_fraction_min: the slowest of the hand's 9 buses, its rate reached over
  its rate asked (a fraction, not Hz), the driver in one process;
  hand_cycle_rate_fraction_min_two_processes: the buses' drivers split over two;
  hand_cycle_jitter_us_p99_max: the worst bus's p99 of |period - 1 ms| [µs];
- hand_emulator_cpu_pct: the emulator process [% of one core]; driver_us_per_drive_cycle:
  the driver's CPU (cycle, receive, heartbeat threads) per drive per cycle [µs];
  hand_rate_hz_held_095: the fastest whole-ms rate every bus holds within 0.95 [Hz];
  virtual_send_us: one python-can virtual-bus send [µs];
- commission_hand_survey_s, commission_hand_s: vsa-commission hand, its survey and all;
- machine_busy_pct: the other processes' CPU before the run [% of one core].
"""

from __future__ import annotations

import dataclasses
import json
import multiprocessing
import os
import threading
import time

from _cpu import load_line, machine_busy_pct, StealMeter
import can
import psutil

from vsa_ros.epos4 import DriveConfig, Epos4Bus, Epos4Network, VirtualEpos4
from vsa_ros.epos4.busload import bus_load_pct, buses_needed, cycle_bits, frame_bits
from vsa_ros.epos4.params import build_bus_configs, epos4_driver_values
from vsa_ros.paths import config_file
from vsa_ros.sim.virtual_buses import VirtualBuses

SECONDS = 4.0


def measure(cycle_hz: float) -> tuple[float, float, float, float, float]:
    """(rate reached [Hz], jitter p99 [ms], frames seen per cycle, bus load seen with
    stuffing bounded and without [% of 1 Mbit/s])."""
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
    frames, bits, bits_unstuffed, start = 0, 0, 0, time.monotonic()
    while time.monotonic() - start < SECONDS:
        t = time.monotonic() - start
        for d in bus.drives.values():
            d.set_target(0.5 + 0.5 * (t % 1.0))       # a CSP stream
        while (msg := monitor.recv(0)) is not None:
            frames += 1
            bits += frame_bits(msg.dlc)
            bits_unstuffed += frame_bits(msg.dlc, worst_case=False)
        time.sleep(0.002)
    seen_s = time.monotonic() - start
    bus.record_timing = False
    rate, jitter = bus.timing()
    cycles = len(bus.cycle_periods_s)
    bus.close()
    for d in drives:
        d.stop()
    for b in buses:
        b.shutdown()
    return rate, jitter, frames / max(cycles, 1), bus_load_pct(bits / seen_s, 1.0), \
        bus_load_pct(bits_unstuffed / seen_s, 1.0)


def _thread_cpu_s() -> dict[int, float]:
    """CPU seconds (user + system) of each thread of this process, by native id."""
    return {t.id: t.user_time + t.system_time for t in psutil.Process().threads()}


def run_buses(plan, seconds: float = SECONDS) -> dict[str, float]:
    """The buses of `plan` against their emulator in a process of its own (`VirtualBuses`,
    as `vsa-bringup virtual_can` runs it), CSP streams on all.

    Returns per-bus cycle rates as fractions of their configured rates, the CPU seconds of
    the emulator process and of the driver (every thread of this process but the main
    one, which only streams the targets), wall time and drive-cycles run."""
    virtual = VirtualBuses(plan, f'bench_can_{os.getpid()}')
    virtual.start()
    buses = [can.Bus(interface=virtual.interface, channel=virtual.channels[c.name])
             for c in plan]
    network = Epos4Network(zip(buses, plan, strict=True))
    try:
        network.start()
        for drive in network.drives.values():
            drive.enable()
        for bus in network.buses.values():
            bus.record_timing = True
        emulator = psutil.Process(virtual.pid)
        main_id = threading.main_thread().native_id
        before, emulator_before = _thread_cpu_s(), sum(emulator.cpu_times()[:2])
        wall = start = time.monotonic()
        while time.monotonic() - start < seconds:
            t = time.monotonic() - start
            for drive in network.drives.values():
                drive.set_target(0.5 + 0.5 * (t % 1.0))
            time.sleep(0.005)
        after, wall = _thread_cpu_s(), time.monotonic() - wall
        emulator_s = sum(emulator.cpu_times()[:2]) - emulator_before
        for bus in network.buses.values():
            bus.record_timing = False
        spent = {tid: after[tid] - before.get(tid, 0.0) for tid in after}
        return {'fractions': [bus.timing()[0] / bus.cycle_hz for bus in network.buses.values()],
                'jitters_ms': [bus.timing()[1] for bus in network.buses.values()],
                'drive_cycles': sum(len(bus.cycle_periods_s) * len(bus.drives)
                                    for bus in network.buses.values()),
                'emulator_cpu_s': emulator_s,
                'driver_cpu_s': sum(v for tid, v in spent.items() if tid != main_id),
                'wall_s': wall}
    finally:
        network.close()
        for bus in buses:
            bus.shutdown()
        virtual.stop()


def _run_group(args):
    names, cycle_hz = args
    plan = _hand_plan(cycle_hz)
    return run_buses([b for b in plan if b.name in names])


def _hand_plan(cycle_hz: float = 1000.0):
    plan = build_bus_configs(epos4_driver_values(config_file('presets/hand_drives.yaml')))
    return [dataclasses.replace(b, cycle_hz=cycle_hz) for b in plan]


def measure_hand(processes: int = 1, cycle_hz: float = 1000.0) -> dict[str, float]:
    """presets/hand_drives.yaml (18 drives, 9 buses), the buses split over `processes`
    processes (each finger's drivers may run in their own: DESIGN §7)."""
    plan = _hand_plan(cycle_hz)
    groups = [[b.name for b in plan[i::processes]] for i in range(processes)]
    if processes == 1:
        results = [run_buses(plan)]
    else:
        with multiprocessing.get_context('spawn').Pool(processes) as pool:
            results = pool.map(_run_group, [(g, cycle_hz) for g in groups])
    fractions = sorted(f for r in results for f in r['fractions'])
    wall = max(r['wall_s'] for r in results)
    driver = sum(r['driver_cpu_s'] for r in results)
    return {'buses': len(plan), 'drives': sum(len(b.drives) for b in plan),
            'cycle_fraction_min': fractions[0],
            'cycle_fraction_median': fractions[len(fractions) // 2],
            'jitter_ms_p99_max': max(j for r in results for j in r['jitters_ms']),
            'emulator_cpu_pct': 100.0 * sum(r['emulator_cpu_s'] for r in results) / wall,
            'driver_cpu_pct': 100.0 * driver / wall,
            'driver_us_per_drive_cycle': 1e6 * driver / sum(r['drive_cycles'] for r in results)}


def virtual_send_us(receivers: int = 1, n: int = 20000) -> float:
    """CPU of one python-can virtual-bus send with `receivers` other bus objects [µs]: the
    emulated transport's share of the driver's figure (a deep copy per receiver)."""
    channel = f'bench_send_{time.monotonic_ns()}'
    buses = [can.Bus(interface='virtual', channel=channel) for _ in range(receivers + 1)]
    msg = can.Message(arbitration_id=0x201, data=bytes(6), is_extended_id=False)
    start = time.thread_time()
    for _ in range(n):
        buses[0].send(msg)
    spent = (time.thread_time() - start) / n * 1e6
    for b in buses:
        b.shutdown()
    return spent


def commission_hand_s() -> tuple[float, float]:
    """vsa-commission hand against the hand on a quasi-static bench (sim/static_bench: 18
    emulated drives on 9 virtual buses, wired as planned): (survey only, everything: survey,
    every motor wound in and back, zeroing, report) [s]."""
    import tempfile

    import yaml

    from vsa_ros.cli.commission import load_plan
    from vsa_ros.cli.commission import main as commission
    from vsa_ros.sim.static_bench import StaticBench
    data = yaml.safe_load(config_file('presets/hand_drives.yaml').read_text())
    tag = f'bench_commission_{time.monotonic_ns()}'
    for name, bus in data['/**/epos4_driver']['ros__parameters']['bus'].items():
        bus.update(interface='virtual', channel=f'{tag}_{name}')
    seconds = []
    with tempfile.TemporaryDirectory() as tmp:
        plan = f'{tmp}/hand_drives.yaml'
        with open(plan, 'w') as out:
            yaml.safe_dump(data, out)
        _, _, buses, hand, wiring, calibrations = load_plan('hand', plan, None)
        bench = StaticBench(hand, buses, wiring, calibrations)
        bench.start()
        try:
            for extra in (['--survey-only'], []):
                start = time.monotonic()
                code = commission(['hand', '--hardware', plan, '--report',
                                   f'{tmp}/report.yaml', *extra])
                seconds.append(time.monotonic() - start)
                if code != 0:
                    raise RuntimeError(f'commissioning a hand wired as planned failed (exit '
                                       f'{code})')
        finally:
            bench.stop()
    return seconds[0], seconds[1]


def main() -> None:
    busy = machine_busy_pct()
    print(load_line(busy))
    steal = StealMeter()
    worst, nominal = cycle_bits(2), cycle_bits(2, worst_case=False)
    print(f'per CSP cycle, 2 drives: SYNC + 2 RPDO1 (6 B) + 2 TPDO1 (6 B) + 2 TPDO2 (8 B) and '
          f'2 TPDO3 (4 B, the current) every 10th = 5.4 frames, {nominal:.0f} bits nominal, '
          f'{worst:.0f} bits worst-case stuffing (8-byte frame {frame_bits(8)} bits)')
    load_1k, load_500 = bus_load_pct(worst, 1000), bus_load_pct(worst, 500)
    print(f'bus load at 1 Mbit/s (worst case): {load_1k:.1f} % at 1 kHz, {load_500:.1f} % at '
          f'500 Hz; at 500 kbit/s: {bus_load_pct(worst, 1000, 5e5):.0f} % at 1 kHz')
    rate, jitter, frames, seen, seen_unstuffed = measure(1000.0)
    print(f'driver cycle against 2 VirtualEpos4 in one process (1 kHz asked): {rate:.0f} Hz, '
          f'jitter p99 {jitter:.3f} ms, {frames:.2f} frames seen per cycle: bus load measured '
          f'{seen:.1f} % (stuffing bounded; {seen_unstuffed:.1f} % unstuffed) against the '
          f"formula's {load_1k:.1f} % at 1 kHz")
    needed = buses_needed(18, 1000.0, 1e6, 70.0)
    print(f'hand: 18 drives at 1 kHz within 70 % need {needed} buses of 1 Mbit/s '
          '(config/presets/hand_drives.yaml)')
    layouts = {}
    for processes in (1, 2):
        hand = layouts[processes] = measure_hand(processes)
        print(f'  {hand["drives"]} drives emulated on {hand["buses"]} buses in a process of '
              f'their own, the driver in {processes} process(es): slowest bus at '
              f'{hand["cycle_fraction_min"]:.3f} of '
              f'1 kHz (median {hand["cycle_fraction_median"]:.3f}, worst p99 jitter '
              f'{1e3 * hand["jitter_ms_p99_max"]:.0f} µs); emulator '
              f'{hand["emulator_cpu_pct"]:.0f} % of a core, driver {hand["driver_cpu_pct"]:.0f} '
              f'% = {hand["driver_us_per_drive_cycle"]:.1f} µs per drive per cycle')
    best = layouts[1]                      # the driver in one process, as vsa-bringup runs it
    held = None
    for hz in (1000.0, 500.0, 250.0, 200.0, 125.0):      # CSP: whole-millisecond periods
        if (layouts[1] if hz == 1000.0 else measure_hand(1, hz))['cycle_fraction_min'] >= 0.95:
            held = hz
            break
    send_us = virtual_send_us()
    print(f'  all 18 hold >= 0.95 of their rate up to {held} Hz (one driver process); '
          f'one python-can virtual send costs {send_us:.1f} µs (a deep copy per receiver), '
          f'about {1.5 * send_us:.0f} µs of the driver figure per drive per cycle (its RPDO '
          'and half a SYNC)')
    survey_s, commission_s = commission_hand_s()
    print(f'vsa-commission hand against its 18 emulated drives (9 buses): survey {survey_s:.1f} '
          f's, all (survey, 18 motors wound in and back, zeroing, report) {commission_s:.1f} s')
    stolen = steal.pct()
    print(f'CPU time the hypervisor gave to others during the run: {stolen:.1f} % '
          '(this VM: 0-3 % on a quiet minute, 13 % on a slow one)')
    print(json.dumps({'bus_load_1khz_pct': round(load_1k, 1),
                      'bus_load_1khz_pct_measured': round(seen, 1),
                      'bus_load_1khz_pct_measured_unstuffed': round(seen_unstuffed, 1),
                      'bus_load_500hz_pct': round(load_500, 1),
                      'cycle_hz': round(rate, 1), 'cycle_jitter_us_p99': round(1e3 * jitter),
                      'hand_buses': needed,
                      'hand_cycle_rate_fraction_min': round(best['cycle_fraction_min'], 3),
                      'hand_cycle_rate_fraction_min_two_processes':
                          round(layouts[2]['cycle_fraction_min'], 3),
                      'hand_cycle_jitter_us_p99_max': round(1e3 * best['jitter_ms_p99_max']),
                      'hand_emulator_cpu_pct': round(best['emulator_cpu_pct'], 1),
                      'hand_rate_hz_held_095': held,
                      'driver_us_per_drive_cycle': round(best['driver_us_per_drive_cycle'], 1),
                      'virtual_send_us': round(send_us, 1),
                      'commission_hand_survey_s': round(survey_s, 1),
                      'commission_hand_s': round(commission_s, 1),
                      'machine_busy_pct': round(busy, 1),
                      'machine_steal_pct_during_run': round(stolen, 1)}))


if __name__ == '__main__':
    main()
