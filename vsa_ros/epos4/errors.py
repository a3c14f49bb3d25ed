"""Errors of the EPOS4 / CANopen layer; each carries its wire code and names the node.

    Epos4Error
     ├── CommunicationTimeout   no answer (SDO, boot-up, state change) within its timeout
     ├── SdoAbort(code)         the drive refused an SDO transfer (CiA 301 abort code)
     ├── DriveFault(error_code) the drive is in Fault (EPOS4 error code, EMCY/0x603F)
     └── HeartbeatLost          the drive's heartbeat stopped
"""

from __future__ import annotations

__all__ = ['Epos4Error', 'CommunicationTimeout', 'SdoAbort', 'DriveFault', 'HeartbeatLost',
           'SDO_ABORT_TEXT', 'EPOS4_ERROR_TEXT', 'abort_text', 'error_text']

#: SDO abort codes the EPOS4 uses (Communication Guide, Table 6-20).
SDO_ABORT_TEXT = {
    0x05030000: 'toggle bit not alternated', 0x05040000: 'SDO protocol timed out',
    0x05040001: 'command specifier unknown', 0x05040004: 'CRC error',
    0x06010000: 'unsupported access', 0x06010001: 'read of a write-only object',
    0x06010002: 'write to a read-only object', 0x06010003: 'subindex cannot be written',
    0x06010004: 'SDO complete access not supported', 0x06020000: 'object does not exist',
    0x06040041: 'object not mappable to PDO', 0x06040042: 'PDO length exceeded',
    0x06040043: 'general parameter incompatibility',
    0x06040047: 'general internal incompatibility', 0x06060000: 'hardware error',
    0x06070010: 'data type / length mismatch', 0x06070013: 'length of service parameter too low',
    0x06090011: 'subindex does not exist', 0x06090030: 'value range exceeded',
    0x08000000: 'general error', 0x08000020: 'data cannot be transferred or stored',
    0x08000022: 'data cannot be transferred because of the present device state',
    0x0F00FFBE: 'password incorrect', 0x0F00FFBF: 'illegal command',
    0x0F00FFC0: 'wrong NMT state',
}

#: EPOS4 device error codes (0x603F / EMCY), the ones a driver meets most.
EPOS4_ERROR_TEXT = {
    0x0000: 'no error', 0x1000: 'generic error', 0x2310: 'overcurrent',
    0x2320: 'power stage protection', 0x3210: 'overvoltage', 0x3220: 'undervoltage',
    0x4210: 'thermal overload (power stage)', 0x4380: 'thermal motor overload',
    0x5113: 'logic supply voltage too low', 0x6320: 'software parameter error',
    0x7320: 'position sensor error', 0x7380: 'position sensor breach',
    0x8110: 'CAN overrun (object lost)', 0x8111: 'CAN overrun', 0x8120: 'CAN passive mode',
    0x8130: 'CAN heartbeat error (master heartbeat lost)', 0x8150: 'CAN PDO COB-ID collision',
    0x81FD: 'CAN bus off', 0x81FE: 'CAN Rx queue overflow', 0x81FF: 'CAN Tx queue overflow',
    0x8210: 'CAN PDO length error', 0x8250: 'RPDO timeout', 0x8611: 'following error',
    0x8A80: 'negative limit switch', 0x8A81: 'positive limit switch',
    0x8A82: 'software position limit', 0xFF01: 'system overloaded (warning)',
    0xFF02: 'watchdog',
}

#: Faults whose recovery needs an NMT reset communication before the fault reset.
COMMUNICATION_FAULTS = frozenset({0x8120, 0x8130, 0x81FD, 0x81FE, 0x81FF})


def abort_text(code: int) -> str:
    return SDO_ABORT_TEXT.get(code, 'unknown abort code')


def error_text(code: int) -> str:
    return EPOS4_ERROR_TEXT.get(code, 'unknown EPOS4 error')


class Epos4Error(Exception):
    """Base of this layer. `node_id` is the drive concerned (0 = the bus)."""

    def __init__(self, node_id: int, message: str) -> None:
        self.node_id = node_id
        super().__init__(f'node {node_id}: {message}')


class CommunicationTimeout(Epos4Error):
    pass


class SdoAbort(Epos4Error):
    def __init__(self, node_id: int, index: int, subindex: int, code: int) -> None:
        self.index, self.subindex, self.code = index, subindex, code
        super().__init__(node_id, f'SDO 0x{index:04X}:{subindex:02X} aborted with 0x{code:08X} '
                                  f'({abort_text(code)})')


class DriveFault(Epos4Error):
    def __init__(self, node_id: int, error_code: int, detail: str = '') -> None:
        self.error_code = error_code
        super().__init__(node_id, f'drive fault 0x{error_code:04X} ({error_text(error_code)})'
                                  + (f': {detail}' if detail else ''))


class HeartbeatLost(Epos4Error):
    pass
