"""The EPOS4's dictionary as data (config/devices/epos4_fw0170.yaml, from maxon's DCF): the
EDS reader, the driver's objects and the emulator's dictionary checked against it, and the
driver's boot checks that follow from it (0x60A9, 0x3000:05, 0x60C2, its parameter ranges)."""

import itertools
import time

import can
import pytest

from vsa_ros.epos4 import DriveConfig, Epos4Bus, Epos4Error, SdoAbort, VirtualEpos4
from vsa_ros.epos4.busload import interpolation_period_ms, whole_ms_rate_hz
from vsa_ros.epos4.dictionary import EdsError, load_dictionary, parse_eds, type_range, USED
from vsa_ros.epos4.master import CanopenMaster
from vsa_ros.epos4.objects import OBJECTS

DICTIONARY = load_dictionary()
_n = itertools.count()

EDS = """
[DeviceInfo]
VendorName=ours
[1017]
ParameterName=Producer heartbeat time
ObjectType=0x7
DataType=0x6
AccessType=rw
DefaultValue=0
[1400]
SubNumber=2
ParameterName=RPDO1 communication
ObjectType=0x9
[1400sub1]
ParameterName=COB-ID
ObjectType=0x7
DataType=0x7
AccessType=rw
DefaultValue=$NODEID+0x200
ParameterValue=$NODEID+0x200
[1400sub2]
ParameterName=Transmission type
ObjectType=0x7
DataType=0x5
AccessType=rw
DefaultValue=255
ParameterValue=1
[6060]
ParameterName=Modes of operation
ObjectType=0x7
DataType=0x2
AccessType=rww
LowLimit=-6
HighLimit=0x0A
PDOMapping=1
"""


def test_an_eds_is_read_with_types_access_limits_and_node_id():
    entries = parse_eds(EDS, node_id=5)
    assert set(entries) == {(0x1017, 0), (0x1400, 1), (0x1400, 2), (0x6060, 0)}
    assert entries[(0x1400, 1)].default == 0x205 and entries[(0x1400, 1)].data_type == 'U32'
    # a DCF's ParameterValue: what that drive was set to, kept where it differs
    assert entries[(0x1400, 1)].value is None and entries[(0x1400, 2)].value == 1
    assert entries[(0x1017, 0)].value is None
    mode = entries[(0x6060, 0)]
    assert (mode.data_type, mode.access, mode.pdo_mapping, mode.low, mode.high) == \
        ('I8', 'rww', True, -6, 10)
    assert mode.writable and mode.readable and not mode.accepts(11) and mode.accepts(-6)
    with pytest.raises(EdsError, match=r'\[1017\] has no AccessType'):
        parse_eds(EDS.replace('AccessType=rw\nDefaultValue=0', 'DefaultValue=0'), 'x.eds')


def test_the_extract_names_its_source_and_has_every_entry_vsa_ros_uses():
    from vsa_ros.paths import config_file
    text = config_file('devices/epos4_fw0170.yaml').read_text()
    assert 'Roboprotos/maxon_epos4_ros1' in text and 'commit: d2a7251' in text
    assert set(USED) <= set(DICTIONARY)


def test_the_identity_the_driver_expects_is_the_dcfs_drives():
    """0x1018 as maxon's DCF has the drive's values: the constants commissioning checks."""
    from vsa_ros.epos4.objects import EPOS4_PRODUCT_CODE, EPOS4_REVISION, MAXON_VENDOR_ID
    assert DICTIONARY[(0x1018, 1)].value == MAXON_VENDOR_ID
    assert DICTIONARY[(0x1018, 2)].value == EPOS4_PRODUCT_CODE
    assert DICTIONARY[(0x1018, 3)].value == EPOS4_REVISION


def test_every_object_the_driver_uses_has_the_drives_type():
    for name, o in OBJECTS.items():
        entry = DICTIONARY[(o.index, o.subindex)]
        assert entry.fmt == o.fmt, (name, entry)


#: What the driver writes at boot (SDO), what its RPDO carries and its TPDOs.
WRITTEN = ('producer_heartbeat_time', 'consumer_heartbeat_time', 'profile_velocity',
           'profile_acceleration', 'profile_deceleration', 'quick_stop_deceleration',
           'software_limit_min', 'software_limit_max', 'following_error_window',
           'modes_of_operation', 'interpolation_period', 'interpolation_index',
           'rpdo1_cob_id', 'rpdo1_transmission', 'rpdo1_count', 'rpdo1_entry1',
           'tpdo1_count', 'tpdo2_entry3')
RPDO, TPDO = ('controlword', 'target_position'), ('statusword', 'position_actual',
                                                   'velocity_actual', 'analog_input_1',
                                                   'analog_input_2')


def test_the_driver_writes_and_maps_only_what_the_drive_allows():
    entry = {n: DICTIONARY[(o.index, o.subindex)] for n, o in OBJECTS.items()}
    assert [n for n in WRITTEN if not entry[n].writable] == []
    assert [n for n in RPDO if not (entry[n].writable and entry[n].pdo_mapping)] == []
    assert [n for n in TPDO if not (entry[n].readable and entry[n].pdo_mapping)] == []


def test_the_emulators_dictionary_is_the_drives():
    emulator = VirtualEpos4(can.Bus(interface='virtual', channel=f'dict_{next(_n)}'), 1)
    assert set(emulator._od) == {(o.index, o.subindex) for o in OBJECTS.values()}
    for key, mine in emulator._od.items():
        drive = DICTIONARY[key]
        assert (mine.fmt, mine.writable, mine.low, mine.high, mine.mappable) == \
            (drive.fmt, drive.writable, drive.low, drive.high, drive.pdo_mapping), drive
    emulator.bus.shutdown()


@pytest.fixture
def drive_on_a_bus():
    channel = f'dict_{next(_n)}_{time.monotonic_ns()}'
    emulator_bus, bus = (can.Bus(interface='virtual', channel=channel) for _ in range(2))
    emulator = VirtualEpos4(emulator_bus, 3)
    emulator.start()
    yield emulator, bus
    emulator.stop()
    emulator_bus.shutdown()
    bus.shutdown()


def test_the_emulator_refuses_over_sdo_what_the_drive_refuses(drive_on_a_bus):
    emulator, bus = drive_on_a_bus
    master = CanopenMaster(bus, 127)
    try:
        assert master.read(3, OBJECTS['product_code']) == 0x65520000
        assert master.read(3, OBJECTS['main_sensor_resolution']) == 4 * 512
        for name, value, code in (('statusword', 0x0006, 0x06010002),
                                  ('profile_velocity', 50001, 0x06090030),
                                  ('interpolation_period', 101, 0x06090030),
                                  ('rpdo1_count', 13, 0x06040042)):
            with pytest.raises(SdoAbort) as info:
                master.write(3, OBJECTS[name], value)
            assert info.value.code == code, name
        master.write(3, OBJECTS['interpolation_period'], 100)
        master.write(3, OBJECTS['encoder_pulses'], 1024)        # the resolution follows
        assert master.read(3, OBJECTS['main_sensor_resolution']) == 4096
    finally:
        master.close()


@pytest.mark.parametrize('name, value, text', [
    ('velocity_unit', 0x00B44800, r'velocity unit \(0x60A9\) = 0x00B44800, not rpm'),
    ('main_sensor_resolution', 1024, r'main sensor resolution \(0x3000:05\) = 1024 inc/rev, '
                                     'not 4 x 512'),
])
def test_boot_refuses_a_drive_whose_units_are_not_the_drivers(drive_on_a_bus, name, value,
                                                               text):
    emulator, bus = drive_on_a_bus
    emulator.configure(name, value)               # stored: it survives the boot's reset
    network = Epos4Bus(bus, [DriveConfig(3, 'motor_upper')], cycle_hz=500.0)
    try:
        with pytest.raises(Epos4Error, match=text):
            network.drives['motor_upper'].boot()
    finally:
        network.master.close()


def test_csp_boot_sets_the_interpolation_period_to_the_sync_period(drive_on_a_bus):
    emulator, bus = drive_on_a_bus
    network = Epos4Bus(bus, [DriveConfig(3, 'motor_upper')], cycle_hz=250.0)
    try:
        network.drives['motor_upper'].boot()
        assert emulator._val('interpolation_period') == 4
        assert emulator._val('interpolation_index') == -3
    finally:
        network.master.close()
    assert interpolation_period_ms(1000.0) == 1 and whole_ms_rate_hz(640.0) == 500.0
    with pytest.raises(ValueError, match=r'cycle_hz=640: .* not 1.562 ms; 500 Hz'):
        interpolation_period_ms(640.0)


@pytest.mark.parametrize('kwargs, text', [
    ({'profile_velocity_rad_s': 100.0},
     r'motor_upper.profile_velocity_rad_s=100.0: 143239 rpm at the drive \(0x6081 Profile '
     r'velocity\), beyond its 1 ... 50000: at most 34.91 rad/s'),
    ({'gear_ratio': 1e4}, r'motor_upper.profile_velocity_rad_s=3.0: 286479 rpm .* at most '
                          r'0.5236 rad/s with gear_ratio 10000'),
    ({'encoder_pulses': 500_000, 'max_rad': 100.0},
     r'motor_upper.max_rad=100.0: 4774648293 inc at the drive \(0x607D Max position limit\), '
     r'beyond its -2147483648 ... 2147483647: at most 44.98 rad'),
])
def test_parameters_beyond_the_drives_limits_are_refused_in_their_unit(kwargs, text):
    with pytest.raises(ValueError, match=text):
        DriveConfig(1, 'motor_upper', **kwargs)


def test_type_ranges_stand_where_the_dictionary_gives_no_limits():
    assert type_range(DICTIONARY[(0x607A, 0)]) == (-2 ** 31, 2 ** 31 - 1)
    assert type_range(DICTIONARY[(0x6081, 0)]) == (1, 50000)
