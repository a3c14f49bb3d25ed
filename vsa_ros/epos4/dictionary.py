"""The EPOS4's object dictionary as data: each entry's data type, access, PDO mapping,
limits and default, read from an EDS/DCF file (the INI format of CiA 306) or from the
extract the package keeps (config/devices/epos4_fw0170.yaml, taken from a maxon-exported
DCF; its source is recorded in it). The driver's objects and the emulator's dictionary are
checked against it (test/epos4/test_dictionary.py); the emulator takes its access, limits
and mappability from it. No ROS.

``python -m vsa_ros.epos4.dictionary FILE.eds --out FILE.yaml`` writes the extract of the
entries vsa_ros uses from another firmware's EDS (EPOS Studio exports one), to compare.
"""

from __future__ import annotations

import argparse
import configparser
import dataclasses
import functools
from pathlib import Path
import re
import struct
import sys

import yaml

__all__ = ['DictEntry', 'parse_eds', 'load_dictionary', 'drive_dictionary', 'type_range',
           'USED', 'DEFAULT_FILE', 'EdsError', 'TYPES']

#: CiA 306 data type codes → (name, struct code).
TYPES = {0x1: ('BOOLEAN', 'B'), 0x2: ('I8', 'b'), 0x3: ('I16', 'h'), 0x4: ('I32', 'i'),
         0x5: ('U8', 'B'), 0x6: ('U16', 'H'), 0x7: ('U32', 'I'), 0x15: ('I64', 'q'),
         0x1B: ('U64', 'Q')}
_FMT = {name: fmt for name, fmt in TYPES.values()}
#: What a CiA 306 AccessType allows over SDO.
READABLE, WRITABLE = {'ro', 'rw', 'rwr', 'rww', 'const'}, {'rw', 'rwr', 'rww', 'wo'}
DEFAULT_FILE = 'devices/epos4_fw0170.yaml'

#: The entries vsa_ros uses (driver, emulator, commissioning), as (index, subindex).
USED = (
    (0x1000, 0), (0x1001, 0), (0x1016, 1), (0x1017, 0),
    (0x1018, 1), (0x1018, 2), (0x1018, 3), (0x1018, 4),
    (0x1400, 1), (0x1400, 2), (0x1600, 0), (0x1600, 1), (0x1600, 2),
    (0x1800, 1), (0x1800, 2), (0x1801, 1), (0x1801, 2), (0x1802, 1), (0x1802, 2),
    (0x1A00, 0), (0x1A00, 1), (0x1A00, 2), (0x1A01, 0), (0x1A01, 1), (0x1A01, 2),
    (0x1A01, 3), (0x1A02, 0), (0x1A02, 1), (0x3000, 5), (0x3001, 1), (0x3001, 2),
    (0x3001, 5), (0x3010, 1), (0x30D1, 1), (0x30D1, 2), (0x3160, 1),
    (0x3160, 2), (0x603F, 0), (0x6040, 0), (0x6041, 0), (0x6060, 0), (0x6061, 0),
    (0x6064, 0), (0x6065, 0), (0x606C, 0), (0x607A, 0), (0x607D, 1), (0x607D, 2),
    (0x6081, 0), (0x6083, 0), (0x6084, 0), (0x6085, 0), (0x60A9, 0), (0x60C2, 1),
    (0x60C2, 2), (0x6502, 0))


class EdsError(ValueError):
    """An EDS/DCF or extract that cannot be read (names the file and the section)."""


@dataclasses.dataclass(frozen=True)
class DictEntry:
    """One object-dictionary entry: `data_type` a TYPES name, `access` CiA 306's
    (ro, rw, rww, rwr, wo, const), limits and default as integers (None: not stated), and
    `value`: a DCF's ParameterValue, what that drive was configured to (None: an EDS, or
    the same as the default)."""

    index: int
    subindex: int
    name: str
    data_type: str
    access: str
    pdo_mapping: bool
    low: int | None = None
    high: int | None = None
    default: int | None = None
    value: int | None = None

    @property
    def fmt(self) -> str:
        """Its struct code (`TYPES`)."""
        return _FMT[self.data_type]

    @property
    def writable(self) -> bool:
        return self.access in WRITABLE

    @property
    def readable(self) -> bool:
        return self.access in READABLE

    def accepts(self, value: int) -> bool:
        """Whether a written value lies within its limits."""
        return (self.low is None or value >= self.low) and \
            (self.high is None or value <= self.high)


def type_range(entry: DictEntry) -> tuple[int, int]:
    """(lowest, highest) value the entry takes: its limits, else its type's."""
    bits = 8 * struct.calcsize('<' + entry.fmt)
    signed = entry.fmt.islower()
    low, high = (-2 ** (bits - 1), 2 ** (bits - 1) - 1) if signed else (0, 2 ** bits - 1)
    return (low if entry.low is None else entry.low, high if entry.high is None else entry.high)


def _integer(text: str, node_id: int) -> int | None:
    text = text.strip()
    if not text:
        return None
    text = re.sub(r'\$NODEID', str(node_id), text, flags=re.IGNORECASE)
    return sum(int(term, 0) for term in text.replace(' ', '').split('+'))


def parse_eds(text: str, source: str = '<eds>', node_id: int = 0
              ) -> dict[tuple[int, int], DictEntry]:
    """Every variable of an EDS/DCF (sections ``[XXXX]`` of ObjectType 7 and
    ``[XXXXsubY]``) with a data type in `TYPES`; $NODEID counts as `node_id`.

    Raises:
        EdsError: not an INI file, or an entry with no DataType/AccessType.
    """
    ini = configparser.ConfigParser(interpolation=None, strict=False)
    ini.optionxform = str
    try:
        ini.read_string(text)
    except configparser.Error as exc:
        raise EdsError(f'{source}: not an EDS/DCF file ({exc})') from exc
    entries = {}
    for section in ini.sections():
        match = re.fullmatch(r'([0-9A-Fa-f]{4})(?:sub([0-9A-Fa-f]{1,2}))?', section)
        if match is None:
            continue
        values = ini[section]
        if match.group(2) is None and values.get('ObjectType', '0x7').strip() not in \
                ('0x7', '7'):
            continue                         # a record or array: its subs carry the data
        try:
            code = int(values['DataType'], 0)
            access = values['AccessType'].strip().lower()
        except KeyError as exc:
            raise EdsError(f'{source}: [{section}] has no {exc.args[0]}') from exc
        if code not in TYPES:
            continue
        index, sub = int(match.group(1), 16), int(match.group(2) or '0', 16)
        default = _integer(values.get('DefaultValue', ''), node_id)
        value = _integer(values.get('ParameterValue', ''), node_id)
        entries[(index, sub)] = DictEntry(
            index, sub, values.get('ParameterName', '').strip(), TYPES[code][0], access,
            values.get('PDOMapping', '0').strip() == '1',
            _integer(values.get('LowLimit', ''), node_id),
            _integer(values.get('HighLimit', ''), node_id), default,
            None if value == default else value)
    return entries


def _key(index: int, subindex: int) -> str:
    return f'0x{index:04X}:{subindex}'


def to_yaml(entries: dict[tuple[int, int], DictEntry], source: dict[str, str]) -> str:
    """An extract as the package keeps it (`load_dictionary` reads it back)."""
    rows = {}
    for (index, sub), e in sorted(entries.items()):
        row = {'name': e.name, 'type': e.data_type, 'access': e.access, 'pdo': e.pdo_mapping}
        row.update({k: v for k, v in (('low', e.low), ('high', e.high),
                                      ('default', e.default), ('value', e.value))
                    if v is not None})
        rows[_key(index, sub)] = row
    head = yaml.safe_dump({'source': source}, sort_keys=False, allow_unicode=True,
                          width=200)
    return head + yaml.safe_dump({'entries': rows}, sort_keys=False, allow_unicode=True,
                                 default_flow_style=None, width=200)


def load_dictionary(path: Path | None = None) -> dict[tuple[int, int], DictEntry]:
    """The extract (the package's, config/devices/epos4_fw0170.yaml, unless `path`).

    Raises:
        EdsError: a key or a field it cannot read (named).
    """
    from vsa_ros.paths import config_file
    path = path or config_file(DEFAULT_FILE)
    data = yaml.safe_load(Path(path).read_text(encoding='utf-8'))
    entries = {}
    for key, row in (data or {}).get('entries', {}).items():
        try:
            index, sub = (int(part, 0) for part in str(key).split(':'))
            entries[(index, sub)] = DictEntry(
                index, sub, row['name'], row['type'], row['access'], bool(row['pdo']),
                row.get('low'), row.get('high'), row.get('default'), row.get('value'))
        except (KeyError, ValueError, TypeError) as exc:
            raise EdsError(f'{path}: entries.{key}: {exc!r}') from exc
        if row['type'] not in _FMT:
            raise EdsError(f'{path}: entries.{key}.type={row["type"]!r}: not one of '
                           f'{sorted(_FMT)}')
    return entries


@functools.cache
def drive_dictionary() -> dict[tuple[int, int], DictEntry]:
    """The package's extract, read once per process (the driver's and emulator's)."""
    return load_dictionary()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='python -m vsa_ros.epos4.dictionary',
                                     description='the extract of the entries vsa_ros uses '
                                     'from an EPOS4 EDS/DCF')
    parser.add_argument('eds', type=Path)
    parser.add_argument('--out', type=Path, help='the YAML extract (default: stdout)')
    parser.add_argument('--source', action='append', default=[], metavar='KEY=VALUE',
                        help='where the file came from (recorded in the extract)')
    args = parser.parse_args(argv)
    try:
        entries = parse_eds(args.eds.read_text(encoding='latin-1'), str(args.eds))
    except (OSError, EdsError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    missing = [_key(*k) for k in USED if k not in entries]
    source = dict(item.split('=', 1) for item in args.source)
    source.setdefault('file', args.eds.name)
    text = to_yaml({k: entries[k] for k in USED if k in entries}, source)
    if args.out:
        args.out.write_text(text, encoding='utf-8')
    else:
        sys.stdout.write(text)
    if missing:
        print(f'not in {args.eds}: {missing}', file=sys.stderr)
    return 1 if missing else 0


if __name__ == '__main__':
    sys.exit(main())
