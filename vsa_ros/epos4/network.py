"""Many drives on many buses: a bus plan (checked against the CAN bit budget) and one
`Epos4Bus` per bus, their cycles run by one thread and their frames received by another.

A hand of nine joints has eighteen drives; one 1 Mbit/s bus carries two of them at 1 kHz
within 70 % (busload.py), so the drives are spread over buses, each cycling at its rate.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
import dataclasses

import can

from vsa_ros.epos4.busload import (
    bus_load_pct,
    cycle_bits,
    fastest_cycle_hz,
    heartbeat_bits_per_s,
    interpolation_period_ms,
    whole_ms_rate_hz,
)
from vsa_ros.epos4.cycle import Cycler, RealtimeRefused, RealtimeSettings
from vsa_ros.epos4.drive import DriveConfig, Epos4Bus, Epos4Drive
from vsa_ros.epos4.errors import Epos4Error
from vsa_ros.epos4.link import FrameReceiver

__all__ = ['BusConfig', 'BusOverload', 'BusCycleError', 'bus_load', 'check_plan',
           'Epos4Network']

#: Default worst-case load limit of one bus [% of its bit rate].
DEFAULT_LOAD_LIMIT_PCT = 70.0


@dataclasses.dataclass(frozen=True)
class BusConfig:
    """One CAN bus and the drives on it (config/hardware.yaml, `bus.<name>.*`)."""

    name: str
    drives: tuple[DriveConfig, ...]
    interface: str = 'socketcan'
    channel: str = 'can0'
    bitrate: int = 1_000_000
    cycle_hz: float = 500.0
    master_heartbeat_ms: int = 100

    def __post_init__(self) -> None:
        if not self.drives:
            raise ValueError(f'bus.{self.name}.drives: no drives on this bus')
        ids = [d.node_id for d in self.drives]
        if len(set(ids)) != len(ids):
            raise ValueError(f'bus.{self.name}.drives: node ids {ids} must differ on one bus')
        if self.bitrate <= 0 or self.cycle_hz <= 0:
            raise ValueError(f'bus.{self.name}: bitrate and cycle_hz must be positive')


class BusOverload(ValueError):
    """A bus whose worst-case load exceeds the limit; names it, its load and what fits."""

    def __init__(self, bus: BusConfig, load_pct: float, limit_pct: float) -> None:
        self.bus, self.load_pct, self.limit_pct = bus, load_pct, limit_pct
        fastest = fastest_cycle_hz(len(bus.drives), bus.bitrate, limit_pct,
                                   heartbeat_bits_s=_heartbeat_bits_s(bus))
        super().__init__(
            f'bus {bus.name!r} at {bus.cycle_hz:g} Hz: {len(bus.drives)} drives on channel '
            f'{bus.channel!r} need {load_pct:.1f} % of {bus.bitrate} bit/s worst case, above '
            f'the {limit_pct:g} % limit; the fastest rate that fits is {fastest:.0f} Hz, '
            f'{whole_ms_rate_hz(fastest):g} Hz in whole milliseconds '
            '(or move drives to another bus)')

    def __reduce__(self):                 # across processes (a pool's worker raised it)
        return type(self), (self.bus, self.load_pct, self.limit_pct)


class BusCycleError(ValueError):
    """A bus cycle the drives on it cannot run (CSP: not whole milliseconds); names it."""

    def __init__(self, bus: BusConfig, reason: str) -> None:
        self.bus, self.reason = bus, reason
        super().__init__(f'bus {bus.name!r}: {reason}')

    def __reduce__(self):                 # across processes (a pool's worker raised it)
        return type(self), (self.bus, self.reason)


def _heartbeat_bits_s(bus: BusConfig) -> float:
    return heartbeat_bits_per_s([d.heartbeat_ms for d in bus.drives] +
                                [bus.master_heartbeat_ms])


def bus_load(bus: BusConfig) -> float:
    """Worst-case load of `bus` [% of its bit rate]: the cycle's PDOs and SYNC plus every
    heartbeat (SDO traffic is kept out of the cyclic phase and not counted)."""
    return bus_load_pct(cycle_bits(len(bus.drives)), bus.cycle_hz, bus.bitrate) + \
        100.0 * _heartbeat_bits_s(bus) / bus.bitrate


def check_plan(buses: Sequence[BusConfig], limit_pct: float = DEFAULT_LOAD_LIMIT_PCT
               ) -> dict[str, float]:
    """Load of every bus [%]; raises `BusOverload` for the first one above `limit_pct`,
    `BusCycleError` for a CSP bus whose period is not whole milliseconds, ValueError for a
    drive name or CAN channel used twice."""
    names = [d.joint for b in buses for d in b.drives]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ValueError(f'drives {twice} appear on more than one bus')
    channels = [(b.interface, b.channel) for b in buses]
    if len(set(channels)) != len(channels):
        raise ValueError(f'buses {[b.name for b in buses]}: two use the same channel')
    loads = {}
    for bus in buses:
        loads[bus.name] = bus_load(bus)
        if loads[bus.name] > limit_pct:
            raise BusOverload(bus, loads[bus.name], limit_pct)
        if any(d.mode == 'csp' for d in bus.drives):
            try:
                interpolation_period_ms(bus.cycle_hz)
            except ValueError as exc:
                raise BusCycleError(bus, str(exc)) from exc
    return loads


class Epos4Network:
    """Every bus of a plan, their cycles run by one thread and their frames received by
    one (`cycle.Cycler`, `link.FrameReceiver`).

    Args:
        buses: (open python-can bus, its BusConfig) pairs; the caller shuts the buses down.
        master_id: the master's node id on every bus.
        load_limit_pct: refuse a plan above this worst-case load (BusOverload).
        realtime: the cycle thread's priority and CPUs (`start` raises RealtimeRefused
            where the system does not permit them).
    """

    def __init__(self, buses: Iterable[tuple[can.BusABC, BusConfig]], *, master_id: int = 127,
                 load_limit_pct: float = DEFAULT_LOAD_LIMIT_PCT,
                 realtime: RealtimeSettings = RealtimeSettings()) -> None:
        pairs = list(buses)
        self.configs = [config for _, config in pairs]
        self.loads_pct = check_plan(self.configs, load_limit_pct)
        self._receiver, self._cycler = FrameReceiver(), Cycler(realtime)
        self.buses = {config.name: Epos4Bus(bus, config.drives, cycle_hz=config.cycle_hz,
                                            master_id=master_id,
                                            master_heartbeat_ms=config.master_heartbeat_ms,
                                            name=config.name, receiver=self._receiver,
                                            cycler=self._cycler)
                      for bus, config in pairs}
        self.drives: dict[str, Epos4Drive] = {
            name: drive for b in self.buses.values() for name, drive in b.drives.items()}

    def start(self) -> dict[str, float]:
        """Boot every bus's drives and start its cycle; measured positions [rad].

        On an error the buses already started are closed again before it propagates.
        """
        positions: dict[str, float] = {}
        started: list[Epos4Bus] = []
        try:
            for bus in self.buses.values():
                started.append(bus)
                positions.update(bus.start())
        except (Epos4Error, RealtimeRefused):
            for bus in started:
                bus.close()
            raise
        return positions

    def pop_errors(self) -> list[Epos4Error]:
        """Errors the cycles have seen since the last call (heartbeat losses, send errors)."""
        out = []
        for bus in self.buses.values():
            while bus.errors:
                out.append(bus.errors.pop(0))
        return out

    @property
    def disconnected(self) -> list[str]:
        """The channels whose far end went away (an emulator that ended), until it is back
        and the bus connected again by itself."""
        return self._receiver.disconnected

    def close(self) -> None:
        """Every bus to its safe state (Epos4Bus.close), one after the other."""
        for bus in self.buses.values():
            bus.close()
        self._cycler.stop()
        self._receiver.stop()
