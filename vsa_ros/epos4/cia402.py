"""CiA 402 drive state machine as tables: statusword -> state, state -> next controlword."""

from __future__ import annotations

import enum

__all__ = ['State', 'decode_state', 'Cw', 'next_controlword', 'SW_TARGET_REACHED',
           'SW_SETPOINT_ACK', 'SW_FOLLOWING_ERROR', 'SW_FAULT']

SW_FAULT = 1 << 3
SW_TARGET_REACHED = 1 << 10
SW_SETPOINT_ACK = 1 << 12          # PPM: set-point acknowledge
SW_FOLLOWING_ERROR = 1 << 13


class State(enum.Enum):
    NOT_READY_TO_SWITCH_ON = 'not ready to switch on'
    SWITCH_ON_DISABLED = 'switch on disabled'
    READY_TO_SWITCH_ON = 'ready to switch on'
    SWITCHED_ON = 'switched on'
    OPERATION_ENABLED = 'operation enabled'
    QUICK_STOP_ACTIVE = 'quick stop active'
    FAULT_REACTION_ACTIVE = 'fault reaction active'
    FAULT = 'fault'


#: (mask, value, state), checked in order (canopen's State402.SW_MASK, CiA 402 Table 30).
_STATES = (
    (0x004F, 0x0000, State.NOT_READY_TO_SWITCH_ON),
    (0x004F, 0x0040, State.SWITCH_ON_DISABLED),
    (0x006F, 0x0021, State.READY_TO_SWITCH_ON),
    (0x006F, 0x0023, State.SWITCHED_ON),
    (0x006F, 0x0027, State.OPERATION_ENABLED),
    (0x006F, 0x0007, State.QUICK_STOP_ACTIVE),
    (0x004F, 0x000F, State.FAULT_REACTION_ACTIVE),
    (0x004F, 0x0008, State.FAULT),
)

#: The statusword a drive reports in each state (low byte; bit 4 'voltage enabled' added).
STATUSWORD = {
    State.NOT_READY_TO_SWITCH_ON: 0x0000, State.SWITCH_ON_DISABLED: 0x0040,
    State.READY_TO_SWITCH_ON: 0x0031, State.SWITCHED_ON: 0x0033,
    State.OPERATION_ENABLED: 0x0037, State.QUICK_STOP_ACTIVE: 0x0017,
    State.FAULT_REACTION_ACTIVE: 0x001F, State.FAULT: 0x0018,
}


def decode_state(statusword: int) -> State:
    """The drive state a statusword reports (upper bits ignored)."""
    for mask, value, state in _STATES:
        if statusword & mask == value:
            return state
    raise ValueError(f'statusword=0x{statusword:04X}: no CiA 402 state')


class Cw:
    """Controlword commands (bits 0-3, 7) with their CiA 402 transition numbers."""

    SHUTDOWN = 0x0006            # 2, 6, 8
    SWITCH_ON = 0x0007           # 3
    ENABLE_OPERATION = 0x000F    # 4, 16
    DISABLE_VOLTAGE = 0x0000     # 7, 9, 10, 12
    QUICK_STOP = 0x0002          # 7, 10, 11
    FAULT_RESET = 0x0080         # 15 (rising edge of bit 7)
    NEW_SETPOINT = 0x0010        # PPM bit 4 (rising edge)
    CHANGE_IMMEDIATELY = 0x0020  # PPM bit 5


#: Toward OPERATION_ENABLED: the controlword that makes the next transition.
_TOWARD_ENABLED = {
    State.SWITCH_ON_DISABLED: Cw.SHUTDOWN, State.READY_TO_SWITCH_ON: Cw.SWITCH_ON,
    State.SWITCHED_ON: Cw.ENABLE_OPERATION, State.OPERATION_ENABLED: Cw.ENABLE_OPERATION,
    State.QUICK_STOP_ACTIVE: Cw.DISABLE_VOLTAGE,
}


def next_controlword(state: State) -> int:
    """Controlword for the next step toward OPERATION_ENABLED.

    Raises:
        ValueError: from FAULT / fault reaction / not ready there is no step to take (a fault
            is reset explicitly, never on the way to enabling).
    """
    try:
        return _TOWARD_ENABLED[state]
    except KeyError:
        raise ValueError(f'no transition toward operation enabled from {state.value}') from None
