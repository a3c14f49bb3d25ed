"""Message definitions as Foxglove wants them, and CDR from JSON, through rosbags' typestore.

Foxglove decodes a ``cdr`` channel with the ``ros2msg`` text of its type: the type's
definition followed by every type it uses, each after a line of 80 ``=`` and
``MSG: <name>`` (the format MCAP bags carry too). rosbags holds all of Jazzy's common
interfaces, so no ROS install is needed to produce it.
"""

from __future__ import annotations

from collections.abc import Mapping
import dataclasses
import functools
from typing import Any

import numpy as np
from rosbags.typesys import get_typestore, Stores
from rosbags.typesys.store import Typestore

__all__ = ['MessageSchemaText', 'message_schema', 'service_schemas', 'decode_cdr',
           'cdr_from_json', 'SchemaError', 'TYPESTORE']

TYPESTORE: Typestore = get_typestore(Stores.ROS2_JAZZY)

#: Request and response fields of the std_srvs services the joint offers (rosbags' store
#: has messages only).
_SERVICE_FIELDS = {
    'std_srvs/srv/Trigger': ('', 'bool success\nstring message\n'),
    'std_srvs/srv/SetBool': ('bool data\n', 'bool success\nstring message\n'),
    'std_srvs/srv/Empty': ('', ''),
}


class SchemaError(ValueError):
    """A type we cannot describe, or data that does not fit its type (names the field)."""


@dataclasses.dataclass(frozen=True)
class MessageSchemaText:
    """``name`` (``pkg/msg/Type``), ``encoding`` (``ros2msg``) and the definition text."""

    name: str
    encoding: str
    text: str


@functools.cache
def message_schema(msgtype: str) -> MessageSchemaText:
    """The ``ros2msg`` schema of a message type such as ``std_msgs/msg/Float64``.

    Raises:
        SchemaError: the type is not one rosbags knows.
    """
    try:
        text, _ = TYPESTORE.generate_msgdef(msgtype, ros_version=2)
    except Exception as exc:            # rosbags raises its own error kinds
        raise SchemaError(f'{msgtype}: no message definition ({exc})') from exc
    return MessageSchemaText(msgtype, 'ros2msg', text)


def service_schemas(srvtype: str) -> tuple[MessageSchemaText, MessageSchemaText]:
    """Request and response schemas of a std_srvs service type.

    Raises:
        SchemaError: not one of the std_srvs types the joint's nodes offer.
    """
    if srvtype not in _SERVICE_FIELDS:
        raise SchemaError(f'{srvtype}: no service definition (one of {sorted(_SERVICE_FIELDS)})')
    request, response = _SERVICE_FIELDS[srvtype]
    return (MessageSchemaText(f'{srvtype}_Request', 'ros2msg', request),
            MessageSchemaText(f'{srvtype}_Response', 'ros2msg', response))


def decode_cdr(msgtype: str, data: bytes | memoryview) -> Any:
    """The message in `data`, or `SchemaError` saying why it is not one of `msgtype`."""
    try:
        return TYPESTORE.deserialize_cdr(bytes(data), msgtype)
    except Exception as exc:            # truncated or garbled bytes: any decoder error
        raise SchemaError(f'{len(data)} bytes are not a valid CDR {msgtype} ({exc})') from exc


def cdr_from_json(msgtype: str, value: Mapping[str, Any]) -> bytes:
    """Serialize a JSON object (as Foxglove's Publish panel writes it) into CDR.

    Fields left out take their default (0, '', []); an unknown field, or a value of the
    wrong kind, is a `SchemaError` naming the field.
    """
    return bytes(TYPESTORE.serialize_cdr(_build(msgtype, value, ''), msgtype))


def _build(msgtype: str, value: Any, where: str) -> Any:
    if not isinstance(value, Mapping):
        raise SchemaError(f'{where or msgtype}={value!r}: must be an object ({msgtype})')
    _, fields = TYPESTORE.fielddefs[msgtype]
    known = {name for name, _ in fields}
    unknown = sorted(set(value) - known)
    if unknown:
        raise SchemaError(f'{where + "." if where else ""}{unknown[0]}: no such field in '
                          f'{msgtype} (fields: {sorted(known)})')
    args = {name: _field(desc, value.get(name), f'{where}.{name}' if where else name)
            for name, desc in fields}
    return TYPESTORE.types[msgtype](**args)


def _field(desc: tuple, value: Any, where: str) -> Any:
    kind, detail = desc
    kind = int(kind)
    if kind == 2:                                        # a nested message
        return _build(detail, {} if value is None else value, where)
    if kind == 1:                                        # a base type
        return _base(detail[0], value, where)
    (sub_kind, sub_detail), length = detail              # an array (3) or sequence (4)
    items = [] if value is None else value
    if not isinstance(items, (list, tuple)):
        raise SchemaError(f'{where}={value!r}: must be a list')
    if kind == 3 and len(items) != length:
        raise SchemaError(f'{where}: {len(items)} values, the type has exactly {length}')
    if int(sub_kind) == 1 and sub_detail[0] != 'string':
        dtype = _NUMPY.get(sub_detail[0])
        if dtype is None:
            raise SchemaError(f'{where}: arrays of {sub_detail[0]} are not supported')
        return np.array([_base(sub_detail[0], v, f'{where}[{i}]')
                         for i, v in enumerate(items)], dtype=dtype)
    return [_field((sub_kind, sub_detail), v, f'{where}[{i}]') for i, v in enumerate(items)]


_NUMPY = {'bool': np.bool_, 'int8': np.int8, 'uint8': np.uint8, 'byte': np.uint8,
          'char': np.uint8, 'int16': np.int16, 'uint16': np.uint16, 'int32': np.int32,
          'uint32': np.uint32, 'int64': np.int64, 'uint64': np.uint64,
          'float32': np.float32, 'float64': np.float64}


def _base(typename: str, value: Any, where: str) -> Any:
    if typename == 'string':
        if value is None:
            return ''
        if not isinstance(value, str):
            raise SchemaError(f'{where}={value!r}: must be a string')
        return value
    if typename == 'bool':
        if value is None:
            return False
        if not isinstance(value, bool):
            raise SchemaError(f'{where}={value!r}: must be true or false')
        return value
    if value is None:
        return 0.0 if typename.startswith('float') else 0
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SchemaError(f'{where}={value!r}: must be a number ({typename})')
    if typename.startswith('float'):
        return float(value)
    if float(value) != int(value):
        raise SchemaError(f'{where}={value!r}: must be a whole number ({typename})')
    info = np.iinfo(_NUMPY[typename])
    if not info.min <= int(value) <= info.max:
        raise SchemaError(f'{where}={value!r}: outside the {typename} range')
    return int(value)
