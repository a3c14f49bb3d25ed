"""Maxon EPOS4 over CANopen (CiA 301 / 402) on python-can, and a virtual EPOS4. No ROS.

Layers: `frames` (CANopen frames, byte-exact), `cia402` (state machine tables), `objects`
(the object dictionary entries used), `pdo` (the PDO layout, one table), `link` (frames in
and out of a bus, raw can_frame packets where it can; one receive thread), `master` (SDO
client, NMT, SYNC, heartbeats), `dictionary` (the drive's own: types, access, mappability,
limits, a DCF's values, from a maxon DCF), `drive_link` / `drive_boot` / `setpoints` (one
axis: its state cache, its boot configurator, its setpoint generator per mode), `drive`
(the axis; all axes of one bus and its cycle), `cycle` (one thread for every bus's cycle),
`busload` (the bit budget), `network` (many buses, the plan checked against the budget),
`virtual_drive` (the emulated drive), `emulator` and `socket_bus` (every emulated bus of a
process in one reactor, and python-can's ``vsa_socket`` interface to it).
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
