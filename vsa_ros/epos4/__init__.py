"""Maxon EPOS4 over CANopen (CiA 301 / 402) on python-can, and a virtual EPOS4. No ROS.

Layers: `frames` (CANopen frames, byte-exact), `cia402` (state machine tables), `objects`
(the object dictionary entries used), `master` (SDO client, NMT, SYNC, heartbeats),
`drive` (one axis; all axes and the cycle), `virtual_drive` (the emulator).
"""

from vsa_ros.epos4.drive import DriveConfig, DriveStatus, Epos4Bus, Epos4Drive
from vsa_ros.epos4.errors import (
    CommunicationTimeout,
    DriveFault,
    Epos4Error,
    HeartbeatLost,
    SdoAbort,
)
from vsa_ros.epos4.virtual_drive import VirtualEpos4

__all__ = ['CommunicationTimeout', 'DriveConfig', 'DriveFault', 'DriveStatus', 'Epos4Bus',
           'Epos4Drive', 'Epos4Error', 'HeartbeatLost', 'SdoAbort', 'VirtualEpos4']
