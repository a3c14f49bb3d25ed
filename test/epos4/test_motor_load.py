"""The motor current as a cable tension, and a stall or jammed cable named from it (the
pure conversion and watch; over CANopen: test_drive_virtual)."""

import math

import pytest

from vsa_ros.epos4.motor_load import (
    CURRENT_RESOLUTION_A,
    JAM_TIME_S,
    LoadWatch,
    MotorLoad,
    STALL_TIME_S,
)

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
