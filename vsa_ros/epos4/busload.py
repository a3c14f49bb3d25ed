"""CAN bit budget (CAN 2.0A, 11-bit identifiers), worst-case bit stuffing."""

from __future__ import annotations

__all__ = ['frame_bits', 'cycle_bits', 'bus_load_pct']


def frame_bits(data_bytes: int, *, worst_case: bool = True) -> int:
    """Bits on the wire for one data frame incl. 3-bit interframe space.

    47 + 8n fixed and data bits; stuffing adds up to ⌊(34 + 8n − 1) / 4⌋ (SOF to CRC).
    """
    base = 47 + 8 * data_bytes
    return base + ((34 + 8 * data_bytes - 1) // 4 if worst_case else 0)


def cycle_bits(drives: int, *, slow_tpdo_every: int = 10, worst_case: bool = True) -> float:
    """Bits per control cycle of our PDO set: SYNC, RPDO1 (6 B) and TPDO1 (6 B) per drive
    every cycle, TPDO2 (8 B) per drive every `slow_tpdo_every` cycles."""
    per_cycle = frame_bits(0, worst_case=worst_case) + drives * 2 * frame_bits(
        6, worst_case=worst_case)
    return per_cycle + drives * frame_bits(8, worst_case=worst_case) / slow_tpdo_every


def bus_load_pct(bits_per_cycle: float, cycle_hz: float, bitrate: float = 1e6) -> float:
    return 100.0 * bits_per_cycle * cycle_hz / bitrate
