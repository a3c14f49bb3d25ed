"""Maxon EPOS4 over CANopen (CiA 301 / 402) on python-can, and a virtual EPOS4. No ROS.

Layers: `frames` (CANopen frames, byte-exact), `cia402` (state machine tables), `objects`
(the object dictionary entries used), `master` (SDO client, NMT, SYNC, heartbeats),
`dictionary` (the drive's own: types, access, mappability, limits, from a maxon DCF),
`drive` (one axis; all axes of one bus and its cycle), `busload` (the bit budget),
`network` (many buses, the plan checked against the budget), `virtual_drive` (the emulator).
"""

from vsa_ros.epos4.drive import DriveConfig, DriveStatus, Epos4Bus, Epos4Drive
from vsa_ros.epos4.errors import (
    CommunicationTimeout,
    DriveFault,
    Epos4Error,
    HeartbeatLost,
    SdoAbort,
)
from vsa_ros.epos4.network import BusConfig, BusOverload, check_plan, Epos4Network
from vsa_ros.epos4.virtual_drive import VirtualEpos4, VirtualEpos4Rack

__all__ = ['BusConfig', 'BusOverload', 'check_plan', 'CommunicationTimeout', 'DriveConfig',
           'DriveFault', 'DriveStatus', 'Epos4Bus', 'Epos4Drive', 'Epos4Error', 'Epos4Network',
           'HeartbeatLost', 'SdoAbort', 'VirtualEpos4', 'VirtualEpos4Rack']
