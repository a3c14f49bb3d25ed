"""The EPOS4 object-dictionary entries this driver uses: index, subindex, type, unit (their
access, mappability and limits as the drive has them: `vsa_ros.epos4.dictionary`)."""

from __future__ import annotations

import dataclasses
import struct

__all__ = ['Obj', 'OBJECTS', 'DEVICE_TYPE_402', 'Mode', 'MAX_PDO_ENTRIES', 'MAX_PDO_BITS',
           'VELOCITY_UNIT_RPM', 'MAXON_VENDOR_ID', 'EPOS4_PRODUCT_CODE', 'EPOS4_REVISION']


@dataclasses.dataclass(frozen=True)
class Obj:
    index: int
    subindex: int
    fmt: str          # struct code: B/H/I unsigned 8/16/32, b/h/i signed
    name: str
    unit: str = ''

    @property
    def size(self) -> int:
        return struct.calcsize('<' + self.fmt)

    def encode(self, value: int) -> bytes:
        return struct.pack('<' + self.fmt, value)

    def decode(self, data: bytes) -> int:
        return struct.unpack('<' + self.fmt, bytes(data[:self.size]))[0]


class Mode:
    """Modes of operation (0x6060) and their bit in 0x6502 (supported drive modes)."""

    PROFILE_POSITION = 1      # PPM
    CYCLIC_SYNC_POSITION = 8  # CSP
    SUPPORTED_BIT = {1: 0, 3: 2, 6: 5, 8: 7, 9: 8, 10: 9}


DEVICE_TYPE_402 = 0x0192      # low 16 bits of 0x1000: CiA 402 drive profile
MAXON_VENDOR_ID = 0x000000FB  # 0x1018:01
#: 0x1018:02 and :03 of the drive the dictionary comes from (an EPOS4 Module 50/15, firmware
#: 0x0170: maxon puts the firmware version in the revision's high word).
EPOS4_PRODUCT_CODE, EPOS4_REVISION = 0x65520000, 0x01700000
#: 0x60A9 for revolutions per minute (CiA 402 SI unit: prefix 0, rev 0xB4, min 0x47): the
#: unit of the driver's 0x606C, 0x6081, 0x6083 ...
VELOCITY_UNIT_RPM = 0x00B44700

_O = Obj
OBJECTS = {o.name: o for o in (
    _O(0x1000, 0, 'I', 'device_type'),
    _O(0x1001, 0, 'B', 'error_register'),
    _O(0x1016, 1, 'I', 'consumer_heartbeat_time'),     # (node << 16) | ms
    _O(0x1017, 0, 'H', 'producer_heartbeat_time', 'ms'),
    _O(0x1018, 1, 'I', 'vendor_id'), _O(0x1018, 2, 'I', 'product_code'),
    _O(0x1018, 3, 'I', 'revision_number'), _O(0x1018, 4, 'I', 'serial_number'),
    _O(0x1400, 1, 'I', 'rpdo1_cob_id'), _O(0x1400, 2, 'B', 'rpdo1_transmission'),
    _O(0x1600, 0, 'B', 'rpdo1_count'), _O(0x1600, 1, 'I', 'rpdo1_entry1'),
    _O(0x1600, 2, 'I', 'rpdo1_entry2'),
    _O(0x1800, 1, 'I', 'tpdo1_cob_id'), _O(0x1800, 2, 'B', 'tpdo1_transmission'),
    _O(0x1A00, 0, 'B', 'tpdo1_count'), _O(0x1A00, 1, 'I', 'tpdo1_entry1'),
    _O(0x1A00, 2, 'I', 'tpdo1_entry2'),
    _O(0x1801, 1, 'I', 'tpdo2_cob_id'), _O(0x1801, 2, 'B', 'tpdo2_transmission'),
    _O(0x1A01, 0, 'B', 'tpdo2_count'), _O(0x1A01, 1, 'I', 'tpdo2_entry1'),
    _O(0x1A01, 2, 'I', 'tpdo2_entry2'), _O(0x1A01, 3, 'I', 'tpdo2_entry3'),
    _O(0x1802, 1, 'I', 'tpdo3_cob_id'), _O(0x1802, 2, 'B', 'tpdo3_transmission'),
    _O(0x1A02, 0, 'B', 'tpdo3_count'), _O(0x1A02, 1, 'I', 'tpdo3_entry1'),
    _O(0x3000, 5, 'I', 'main_sensor_resolution', 'inc/rev'),
    _O(0x3001, 1, 'I', 'nominal_current', 'mA'), _O(0x3001, 2, 'I', 'output_current_limit', 'mA'),
    _O(0x3001, 5, 'I', 'torque_constant', 'uNm/A'),
    _O(0x3010, 1, 'I', 'encoder_pulses', 'pulses/rev'),
    _O(0x30D1, 1, 'i', 'current_actual_averaged', 'mA'),
    _O(0x30D1, 2, 'i', 'current_actual', 'mA'),
    _O(0x3160, 1, 'h', 'analog_input_1', 'mV'), _O(0x3160, 2, 'h', 'analog_input_2', 'mV'),
    _O(0x603F, 0, 'H', 'error_code'),
    _O(0x6040, 0, 'H', 'controlword'), _O(0x6041, 0, 'H', 'statusword'),
    _O(0x6060, 0, 'b', 'modes_of_operation'), _O(0x6061, 0, 'b', 'modes_display'),
    _O(0x6064, 0, 'i', 'position_actual', 'inc'), _O(0x6065, 0, 'I', 'following_error_window',
                                                    'inc'),
    _O(0x606C, 0, 'i', 'velocity_actual', 'rpm'), _O(0x607A, 0, 'i', 'target_position', 'inc'),
    _O(0x607D, 1, 'i', 'software_limit_min', 'inc'),
    _O(0x607D, 2, 'i', 'software_limit_max', 'inc'),
    _O(0x6081, 0, 'I', 'profile_velocity', 'rpm'),
    _O(0x6083, 0, 'I', 'profile_acceleration', 'rpm/s'),
    _O(0x6084, 0, 'I', 'profile_deceleration', 'rpm/s'),
    _O(0x6085, 0, 'I', 'quick_stop_deceleration', 'rpm/s'),
    _O(0x60A9, 0, 'I', 'velocity_unit'),
    _O(0x60C2, 1, 'B', 'interpolation_period', 'ms'),
    _O(0x60C2, 2, 'b', 'interpolation_index'),
    _O(0x6502, 0, 'I', 'supported_drive_modes'),
)}


def mapping_entry(name: str) -> int:
    """PDO mapping value of an object: index << 16 | subindex << 8 | bit length."""
    o = OBJECTS[name]
    return (o.index << 16) | (o.subindex << 8) | (o.size * 8)

#: What one PDO may map: entries (0x1600..:00 ≤ 12) and bits (one classic CAN frame).
MAX_PDO_ENTRIES, MAX_PDO_BITS = 12, 64
