"""Can Foxglove decode this bag? Read the MCAP records ourselves and try, from the bag alone.

Foxglove decodes a ROS 2 MCAP channel from what the file carries: message encoding
``cdr``, a schema with encoding ``ros2msg`` and the full definition text (the type and
every type it uses). `check_bag` reads the schema and channel records with its own small
MCAP parser (not rosbags' reader, which knows the types already), builds the types from
the schema text alone into an empty typestore, and decodes the first message of every
channel with them. ``vsa-bag check BAG`` prints the result.
"""

from __future__ import annotations

from collections.abc import Iterator
import dataclasses
from pathlib import Path
import struct

from rosbags.typesys import get_types_from_msg, get_typestore, Stores

__all__ = ['McapChannel', 'read_mcap_channels', 'check_bag', 'McapFormatError']

MAGIC = b'\x89MCAP0\r\n'
_SCHEMA, _CHANNEL, _MESSAGE, _CHUNK = 0x03, 0x04, 0x05, 0x06
_SEPARATOR = '=' * 80


class McapFormatError(ValueError):
    """Not an MCAP file, or a record that does not parse (names the file and offset)."""


@dataclasses.dataclass
class McapChannel:
    """One channel with its schema and its first message (raw bytes), as in the file."""

    topic: str
    message_encoding: str
    schema_name: str
    schema_encoding: str
    schema_text: str
    first_message: bytes | None = None
    messages: int = 0


class _Cursor:
    def __init__(self, data: bytes, offset: int = 0) -> None:
        self.data, self.offset = data, offset

    def take(self, fmt: str) -> int:
        (value,) = struct.unpack_from(fmt, self.data, self.offset)
        self.offset += struct.calcsize(fmt)
        return value

    def string(self) -> str:
        return self.blob('<I').decode('utf-8')

    def blob(self, length_fmt: str) -> bytes:
        n = self.take(length_fmt)
        value = self.data[self.offset:self.offset + n]
        self.offset += n
        return value


def _records(data: bytes, start: int, end: int, where: str) -> Iterator[tuple[int, bytes]]:
    offset = start
    while offset + 9 <= end:
        opcode, length = struct.unpack_from('<BQ', data, offset)
        offset += 9
        if offset + length > end:
            raise McapFormatError(f'{where}: record 0x{opcode:02x} at {offset - 9} runs past '
                                  'the end')
        yield opcode, data[offset:offset + length]
        offset += length


def _decompress(compression: str, payload: bytes, where: str) -> bytes:
    if compression == '':
        return payload
    if compression == 'zstd':
        from backports import zstd
        return zstd.decompress(payload)
    if compression == 'lz4':
        import lz4.frame
        return lz4.frame.decompress(payload)
    raise McapFormatError(f'{where}: chunk compression {compression!r} unknown')


def read_mcap_channels(path: Path) -> list[McapChannel]:
    """The channels of an MCAP file with their schemas and first messages."""
    data = Path(path).read_bytes()
    if not data.startswith(MAGIC):
        raise McapFormatError(f'{path}: not an MCAP file (no magic)')
    schemas: dict[int, tuple[str, str, str]] = {}
    channels: dict[int, McapChannel] = {}
    pending: dict[int, int] = {}                 # channel id -> schema id

    def visit(records: Iterator[tuple[int, bytes]]) -> None:
        for opcode, body in records:
            c = _Cursor(body)
            if opcode == _SCHEMA:
                sid = c.take('<H')
                schemas[sid] = (c.string(), c.string(), c.blob('<I').decode('utf-8'))
            elif opcode == _CHANNEL:
                cid, sid = c.take('<H'), c.take('<H')
                topic, encoding = c.string(), c.string()
                if cid not in channels:
                    channels[cid] = McapChannel(topic, encoding, '', '', '')
                    pending[cid] = sid
            elif opcode == _MESSAGE:
                cid = c.take('<H')
                channel = channels.get(cid)
                if channel is not None:
                    channel.messages += 1
                    if channel.first_message is None:
                        channel.first_message = body[2 + 4 + 8 + 8:]
            elif opcode == _CHUNK:
                c.take('<Q'), c.take('<Q'), c.take('<Q'), c.take('<I')
                compression = c.string()
                inner = _decompress(compression, c.blob('<Q'), str(path))
                visit(_records(inner, 0, len(inner), f'{path} (chunk)'))

    # The data section ends at the footer; the summary repeats schemas and channels.
    visit(_records(data, len(MAGIC), len(data) - len(MAGIC), str(path)))
    for cid, channel in channels.items():
        name, encoding, text = schemas.get(pending[cid], ('', '', ''))
        channel.schema_name, channel.schema_encoding, channel.schema_text = name, encoding, text
    return list(channels.values())


def _types_from_schema(name: str, text: str) -> dict:
    """rosbags type definitions from a ros2msg schema (main type, then ``MSG:`` parts)."""
    parts = text.split(_SEPARATOR + '\n')
    types = dict(get_types_from_msg(parts[0], name))
    for part in parts[1:]:
        header, _, body = part.partition('\n')
        sub = header.removeprefix('MSG: ').strip()
        if '/msg/' not in sub and sub.count('/') == 1:
            sub = sub.replace('/', '/msg/')
        types.update(get_types_from_msg(body, sub))
    return types


def check_bag(bag: Path) -> tuple[list[McapChannel], list[str]]:
    """(channels, problems) of every .mcap file of a bag (a bag folder, or one .mcap file);
    no problems: Foxglove decodes it.

    Raises:
        McapFormatError: `bag` is missing, or neither a .mcap file nor a folder holding one.
    """
    bag = Path(bag)
    if not bag.exists():
        raise McapFormatError(f'{bag}: no such file or folder')
    files = [bag] if bag.is_file() else sorted(bag.glob('*.mcap'))
    if not files:
        raise McapFormatError(f'{bag}: not a bag (no .mcap file in it)')
    channels: list[McapChannel] = []
    problems: list[str] = []
    for path in files:
        for ch in read_mcap_channels(path):
            channels.append(ch)
            problems += _channel_problems(ch)
    return channels, problems


def _channel_problems(ch: McapChannel) -> list[str]:
    if ch.message_encoding != 'cdr':
        return [f'{ch.topic}: message encoding {ch.message_encoding!r}, not cdr']
    if ch.schema_encoding != 'ros2msg' or not ch.schema_name:
        return [f'{ch.topic}: schema {ch.schema_name!r} encoding {ch.schema_encoding!r}, '
                'not a ros2msg schema']
    if ch.first_message is None:
        return []                          # nothing to decode; the schema is there
    store = get_typestore(Stores.EMPTY)
    try:
        store.register(_types_from_schema(ch.schema_name, ch.schema_text))
        store.deserialize_cdr(ch.first_message, ch.schema_name)
    except Exception as exc:               # any failure here is the bag's problem
        return [f'{ch.topic}: cannot decode with the schema in the file ({exc})']
    return []
