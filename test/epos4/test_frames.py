"""CANopen frames and CiA 402 tables, byte for byte, no bus."""

import pytest

from vsa_ros.epos4 import frames as f
from vsa_ros.epos4.cia402 import Cw, decode_state, next_controlword, State
from vsa_ros.epos4.errors import abort_text, error_text, SdoAbort
from vsa_ros.epos4.objects import mapping_entry, OBJECTS
from vsa_ros.epos4.units import AxisUnits


def test_nmt_sync_heartbeat():
    assert f.nmt(f.NMT_START, 5) == (0x000, bytes([0x01, 0x05]))
    assert f.nmt(f.NMT_RESET_COMMUNICATION) == (0x000, bytes([0x82, 0x00]))
    assert f.sync() == (0x080, b'')
    assert f.heartbeat(127, 0x05) == (0x77F, b'\x05')
    assert f.decode_heartbeat(b'\x7f') == 'pre-operational'
    assert f.decode_heartbeat(b'\x00') == 'boot-up'


def test_sdo_requests_match_the_epos4_trace():
    # ros2_canopen #236: 60C 40 02 65 00 ... -> 58C 43 02 65 00 25 02 00 00
    assert f.sdo_upload_request(12, 0x6502, 0) == (0x60C, bytes.fromhex('4002650000000000'))
    reply = f.decode_sdo_response(bytes.fromhex('4302650025020000'))
    assert (reply.index, reply.subindex, reply.data) == (0x6502, 0, bytes.fromhex('25020000'))
    one = f.decode_sdo_response(bytes.fromhex('4F98600025000000'))
    assert one.data == b'\x25'


@pytest.mark.parametrize('data, command', [(b'\x01', 0x2F), (b'\x01\x02', 0x2B),
                                           (b'\x01\x02\x03', 0x27), (b'\x01\x02\x03\x04', 0x23)])
def test_expedited_download_commands(data, command):
    cob, payload = f.sdo_download_request(1, 0x6040, 0, data)
    assert cob == 0x601 and payload[0] == command and payload[1:4] == b'\x40\x60\x00'
    req = f.decode_sdo_request(payload)
    assert not req.upload and req.data == data


def test_sdo_abort_round_trip_and_text():
    cob, payload = f.sdo_abort(3, 0x607A, 0, 0x06090030)
    assert cob == 0x583 and payload == bytes.fromhex('807A600030000906')
    reply = f.decode_sdo_response(payload)
    assert reply.abort_code == 0x06090030
    assert abort_text(0x06020000) == 'object does not exist'
    assert '0x06090030 (value range exceeded)' in str(SdoAbort(3, 0x607A, 0, 0x06090030))
    with pytest.raises(ValueError, match='segmented'):
        f.decode_sdo_response(bytes.fromhex('4100100000000000'))


def test_emcy_decode():
    cob, payload = f.emcy(2, 0x8130, 0x10)
    assert cob == 0x082 and payload == bytes.fromhex('3081100000000000')
    e = f.decode_emcy(payload)
    assert (e.error_code, e.error_register) == (0x8130, 0x10)
    assert 'heartbeat' in error_text(e.error_code)
    with pytest.raises(ValueError, match='8'):
        f.decode_emcy(b'\x30\x81')


def test_enable_sequence_and_ppm_handshake_frames():
    cw = [next_controlword(s) for s in (State.SWITCH_ON_DISABLED, State.READY_TO_SWITCH_ON,
                                        State.SWITCHED_ON)]
    assert cw == [0x0006, 0x0007, 0x000F]
    frames = [(0x201, f.pack_pdo('Hi', c, 1234)) for c in cw]
    assert frames[0] == (0x201, bytes.fromhex('0600d2040000'))
    new_setpoint = f.pack_pdo('Hi', Cw.ENABLE_OPERATION | Cw.NEW_SETPOINT
                              | Cw.CHANGE_IMMEDIATELY, -5)
    assert new_setpoint == bytes.fromhex('3f00fbffffff')
    assert f.unpack_pdo('Hi', bytes.fromhex('3716e8030000')) == (0x1637, 1000)
    with pytest.raises(ValueError, match='needs 6'):
        f.unpack_pdo('Hi', b'\x00')


@pytest.mark.parametrize('sw, state', [(0x0040, State.SWITCH_ON_DISABLED),
                                       (0x0250, State.SWITCH_ON_DISABLED),
                                       (0x0231, State.READY_TO_SWITCH_ON),
                                       (0x0233, State.SWITCHED_ON),
                                       (0x0637, State.OPERATION_ENABLED),
                                       (0x0017, State.QUICK_STOP_ACTIVE),
                                       (0x001F, State.FAULT_REACTION_ACTIVE),
                                       (0x0218, State.FAULT), (0x0000,
                                                               State.NOT_READY_TO_SWITCH_ON)])
def test_statusword_decoding_masks_upper_bits(sw, state):
    assert decode_state(sw) is state


def test_no_step_out_of_fault():
    with pytest.raises(ValueError, match='fault'):
        next_controlword(State.FAULT)


def test_mapping_entries_and_units():
    assert mapping_entry('controlword') == 0x60400010
    assert mapping_entry('position_actual') == 0x60640020
    assert mapping_entry('analog_input_1') == 0x31600110
    assert OBJECTS['target_position'].encode(-1) == b'\xff\xff\xff\xff'
    u = AxisUnits(encoder_pulses=1024, gear_ratio=150.0, zero_offset_inc=100)
    assert u.inc_per_rad * 2 * 3.141592653589793 == pytest.approx(614400)
    assert u.to_rad(u.to_inc(1.2345)) == pytest.approx(1.2345, abs=1 / u.inc_per_rad)
    assert u.rpm_from_rad_s(2.094395) == 3000
