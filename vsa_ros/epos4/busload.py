"""CAN bit budget (CAN 2.0A, 11-bit identifiers), worst-case bit stuffing, and the bus plan
for many drives: how many fit one bus at a rate, how fast a bus with N drives may cycle."""

from __future__ import annotations

from collections.abc import Sequence
import math

from vsa_ros.epos4.pdo import LAYOUT

__all__ = ['frame_bits', 'cycle_bits', 'bus_load_pct', 'heartbeat_bits_per_s',
           'fastest_cycle_hz', 'drives_per_bus', 'buses_needed', 'interpolation_period_ms',
           'whole_ms_rate_hz']


def frame_bits(data_bytes: int, *, worst_case: bool = True) -> int:
    """Bits on the wire for one data frame incl. 3-bit interframe space.

    47 + 8n fixed and data bits; stuffing adds up to ⌊(34 + 8n − 1) / 4⌋ (SOF to CRC).
    """
    base = 47 + 8 * data_bytes
    return base + ((34 + 8 * data_bytes - 1) // 4 if worst_case else 0)


def cycle_bits(drives: int, *, slow_tpdo_every: int = 10, worst_case: bool = True) -> float:
    """Bits per control cycle of the PDO set (`pdo.LAYOUT`): a SYNC, and per drive each
    PDO's frame, the slow ones every `slow_tpdo_every` cycles (6 + 6 B every cycle, 8 + 4 B
    slow, today)."""
    every = sum(frame_bits(p.size, worst_case=worst_case) for p in LAYOUT if not p.slow)
    slow = sum(frame_bits(p.size, worst_case=worst_case) for p in LAYOUT if p.slow)
    return frame_bits(0, worst_case=worst_case) + drives * (every + slow / slow_tpdo_every)


def bus_load_pct(bits_per_cycle: float, cycle_hz: float, bitrate: float = 1e6) -> float:
    return 100.0 * bits_per_cycle * cycle_hz / bitrate


def heartbeat_bits_per_s(heartbeat_periods_ms: Sequence[float]) -> float:
    """Bits per second of heartbeat producers (1-byte frames) with these periods."""
    return sum(frame_bits(1) * 1000.0 / p for p in heartbeat_periods_ms if p > 0)


def fastest_cycle_hz(drives: int, bitrate: float, limit_pct: float, *,
                     heartbeat_bits_s: float = 0.0, slow_tpdo_every: int = 10) -> float:
    """The highest cycle rate at which `drives` stay within `limit_pct` of `bitrate`."""
    budget = limit_pct / 100.0 * bitrate - heartbeat_bits_s
    return max(budget, 0.0) / cycle_bits(drives, slow_tpdo_every=slow_tpdo_every)


def drives_per_bus(cycle_hz: float, bitrate: float, limit_pct: float, *,
                   heartbeat_ms: float = 50.0, master_heartbeat_ms: float = 100.0,
                   slow_tpdo_every: int = 10) -> int:
    """How many drives one bus carries at `cycle_hz` within `limit_pct` (0 if none)."""
    n = 0
    while True:
        hb = heartbeat_bits_per_s([heartbeat_ms] * (n + 1) + [master_heartbeat_ms])
        if bus_load_pct(cycle_bits(n + 1, slow_tpdo_every=slow_tpdo_every), cycle_hz,
                        bitrate) + 100.0 * hb / bitrate > limit_pct:
            return n
        n += 1


def buses_needed(drives: int, cycle_hz: float, bitrate: float, limit_pct: float,
                 **kwargs) -> int:
    """Buses a plan needs for `drives` at `cycle_hz` within `limit_pct` each.

    Raises:
        ValueError: not even one drive fits a bus at that rate.
    """
    per_bus = drives_per_bus(cycle_hz, bitrate, limit_pct, **kwargs)
    if per_bus == 0:
        raise ValueError(f'cycle_hz={cycle_hz}: not one drive fits {bitrate:.0f} bit/s within '
                         f'{limit_pct} %')
    return -(-drives // per_bus)


#: The EPOS4's interpolation time period (0x60C2:01, index -3: ms) is 1 ... 100 ms (its
#: dictionary's limit; 0 switches interpolation off).
INTERPOLATION_MS = (1, 100)


def whole_ms_rate_hz(cycle_hz: float) -> float:
    """The fastest rate at or below `cycle_hz` whose period is whole milliseconds."""
    return 1000.0 / min(max(math.ceil(1000.0 / cycle_hz - 1e-9), INTERPOLATION_MS[0]),
                        INTERPOLATION_MS[1])


def interpolation_period_ms(cycle_hz: float) -> int:
    """0x60C2:01 [ms] for a CSP cycle: the SYNC period, which must be whole milliseconds.

    Raises:
        ValueError: a period that is not (names the rate, the period and one that is).
    """
    period = 1000.0 / cycle_hz
    ms = round(period)
    if abs(period - ms) > 1e-6 or not INTERPOLATION_MS[0] <= ms <= INTERPOLATION_MS[1]:
        raise ValueError(f'cycle_hz={cycle_hz:g}: a CSP drive interpolates over a whole number '
                         f'of milliseconds ({INTERPOLATION_MS[0]} ... {INTERPOLATION_MS[1]}, '
                         f'0x60C2), not {period:.4g} ms; {whole_ms_rate_hz(cycle_hz):g} Hz is '
                         'the nearest slower rate that is')
    return ms
