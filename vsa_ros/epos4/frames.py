"""CANopen frames as (COB-ID, bytes): NMT, SYNC, heartbeat, expedited SDO, EMCY, PDOs.

Pure encode/decode, so the protocol is tested byte for byte without a bus (CiA 301 §7).
"""

from __future__ import annotations

import dataclasses
import struct

__all__ = ['Frame', 'NMT_START', 'NMT_STOP', 'NMT_PRE_OPERATIONAL', 'NMT_RESET_NODE',
           'NMT_RESET_COMMUNICATION', 'NMT_STATE_OPERATIONAL', 'NMT_STATE_PRE_OPERATIONAL',
           'nmt', 'sync', 'heartbeat', 'decode_heartbeat',
           'sdo_upload_request', 'sdo_download_request', 'SdoResponse', 'decode_sdo_response',
           'sdo_upload_response', 'sdo_download_response', 'sdo_abort', 'decode_sdo_request',
           'SdoRequest', 'emcy', 'Emcy', 'decode_emcy', 'COB']

Frame = tuple[int, bytes]

NMT_START, NMT_STOP, NMT_PRE_OPERATIONAL = 0x01, 0x02, 0x80
NMT_RESET_NODE, NMT_RESET_COMMUNICATION = 0x81, 0x82
#: NMT states as the heartbeat reports them.
NMT_STATE_OPERATIONAL, NMT_STATE_PRE_OPERATIONAL = 0x05, 0x7F
HEARTBEAT_STATE = {0x00: 'boot-up', 0x04: 'stopped', 0x05: 'operational',
                   0x7F: 'pre-operational'}


class COB:
    """Function codes of the predefined connection set (add the node id)."""

    NMT, SYNC, EMCY = 0x000, 0x080, 0x080
    TPDO1, RPDO1, TPDO2, RPDO2, TPDO3 = 0x180, 0x200, 0x280, 0x300, 0x380
    SDO_TX, SDO_RX, HEARTBEAT = 0x580, 0x600, 0x700


def nmt(command: int, node_id: int = 0) -> Frame:
    """NMT command to one node (or all with node 0)."""
    return COB.NMT, bytes([command, node_id])


def sync() -> Frame:
    return COB.SYNC, b''


def heartbeat(node_id: int, state: int) -> Frame:
    return COB.HEARTBEAT + node_id, bytes([state])


def decode_heartbeat(data: bytes) -> str:
    return HEARTBEAT_STATE.get(data[0] & 0x7F, f'unknown 0x{data[0]:02X}')


def _mux(index: int, subindex: int) -> bytes:
    return struct.pack('<HB', index, subindex)


def sdo_upload_request(node_id: int, index: int, subindex: int) -> Frame:
    return COB.SDO_RX + node_id, bytes([0x40]) + _mux(index, subindex) + bytes(4)


def sdo_download_request(node_id: int, index: int, subindex: int, data: bytes) -> Frame:
    """Expedited download of 1-4 bytes: command 0x23/0x27/0x2B/0x2F."""
    if not 1 <= len(data) <= 4:
        raise ValueError(f'{len(data)} bytes: an expedited SDO carries 1 to 4')
    command = 0x23 | ((4 - len(data)) << 2)
    return COB.SDO_RX + node_id, bytes([command]) + _mux(index, subindex) + \
        bytes(data) + bytes(4 - len(data))


@dataclasses.dataclass(frozen=True)
class SdoResponse:
    index: int
    subindex: int
    data: bytes = b''             # upload: the value's bytes
    abort_code: int | None = None


def decode_sdo_response(data: bytes) -> SdoResponse:
    """A server's reply: upload data, download confirmation or abort.

    Raises:
        ValueError: not an expedited response this client understands.
    """
    if len(data) != 8:
        raise ValueError(f'SDO response of {len(data)} bytes: must be 8')
    command = data[0]
    index, subindex = struct.unpack_from('<HB', data, 1)
    if command == 0x80:
        return SdoResponse(index, subindex, abort_code=struct.unpack_from('<I', data, 4)[0])
    if command == 0x60:
        return SdoResponse(index, subindex)
    if command & 0xE0 == 0x40 and command & 0x02:          # expedited upload
        size = 4 - ((command >> 2) & 0x03) if command & 0x01 else 4
        return SdoResponse(index, subindex, bytes(data[4:4 + size]))
    raise ValueError(f'SDO command 0x{command:02X} not supported (segmented transfer?)')


@dataclasses.dataclass(frozen=True)
class SdoRequest:
    upload: bool
    index: int
    subindex: int
    data: bytes = b''


def decode_sdo_request(data: bytes) -> SdoRequest:
    """A client's request, as the server (the virtual drive) sees it.

    Raises:
        ValueError: a command other than expedited upload/download.
    """
    command = data[0]
    index, subindex = struct.unpack_from('<HB', data, 1)
    if command == 0x40:
        return SdoRequest(True, index, subindex)
    if command & 0xE3 == 0x23:
        size = 4 - ((command >> 2) & 0x03)
        return SdoRequest(False, index, subindex, bytes(data[4:4 + size]))
    raise ValueError(f'SDO command 0x{command:02X} unknown')


def sdo_upload_response(node_id: int, index: int, subindex: int, data: bytes) -> Frame:
    command = 0x43 | ((4 - len(data)) << 2)
    return COB.SDO_TX + node_id, bytes([command]) + _mux(index, subindex) + bytes(data) + \
        bytes(4 - len(data))


def sdo_download_response(node_id: int, index: int, subindex: int) -> Frame:
    return COB.SDO_TX + node_id, bytes([0x60]) + _mux(index, subindex) + bytes(4)


def sdo_abort(node_id: int, index: int, subindex: int, code: int, *, from_server: bool = True
              ) -> Frame:
    cob = (COB.SDO_TX if from_server else COB.SDO_RX) + node_id
    return cob, bytes([0x80]) + _mux(index, subindex) + struct.pack('<I', code)


@dataclasses.dataclass(frozen=True)
class Emcy:
    error_code: int
    error_register: int
    manufacturer: bytes


def emcy(node_id: int, error_code: int, error_register: int) -> Frame:
    return COB.EMCY + node_id, struct.pack('<HB', error_code, error_register) + bytes(5)


def decode_emcy(data: bytes) -> Emcy:
    """Raises ValueError for a frame that is not 8 bytes long."""
    if len(data) != 8:
        raise ValueError(f'EMCY of {len(data)} bytes: must be 8')
    code, register = struct.unpack_from('<HB', data)
    return Emcy(code, register, bytes(data[3:]))


def pack_pdo(fmt: str, *values: int) -> bytes:
    """PDO payload from mapped values (struct format without byte order, e.g. 'Hi')."""
    return struct.pack('<' + fmt, *values)


def unpack_pdo(fmt: str, data: bytes) -> tuple[int, ...]:
    """Raises ValueError when the payload is not the mapped length."""
    if len(data) != struct.calcsize('<' + fmt):
        raise ValueError(f'PDO of {len(data)} bytes: mapping {fmt!r} needs '
                         f'{struct.calcsize("<" + fmt)}')
    return struct.unpack('<' + fmt, bytes(data))
