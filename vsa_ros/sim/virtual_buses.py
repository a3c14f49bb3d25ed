"""Every drive of a bus plan emulated in a process of its own (`epos4.emulator`: one reactor
for every bus), each bus a ``vsa_socket`` channel: what `vsa-bringup virtual_can` runs, the
plant node closing the loop on the drives' motors. No ROS.

The plant and the emulated drives meet in a small shared table (a file under /dev/shm,
mapped by both): per drive, the motor position the emulator writes each millisecond
[inc], and the load torque on the shaft [N·m] and the two analog inputs [V] the plant
writes each tick. Neither waits for the other, as a motor and its drive do not.

``python -m vsa_ros.sim.virtual_buses SPEC`` is the emulator process; it prints ``ready``
once every bus listens, ignores SIGINT (a Ctrl-C reaches the whole process group, and the
driver still brings its drives to their safe state after it) and ends on SIGTERM or
when its parent closes its stdin.
"""

from __future__ import annotations

import collections
from collections.abc import Callable, Sequence
import json
import math
import os
from pathlib import Path
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import threading

import numpy as np

from vsa_ros.epos4.network import BusConfig

__all__ = ['VirtualBuses', 'EmulatorDied']

#: Columns of the shared table.
POSITION_INC, LOAD_NM, ANALOG_1_V, ANALOG_2_V = range(4)
_COLUMNS = 4
READY_TIMEOUT_S = 30.0


class EmulatorDied(RuntimeError):
    """The emulator process ended or never came up (its exit code and what it printed)."""


def _table(path: Path, drives: int, create: bool) -> np.ndarray:
    return np.memmap(path, dtype=np.float64, mode='w+' if create else 'r+',
                     shape=(drives, _COLUMNS))


class DriveView:
    """One emulated drive as the plant sees it through the table (the methods the plant
    link calls on an in-process `VirtualEpos4`)."""

    def __init__(self, table: np.ndarray, row: int, encoder_pulses: int) -> None:
        self._row, self._table, self._inc_per_turn = row, table, 4 * encoder_pulses

    def position_rad(self, gear_ratio: float) -> float:
        """Output angle the motor is at [rad]."""
        return float(self._table[self._row, POSITION_INC]) * 2 * math.pi / \
            (self._inc_per_turn * gear_ratio)

    def set_load(self, torque_nm: float) -> None:
        self._table[self._row, LOAD_NM] = torque_nm

    def set_analog_input(self, channel: int, volts: float) -> None:
        self._table[self._row, ANALOG_1_V + channel - 1] = volts


class VirtualBuses:
    """The emulator process of a bus plan.

    Args: the bus plan, a prefix for the directory of its sockets and table.
    """

    interface = 'vsa_socket'

    def __init__(self, buses: Sequence[BusConfig], prefix: str) -> None:
        base = '/dev/shm' if os.access('/dev/shm', os.W_OK) else None
        self._dir = Path(tempfile.mkdtemp(prefix=f'{prefix}_'[:40], dir=base))
        self.channels = {b.name: str(self._dir / f'{i}.sock') for i, b in enumerate(buses)}
        rows = [d for b in buses for d in b.drives]
        self._where = {d.joint: (row, d) for row, d in enumerate(rows)}
        self._table_path = self._dir / 'table'
        self._table = _table(self._table_path, max(len(rows), 1), create=True)
        self._spec = {'table': str(self._table_path), 'rows': len(rows),
                      'buses': [{'name': b.name, 'path': self.channels[b.name],
                                 'drives': [[d.node_id, d.encoder_pulses] for d in b.drives]}
                                for b in buses]}
        self._proc: subprocess.Popen | None = None
        self._lock = threading.Lock()            # a restart (the watch thread) against stop
        self._stopped = False

    def drive(self, name: str) -> DriveView:
        """The emulated drive of a drive name, seen through the table.

        Raises:
            KeyError: no drive of that name.
        """
        row, drive = self._where[name]
        return DriveView(self._table, row, drive.encoder_pulses)

    def gear_ratio(self, name: str) -> float:
        """The gearhead ratio the plan gives a drive."""
        return self._where[name][1].gear_ratio

    @property
    def drive_count(self) -> int:
        return len(self._where)

    @property
    def pid(self) -> int | None:
        return None if self._proc is None else self._proc.pid

    def start(self) -> None:
        """Start the emulator process; back once every bus listens. Called again after the
        process ended, it starts a new one on the same buses, each drive's motor where the
        last left it (the table has it), booting as after a power cycle: clients of the
        buses connect again (`SocketBus.reconnect`).

        Raises:
            EmulatorDied: it ended or did not come up within READY_TIMEOUT_S (or `stop`
                came first).
        """
        with self._lock:
            if self._stopped:
                raise EmulatorDied('the CAN emulator was stopped')
            self._start()

    def _start(self) -> None:
        self._proc = subprocess.Popen(
            [sys.executable, '-m', 'vsa_ros.sim.virtual_buses', json.dumps(self._spec)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        ready, _, _ = select.select([self._proc.stdout], [], [], READY_TIMEOUT_S)
        line = self._proc.stdout.readline() if ready else ''
        if line.strip() != 'ready':
            self._end()
            raise EmulatorDied(f'the CAN emulator process did not come up within '
                               f'{READY_TIMEOUT_S:g} s: {line.strip() or "no answer"}')

    def watch(self, on_exit: Callable[[str], None]) -> None:
        """Call `on_exit` with how the emulator process ended, should it end before `stop`
        (from a thread of its own)."""
        proc = self._proc

        def wait() -> None:
            said = collections.deque(maxlen=20)       # what it printed last (a traceback)
            try:
                for line in proc.stdout:
                    said.append(line.rstrip())
            except (OSError, ValueError):
                pass                                  # closed by `stop`
            code = proc.wait()
            if self._proc is proc:
                how = f'signal {-code}' if code < 0 else f'exit code {code}'
                last = ''.join(f'\n  {line}' for line in said)
                on_exit(f'the CAN emulator (process {proc.pid}) ended ({how}){last}')
        threading.Thread(target=wait, name='emulator-watch', daemon=True).start()

    def stop(self) -> None:
        """End the emulator process (it closes its buses) and remove its files; no restart
        after this."""
        with self._lock:
            self._stopped = True
            self._end()
        shutil.rmtree(self._dir, ignore_errors=True)

    def _end(self) -> None:
        proc, self._proc = self._proc, None
        if proc is not None:
            try:
                proc.stdin.close()
                proc.wait(timeout=3.0)
            except (OSError, subprocess.TimeoutExpired):
                proc.kill()
                proc.wait(timeout=3.0)
            proc.stdout.close()


class _PlantLink:
    """The emulator side of the table: loads and analog inputs in, positions out."""

    def __init__(self, table: np.ndarray, drives) -> None:
        self._table, self._drives = table, drives
        self._inputs = np.full((len(drives), 3), np.nan)
        self._inputs_bytes = b''

    def __call__(self, now: float) -> None:
        table = self._table
        inputs = table[:, LOAD_NM:]
        seen = inputs.tobytes()              # (one comparison when nothing changed: most ticks)
        if seen != self._inputs_bytes:
            self._inputs_bytes = seen
            changed = np.nonzero((inputs != self._inputs).any(axis=1))[0]
            for row in changed:
                drive = self._drives[row]
                load, a1, a2 = inputs[row]
                drive.set_load(float(load))
                drive.set_analog_input(1, float(a1))
                drive.set_analog_input(2, float(a2))
            self._inputs[changed] = inputs[changed]
        table[:, POSITION_INC] = [d.position for d in self._drives]


def _serve(spec: dict) -> int:
    from vsa_ros.epos4.emulator import BusSpec, Emulator
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    buses = [BusSpec(b['name'], b['path'], tuple(tuple(d) for d in b['drives']))
             for b in spec['buses']]
    table = _table(Path(spec['table']), max(spec['rows'], 1), create=False)
    emulator = Emulator(buses)
    for drive, position in zip(emulator.drives, table[:, POSITION_INC].tolist(), strict=False):
        if math.isfinite(position):
            drive.position = position          # a restart: the motors did not move meanwhile
    emulator.on_tick = _PlantLink(table, emulator.drives)
    signal.signal(signal.SIGTERM, lambda *_: emulator.request_stop())
    emulator.stop_on_eof(sys.stdin)
    emulator.power_on()
    print('ready', flush=True)
    try:
        emulator.run()
    finally:
        emulator.close()
    return 0


if __name__ == '__main__':
    sys.exit(_serve(json.loads(sys.argv[1])))
