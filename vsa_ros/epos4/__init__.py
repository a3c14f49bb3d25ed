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

from vsa_ros._lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'drive': 'DriveConfig DriveStatus Epos4Bus Epos4Drive',
    'errors': 'CommunicationTimeout DriveFault Epos4Error HeartbeatLost SdoAbort',
    'network': 'BusConfig BusOverload check_plan Epos4Network',
    'virtual_drive': 'VirtualEpos4 VirtualEpos4Rack',
})
