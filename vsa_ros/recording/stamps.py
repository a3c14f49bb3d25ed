"""The header stamp of a serialized message, read without deserializing it.

A recorder that closes its bag must know that the messages of the run's end have reached
it: under load, DDS may still hold the last fraction of a second of a 1 kHz topic when the
experiment is done. Messages whose first field is a std_msgs/Header carry their time in
the first eight bytes after the CDR encapsulation header. Pure; no ROS.
"""

from __future__ import annotations

import struct

from rosbags.typesys import get_typestore, Stores

__all__ = ['has_header', 'header_stamp_ns']

_TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def has_header(msgtype: str) -> bool:
    """Whether `msgtype` (``sensor_msgs/msg/JointState``) starts with a std_msgs/Header."""
    try:
        fields = _TYPESTORE.fielddefs[msgtype][1]
    except KeyError:
        return False
    return bool(fields) and fields[0][0] == 'header' and \
        fields[0][1][1] == 'std_msgs/msg/Header'


def header_stamp_ns(cdr: bytes | memoryview) -> int:
    """The header stamp [ns] of a CDR message that starts with a std_msgs/Header.

    Raises:
        ValueError: too short to hold one.
    """
    if len(cdr) < 12:
        raise ValueError(f'{len(cdr)} bytes: too short for a header')
    order = '<' if cdr[1] & 1 else '>'          # encapsulation: CDR_LE 0x0001, CDR_BE 0x0000
    sec, nanosec = struct.unpack_from(order + 'iI', cdr, 4)
    return sec * 1_000_000_000 + nanosec
