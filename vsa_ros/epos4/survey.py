"""Who is on a bus, against the plan: the first step of commissioning. No ROS.

Every node on the bus is reset (NMT reset communication to all) and counted by its boot-up
frames; each one found is identified over SDO (0x1000 device type, 0x1018 vendor, product,
revision, serial; maxon's firmware version is the revision's high word) and compared with
the plan's drives on that bus: missing, unexpected (with the likely mix-up when a planned
node is missing beside it), two nodes on one id, another vendor, product or device profile,
another firmware than the dictionary's (a warning: check the objects against its EDS).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
import dataclasses
import time

from vsa_ros.epos4 import frames as f
from vsa_ros.epos4.errors import Epos4Error
from vsa_ros.epos4.master import CanopenMaster
from vsa_ros.epos4.network import BusConfig
from vsa_ros.epos4.objects import (
    DEVICE_TYPE_402,
    EPOS4_PRODUCT_CODE,
    EPOS4_REVISION,
    MAXON_VENDOR_ID,
    OBJECTS,
)

__all__ = ['Identity', 'Finding', 'Expected', 'scan', 'identify', 'check_bus', 'survey_bus',
           'failed', 'LISTEN_S']

#: How long boot-ups are collected after the reset [s] (an EPOS4 answers within ~20 ms).
LISTEN_S = 0.5
_IDENTITY = ('device_type', 'vendor_id', 'product_code', 'revision_number', 'serial_number')


@dataclasses.dataclass(frozen=True)
class Identity:
    device_type: int
    vendor_id: int
    product_code: int
    revision_number: int
    serial_number: int

    @property
    def firmware(self) -> int:
        return self.revision_number >> 16

    def describe(self) -> str:
        return (f'product 0x{self.product_code:08X}, firmware 0x{self.firmware:04X}, serial '
                f'0x{self.serial_number:08X}')


@dataclasses.dataclass(frozen=True)
class Finding:
    """One line of the report: `level` pass, warn or fail; `subject` a drive or a node."""

    level: str
    subject: str
    text: str

    def line(self) -> str:
        return f'{self.level.upper():4}  {self.subject}: {self.text}'


@dataclasses.dataclass(frozen=True)
class Expected:
    """What every drive of the plan should be (the dictionary's drive by default)."""

    vendor_id: int = MAXON_VENDOR_ID
    product_code: int = EPOS4_PRODUCT_CODE
    firmware: int = EPOS4_REVISION >> 16


def scan(master: CanopenMaster, listen_s: float = LISTEN_S) -> Counter[int]:
    """Reset every node's communication and count the boot-ups per node id: 0 nodes are
    absent, 2 or more are several nodes on one id."""
    counts: Counter[int] = Counter()

    def on_heartbeat(cob: int, data: bytes, _now: float) -> None:
        if data[:1] == b'\x00':
            counts[cob - f.COB.HEARTBEAT] += 1
    for node in range(1, 128):
        master.register(f.COB.HEARTBEAT + node, on_heartbeat)
    master.nmt(f.NMT_RESET_COMMUNICATION, 0)
    time.sleep(listen_s)
    return counts


def identify(master: CanopenMaster, node_id: int) -> Identity:
    """0x1000 and 0x1018:01-04 of one node over SDO (raises Epos4Error)."""
    return Identity(*(master.read(node_id, OBJECTS[name]) for name in _IDENTITY))


def check_bus(config: BusConfig, boot_ups: Counter[int], identities: dict[int, Identity | str],
              expected: Expected = Expected()) -> list[Finding]:
    """The findings of one bus: per planned drive (pass or what is wrong), per unplanned
    node. `identities` holds what `identify` gave, or why it failed."""
    out: list[Finding] = []
    planned = {d.node_id: d.joint for d in config.drives}
    missing = [n for n in planned if not boot_ups[n]]
    unexpected = sorted(n for n in boot_ups if n not in planned)
    where = f'bus {config.name}'
    for node, drive in planned.items():
        subject = f'{drive} (node {node}, {where})'
        if node in missing:
            out.append(Finding('fail', subject, f'missing: no boot-up within {LISTEN_S} s of '
                               'the reset (powered? wired? node id set?)'))
        elif boot_ups[node] > 1:
            out.append(Finding('fail', subject, f'{boot_ups[node]} boot-ups: {boot_ups[node]} '
                               'nodes share this id (give each drive its own)'))
        else:
            out.append(_check_identity(subject, identities[node], expected))
    for node in unexpected:
        found = identities.get(node)
        what = found.describe() if isinstance(found, Identity) else str(found)
        guess = f'; is it {planned[missing[0]]} (node {missing[0]}) with a wrong node id?' \
            if len(missing) == 1 and len(unexpected) == 1 else ''
        out.append(Finding('fail', f'node {node} ({where})',
                           f'unexpected: not in the plan ({what}){guess}'))
    return out


def _check_identity(subject: str, found: Identity | str, expected: Expected) -> Finding:
    if isinstance(found, str):
        return Finding('fail', subject, f'booted but does not answer its identity: {found}')
    wrong = []
    if found.device_type & 0xFFFF != DEVICE_TYPE_402:
        wrong.append(f'device type 0x{found.device_type:08X} is not a CiA 402 drive')
    if found.vendor_id != expected.vendor_id:
        wrong.append(f'vendor 0x{found.vendor_id:08X}, not maxon (0x{expected.vendor_id:08X})')
    if found.product_code != expected.product_code:
        wrong.append(f"product code 0x{found.product_code:08X}, not the plan's "
                     f'0x{expected.product_code:08X} (the drive config/devices describes)')
    if wrong:
        return Finding('fail', subject, '; '.join(wrong) + f' ({found.describe()})')
    if found.firmware != expected.firmware:
        return Finding('warn', subject, f'firmware 0x{found.firmware:04X}, the dictionary is '
                       f'of 0x{expected.firmware:04X}: compare its EDS (python -m '
                       f'vsa_ros.epos4.dictionary) ({found.describe()})')
    return Finding('pass', subject, f'EPOS4 found, {found.describe()}')


def survey_bus(master: CanopenMaster, config: BusConfig, expected: Expected = Expected(),
               listen_s: float = LISTEN_S) -> list[Finding]:
    """Scan one bus, identify what answered (not nodes that share an id: their answers
    mix) and check it against the plan."""
    boot_ups = scan(master, listen_s)
    identities: dict[int, Identity | str] = {}
    for node, count in sorted(boot_ups.items()):
        if count == 1:
            try:
                identities[node] = identify(master, node)
            except Epos4Error as exc:
                identities[node] = str(exc)
    return check_bus(config, boot_ups, identities, expected)


def failed(findings: Sequence[Finding]) -> bool:
    return any(x.level == 'fail' for x in findings)
