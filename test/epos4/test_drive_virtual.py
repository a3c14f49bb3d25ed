"""Epos4Bus / Epos4Drive against VirtualEpos4 on a python-can virtual channel per test."""

import itertools
import math
import time

import can
import pytest

from vsa_ros.epos4 import (
    CommunicationTimeout,
    DriveConfig,
    DriveFault,
    Epos4Bus,
    Epos4Error,
    HeartbeatLost,
    SdoAbort,
    VirtualEpos4,
)
from vsa_ros.epos4.cia402 import State
from vsa_ros.epos4.master import CanopenMaster
from vsa_ros.epos4.objects import Obj, OBJECTS

_channels = itertools.count()


@pytest.fixture
def channel():
    return f'epos4_test_{next(_channels)}_{time.monotonic_ns()}'


@pytest.fixture
def rig(channel):
    buses, drives = [], []

    def make(*configs, cycle_hz=500.0, **virtual_kwargs):
        for c in configs:
            bus = can.Bus(interface='virtual', channel=channel)
            buses.append(bus)
            drives.append(VirtualEpos4(bus, c.node_id, **virtual_kwargs))
            drives[-1].start()
        bus = can.Bus(interface='virtual', channel=channel)
        buses.append(bus)
        return Epos4Bus(bus, configs, cycle_hz=cycle_hz), drives
    yield make
    for d in drives:
        d.stop()
    for b in buses:
        b.shutdown()


def _wait(predicate, timeout=2.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.005)
    return predicate()


UPPER = DriveConfig(1, 'motor_upper', mode='csp')
LOWER = DriveConfig(2, 'motor_lower', mode='ppm')


def test_boot_maps_pdos_and_enables_both_modes(rig):
    bus, (v1, v2) = rig(UPPER, LOWER)
    try:
        assert bus.start() == {'motor_upper': 0.0, 'motor_lower': 0.0}
        for d in bus.drives.values():
            d.enable()
        assert v1.state is State.OPERATION_ENABLED and v2.state is State.OPERATION_ENABLED
        assert v1._val('tpdo2_transmission') == 10 and v1._val('rpdo1_transmission') == 1
        assert v2._val('rpdo1_transmission') == 255
        assert v1._val('consumer_heartbeat_time') == (127 << 16) | 300
        assert v1._val('modes_display') == 8 and v2._val('modes_display') == 1
    finally:
        bus.close()
    assert v1.state is State.SWITCH_ON_DISABLED         # safe state on close


def test_ppm_move_lands_on_target_and_csp_follows_a_stream(rig):
    bus, (v1, v2) = rig(UPPER, LOWER)
    try:
        bus.start()
        for d in bus.drives.values():
            d.enable()
        bus.drives['motor_lower'].set_target(1.5)
        for i in range(1, 51):                          # CSP: a 100 Hz ramp to 1.0 rad
            bus.drives['motor_upper'].set_target(i * 0.02)
            time.sleep(0.01)
        assert _wait(lambda: abs(bus.drives['motor_lower'].status().position_rad - 1.5) < 1e-4)
        assert _wait(lambda: abs(bus.drives['motor_upper'].status().position_rad - 1.0) < 1e-4)
        assert _wait(lambda: v2._sw() & (1 << 10))      # target reached
        bus.drives['motor_lower'].set_target(0.5)       # a second handshake
        assert _wait(lambda: abs(bus.drives['motor_lower'].status().position_rad - 0.5) < 1e-4)
    finally:
        bus.close()


def test_start_never_jerks_from_an_offset_position(rig):
    bus, (v1,) = rig(DriveConfig(1, 'motor_upper', zero_offset_inc=1000))
    v1.position = 50_000.0
    try:
        start = bus.start()['motor_upper']
        bus.drives['motor_upper'].enable()
        time.sleep(0.2)
        assert v1.position == pytest.approx(50_000.0)
        assert start == pytest.approx(49_000 / bus.drives['motor_upper'].units.inc_per_rad)
    finally:
        bus.close()


@pytest.mark.parametrize('obj, code', [
    (Obj(0x2FFF, 0, 'I', 'nothing'), 0x06020000),
    (Obj(0x6041, 5, 'H', 'statusword_sub5'), 0x06090011),
])
def test_sdo_aborts_on_read(rig, obj, code):
    bus, _ = rig(UPPER)
    with pytest.raises(SdoAbort) as info:
        bus.master.read(1, obj)
    assert info.value.code == code
    bus.master.close()


@pytest.mark.parametrize('name, value, code', [('profile_velocity', 0, 0x06090030),
                                               ('statusword', 6, 0x06010002),
                                               ('modes_of_operation', 4, 0x06090030)])
def test_sdo_aborts_on_write(rig, name, value, code):
    bus, _ = rig(UPPER)
    with pytest.raises(SdoAbort, match=f'0x{code:08X}'):
        bus.master.write(1, OBJECTS[name], value)
    bus.master.close()


def test_silent_drive_times_out(rig):
    bus, (v1,) = rig(UPPER)
    v1.reply_sdo = False
    CanopenMaster.SDO_TIMEOUT_S = 0.05
    try:
        with pytest.raises(CommunicationTimeout, match='unanswered'):
            bus.master.read(1, OBJECTS['device_type'])
    finally:
        CanopenMaster.SDO_TIMEOUT_S = 0.3
        bus.master.close()


def test_absent_drive_has_no_boot_up(rig):
    bus, _ = rig(UPPER)
    bus.drives['ghost'] = type(bus.drives['motor_upper'])(bus.master, DriveConfig(9, 'ghost'))
    CanopenMaster.BOOT_TIMEOUT_S = 0.2
    try:
        with pytest.raises(CommunicationTimeout, match='node 9: no boot-up'):
            bus.drives['ghost'].boot()
    finally:
        CanopenMaster.BOOT_TIMEOUT_S = 2.0
        bus.master.close()


def test_encoder_mismatch_and_unsupported_mode(rig):
    bus, _ = rig(DriveConfig(1, 'motor_upper', encoder_pulses=1024), supported_modes=0x001)
    with pytest.raises(Epos4Error, match="mode='csp' not supported"):
        bus.start()
    bus.master.close()


def test_encoder_mismatch_names_the_parameter(rig):
    bus, _ = rig(DriveConfig(1, 'motor_upper', encoder_pulses=1024))
    with pytest.raises(Epos4Error, match='motor_upper.encoder_pulses=1024'):
        bus.start()
    bus.master.close()


def test_overvoltage_emcy_is_decoded_and_reset_recovers(rig):
    bus, (v1,) = rig(UPPER)
    try:
        bus.start()
        drive = bus.drives['motor_upper']
        drive.enable()
        v1.inject_fault(0x3210, 0x04)
        assert _wait(lambda: drive.state is State.FAULT)
        assert 'overvoltage' in drive.status().last_emcy
        drive.clear_fault()
        drive.enable()
        assert drive.state is State.OPERATION_ENABLED
    finally:
        bus.close()


def test_following_error_faults_and_a_persisting_cause_stays_faulted(rig):
    bus, (v1,) = rig(UPPER)
    try:
        bus.start()
        drive = bus.drives['motor_upper']
        drive.enable()
        v1.stalled = True
        drive.set_target(1.0)
        assert _wait(lambda: drive.state is State.FAULT)
        assert drive.status().error_code == 0x8611
        with pytest.raises(DriveFault, match='persists'):
            drive.clear_fault()
    finally:
        bus.close()


def test_fault_resets_are_bounded(rig):
    bus, (v1,) = rig(UPPER)
    try:
        bus.start()
        drive = bus.drives['motor_upper']
        for _ in range(drive.MAX_FAULT_RESETS):
            v1.inject_fault(0x1000)
            assert _wait(lambda: drive.state is State.FAULT)
            drive.clear_fault()
        v1.inject_fault(0x1000)
        assert _wait(lambda: drive.state is State.FAULT)
        with pytest.raises(DriveFault, match='staying faulted'):
            drive.clear_fault()
    finally:
        bus.close()


def test_lost_master_heartbeat_faults_the_drive_and_recovery_reboots_it(rig):
    bus, (v1,) = rig(UPPER)
    try:
        bus.start()
        drive = bus.drives['motor_upper']
        drive.enable()
        time.sleep(0.3)            # the drive watches only after it has heard one (CiA 301)
        bus.master.stop_heartbeat()
        assert _wait(lambda: drive.state is State.FAULT, timeout=3.0)
        assert drive.status().error_code == 0x8130
        bus.master.start_heartbeat(0.1)
        drive.clear_fault()                       # NMT reset communication, reconfigure, reset
        drive.enable()
        assert drive.state is State.OPERATION_ENABLED
    finally:
        bus.close()


def test_lost_drive_heartbeat_is_reported(rig):
    bus, (v1,) = rig(UPPER)
    try:
        bus.start()
        v1.send_heartbeat = False
        assert _wait(lambda: any(isinstance(e, HeartbeatLost) for e in bus.errors), 3.0)
        assert not bus.drives['motor_upper'].status().alive
    finally:
        bus.close()


@pytest.mark.parametrize('target, text', [(math.nan, 'not a finite'), (math.inf, 'not a finite'),
                                          (9.0, 'outside'), (-1.0, 'outside')])
def test_bad_targets_are_rejected_naming_joint_and_value(rig, target, text):
    bus, _ = rig(UPPER)
    try:
        bus.start()
        with pytest.raises(ValueError, match=f'motor_upper target .*{text}'):
            bus.drives['motor_upper'].set_target(target)
    finally:
        bus.close()


def test_duplicate_node_ids_are_refused(channel):
    bus = can.Bus(interface='virtual', channel=channel)
    with pytest.raises(ValueError, match='must differ'):
        Epos4Bus(bus, [UPPER, DriveConfig(1, 'motor_lower')])
    bus.shutdown()


def test_bus_failure_is_reported_not_swallowed(rig):
    bus, _ = rig(UPPER)
    try:
        bus.start()
        bus.master.bus.shutdown()                    # the adapter goes away
        assert _wait(lambda: any('CAN send' in str(e) for e in bus.errors))
    finally:
        bus._running = False
        bus.master.close()


def test_pdos_are_gated_by_nmt_state(rig):
    bus, (v1,) = rig(UPPER)
    try:
        bus.start()
        drive = bus.drives['motor_upper']
        drive.enable()
        from vsa_ros.epos4 import frames as f
        bus.master.nmt(f.NMT_PRE_OPERATIONAL, 1)
        assert _wait(lambda: v1.nmt_state == 0x7F)
        drive.link.first_position.clear()
        drive.set_target(1.0)                        # RPDOs now ignored by the drive
        time.sleep(0.2)
        assert v1.position == pytest.approx(0.0)
        assert not drive.link.first_position.is_set()             # and it sends no TPDOs
        bus.master.nmt(f.NMT_START, 1)
        assert drive.link.first_position.wait(1.0)
    finally:
        bus.close()


def test_csp_follows_a_streamed_velocity_between_commands_then_holds(rig):
    bus, (v1,) = rig(UPPER)
    try:
        bus.start()
        drive = bus.drives['motor_upper']
        drive.enable()
        drive.set_target(0.2)
        assert _wait(lambda: abs(drive.status().position_rad - 0.2) < 1e-4)
        drive.set_target(0.2, velocity_rad_s=0.5)          # one command, then silence
        time.sleep(0.3)
        from vsa_ros.epos4.setpoints import MAX_EXTRAPOLATION_S
        expected = 0.2 + 0.5 * MAX_EXTRAPOLATION_S
        assert drive.status().position_rad == pytest.approx(expected, abs=2e-3)
        with pytest.raises(ValueError, match='velocity nan'):
            drive.set_target(0.2, velocity_rad_s=math.nan)
    finally:
        bus.close()


@pytest.mark.parametrize('name, value, code', [
    ('rpdo1_count', 13, 0x06040042),                 # more than 12 entries
    ('tpdo1_count', 13, 0x06040042),
    ('tpdo2_count', 13, 0x06040042),
    ('rpdo1_entry1', 0x60410010, 0x06040041),        # the read-only statusword in an RPDO
    ('rpdo1_entry1', 0x60400020, 0x06040043),        # the U16 controlword as 32 bits
    ('tpdo1_entry1', 0x10170010, 0x06040041),        # the heartbeat time: not mappable
    ('tpdo1_entry1', 0x2FFF0020, 0x06040041),        # no such object
])
def test_the_drive_refuses_a_pdo_mapping_an_epos4_refuses(rig, name, value, code):
    bus, (drive,) = rig(UPPER)
    try:
        with pytest.raises(SdoAbort, match=f'0x{code:08X}'):
            bus.master.write(1, OBJECTS[name], value)
        assert bus.master.read(1, OBJECTS['statusword']) == drive._sw()     # still alive
    finally:
        bus.master.close()


def test_a_pdo_longer_than_a_can_frame_is_refused_and_bad_frames_do_not_kill_the_drive(rig):
    bus, (drive,) = rig(UPPER)
    master = bus.master
    try:
        master.write(1, OBJECTS['tpdo2_count'], 0)
        for sub in (1, 2, 3):                         # 3 x I32 = 96 bits
            master.write(1, OBJECTS[f'tpdo2_entry{sub}'], 0x60640020)
        with pytest.raises(SdoAbort, match='0x06040042'):
            master.write(1, OBJECTS['tpdo2_count'], 3)
        master.write(1, OBJECTS['tpdo2_count'], 2)   # 64 bits: one frame, accepted
        assert master.read(1, OBJECTS['tpdo2_count']) == 2
        drive.handle(can.Message(arbitration_id=0x601, data=b'\x40\x00'), time.monotonic())
        drive.handle(can.Message(arbitration_id=0x000, data=b'\x01'), time.monotonic())
        assert master.read(1, OBJECTS['statusword']) == drive._sw()      # it answers on
    finally:
        master.close()


def test_the_current_comes_in_the_process_data_as_the_tension_it_implies(rig):
    from vsa_ros.epos4.virtual_drive import MOTOR_DATA
    bus, (emulated,) = rig(UPPER)
    try:
        bus.start()
        drive = bus.drives['motor_upper']
        assert drive.load.torque_constant_nm_per_a == pytest.approx(
            MOTOR_DATA['torque_constant'] * 1e-6)               # read at boot (0x3001:05)
        assert drive.current_limit_a == pytest.approx(
            MOTOR_DATA['output_current_limit'] / 1000)
        drive.enable()
        amps = drive.load.current_a(30.0)                      # a 30 N cable
        emulated.set_load(amps * drive.load.torque_constant_nm_per_a)
        assert _wait(lambda: abs(drive.status().current_a - amps) < 0.0015, 3.0)
        assert drive.status().tension_n == pytest.approx(30.0, abs=0.15)
    finally:
        bus.close()


def test_a_stalled_motor_shows_its_current_limit_and_its_lag(rig):
    from vsa_ros.epos4.motor_load import LoadWatch, STALL_TIME_S
    bus, (emulated,) = rig(UPPER)
    try:
        bus.start()
        drive = bus.drives['motor_upper']
        drive.enable()
        emulated.stalled = True
        drive.set_target(drive.status().position_rad + 0.03)   # inside the error window
        assert _wait(lambda: drive.status().current_a >= 0.9 * drive.current_limit_a, 3.0)
        s = drive.status()
        assert s.lag_rad > 0.005 and s.state is State.OPERATION_ENABLED
        watch = LoadWatch('motor_upper', drive.current_limit_a, 65.0)
        now = time.monotonic()
        assert watch.update(now, s.current_a, s.tension_n, s.lag_rad) is None
        later = now + STALL_TIME_S + 0.01
        assert 'stalled' in watch.update(later, s.current_a, s.tension_n, s.lag_rad)
        drive.hold()                                # what the node does: no more push
        assert _wait(lambda: abs(drive.status().current_a) < 0.9 * drive.current_limit_a,
                     3.0)
    finally:
        bus.close()
