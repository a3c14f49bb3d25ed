"""The process data the driver maps at boot, in one table: the mapping written to each
drive (`Epos4Drive`), the packing of every cyclic frame and the bit budget of a cycle
(`busload.cycle_bits`) all derive from `LAYOUT`. No ROS.

    RPDO1  controlword (U16) + target position (I32)         every cycle
    TPDO1  statusword (U16) + position actual (I32)           every SYNC
    TPDO2  velocity actual (I32) + analog input 1, 2 (I16)    every `slow_tpdo_every` SYNCs
    TPDO3  current actual averaged (I32, mA)                  every `slow_tpdo_every` SYNCs
"""

from __future__ import annotations

import dataclasses
import struct

from vsa_ros.epos4.frames import COB
from vsa_ros.epos4.objects import OBJECTS

__all__ = ['Pdo', 'LAYOUT', 'RPDO1', 'TPDO1', 'TPDO2', 'TPDO3']


@dataclasses.dataclass(frozen=True)
class Pdo:
    """One PDO: its name in the object table (``rpdo1`` → 0x1400/0x1600), its COB-ID base
    (plus the node id), the objects it maps in order, and whether it comes every cycle or
    every `slow_tpdo_every` SYNCs."""

    name: str
    cob: int
    entries: tuple[str, ...]
    slow: bool = False

    @property
    def receive(self) -> bool:
        """An RPDO: the master sends it (else the drive does, a TPDO)."""
        return self.name.startswith('rpdo')

    @property
    def packing(self) -> struct.Struct:
        """Its data as a precompiled struct (little-endian, as CANopen)."""
        return struct.Struct('<' + ''.join(OBJECTS[e].fmt for e in self.entries))

    @property
    def size(self) -> int:
        """Data bytes of its frame."""
        return self.packing.size


RPDO1 = Pdo('rpdo1', COB.RPDO1, ('controlword', 'target_position'))
TPDO1 = Pdo('tpdo1', COB.TPDO1, ('statusword', 'position_actual'))
TPDO2 = Pdo('tpdo2', COB.TPDO2, ('velocity_actual', 'analog_input_1', 'analog_input_2'),
            slow=True)
TPDO3 = Pdo('tpdo3', COB.TPDO3, ('current_actual_averaged',), slow=True)
LAYOUT = (RPDO1, TPDO1, TPDO2, TPDO3)
