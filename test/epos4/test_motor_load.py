"""The motor current as a cable tension, and a stall or jammed cable named from it: the
pure conversion and watch, then over CANopen (the current in TPDO3 of a VirtualEpos4)."""

import itertools
import math
import time

import can
import pytest

from vsa_ros.epos4 import DriveConfig, Epos4Bus, VirtualEpos4
from vsa_ros.epos4.cia402 import State
from vsa_ros.epos4.motor_load import (
    CURRENT_RESOLUTION_A,
    JAM_TIME_S,
    LoadWatch,
    MotorLoad,
    STALL_TIME_S,
)
from vsa_ros.epos4.virtual_drive import MOTOR_DATA

LOAD = MotorLoad(0.0178, 150.0, 0.7, 0.011972)


def test_tension_and_current_are_inverse_and_the_band_holds_both_directions():
    amps = LOAD.current_a(40.0)
    assert LOAD.tension_n(amps) == pytest.approx(40.0)
    assert amps == pytest.approx(40.0 * 0.011972 / (0.0178 * 150 * 0.7))
    low, high = LOAD.band_n(amps)
    # winding in gives 40 N; the same current back-driven holds up to 40 / 0.7^2
    assert low < 40.0 < high
    assert high == pytest.approx((amps + CURRENT_RESOLUTION_A) * LOAD.newton_per_amp / 0.49)
    unknown = MotorLoad(0.0, 150.0, 0.7, 0.011972)
    assert math.isnan(unknown.tension_n(0.3)) and not unknown.known


def test_a_stall_is_named_once_after_it_lasts_and_again_after_it_cleared():
    watch = LoadWatch('motor_upper', current_limit_a=2.0, jam_tension_n=65.0)
    assert watch.update(0.0, 1.95, 20.0, 0.02) is None                     # just started
    said = watch.update(STALL_TIME_S + 0.01, 1.95, 20.0, 0.02)
    assert said and 'motor_upper stalled' in said and '2.00 A limit' in said
    assert watch.update(STALL_TIME_S + 0.02, 1.95, 20.0, 0.02) is None     # once
    assert watch.update(1.0, 0.3, 20.0, 0.0) is None                        # cleared
    assert watch.update(1.1, 1.95, 20.0, 0.02) is None
    assert 'stalled' in watch.update(1.11 + STALL_TIME_S, 1.95, 20.0, 0.02)


def test_high_current_on_target_is_no_stall_and_a_held_high_tension_is_a_jam():
    watch = LoadWatch('motor_lower', current_limit_a=2.0, jam_tension_n=65.0)
    for t in (0.0, 0.5, 1.0):
        assert watch.update(t, 1.95, 50.0, 0.0) is None      # at its target: holding, fine
    assert watch.update(2.0, 0.6, 80.0, 0.0) is None
    said = watch.update(2.01 + JAM_TIME_S, 0.6, 80.0, 0.0)
    assert said and 'cable tension 80.0 N' in said and '65 N' in said and 'jammed' in said
    off = LoadWatch('m', current_limit_a=2.0, jam_tension_n=0.0)
    assert off.update(0.0, 0.6, 1e4, 0.0) is None and off.update(9.0, 0.6, 1e4, 0.0) is None


_channels = itertools.count()


@pytest.fixture
def rig():
    channel = f'motor_load_{next(_channels)}_{time.monotonic_ns()}'
    emulated_bus = can.Bus(interface='virtual', channel=channel)
    drive = VirtualEpos4(emulated_bus, 1)
    drive.start()
    master_bus = can.Bus(interface='virtual', channel=channel)
    bus = Epos4Bus(master_bus, [DriveConfig(1, 'motor_upper')], cycle_hz=500.0)
    bus.start()
    yield bus.drives['motor_upper'], drive
    bus.close()
    drive.stop()
    emulated_bus.shutdown()
    master_bus.shutdown()


def _wait(predicate, timeout=3.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.005)
    return predicate()


def test_the_current_comes_in_the_process_data_as_the_tension_it_implies(rig):
    drive, emulated = rig
    assert drive.load.torque_constant_nm_per_a == pytest.approx(
        MOTOR_DATA['torque_constant'] * 1e-6)                   # read at boot (0x3001:05)
    assert drive.current_limit_a == pytest.approx(MOTOR_DATA['output_current_limit'] / 1000)
    drive.enable()
    amps = drive.load.current_a(30.0)                          # a 30 N cable
    emulated.set_load(amps * drive.load.torque_constant_nm_per_a)
    assert _wait(lambda: abs(drive.status().current_a - amps) < 0.0015)
    assert drive.status().tension_n == pytest.approx(30.0, abs=0.15)


def test_a_stalled_motor_shows_its_current_limit_and_its_lag(rig):
    drive, emulated = rig
    drive.enable()
    emulated.stalled = True
    start = drive.status().position_rad
    drive.set_target(start + 0.03)                  # inside the following-error window
    assert _wait(lambda: drive.status().current_a >= 0.9 * drive.current_limit_a)
    s = drive.status()
    assert s.lag_rad > 0.005 and s.state is State.OPERATION_ENABLED
    watch = LoadWatch('motor_upper', drive.current_limit_a, 65.0)
    now = time.monotonic()
    assert watch.update(now, s.current_a, s.tension_n, s.lag_rad) is None
    later = now + STALL_TIME_S + 0.01
    assert 'stalled' in watch.update(later, s.current_a, s.tension_n, s.lag_rad)
    drive.hold()                                    # what the node does: no more push
    assert _wait(lambda: abs(drive.status().current_a) < 0.9 * drive.current_limit_a)
