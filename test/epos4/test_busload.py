"""CAN bit budget against the reference table (DESIGN ref §5)."""

import pytest

from vsa_ros.epos4 import BusConfig, BusOverload, check_plan, DriveConfig
from vsa_ros.epos4.busload import (
    bus_load_pct,
    buses_needed,
    cycle_bits,
    drives_per_bus,
    fastest_cycle_hz,
    frame_bits,
    heartbeat_bits_per_s,
)


@pytest.mark.parametrize('n, nominal, worst', [(0, 47, 55), (2, 63, 75), (6, 95, 115),
                                               (8, 111, 135)])
def test_frame_bits(n, nominal, worst):
    assert frame_bits(n, worst_case=False) == nominal
    assert frame_bits(n) == worst


def test_two_drives_at_1khz_fit_1_mbit():
    bits = cycle_bits(2)
    # SYNC, RPDO1 + TPDO1 per drive, TPDO2 (8 B) + TPDO3 (4 B: the current) every 10th
    assert bits == pytest.approx(55 + 4 * 115 + 2 * (135 + 95) / 10)
    assert bus_load_pct(bits, 1000) < 60.0
    assert bus_load_pct(cycle_bits(2, slow_tpdo_every=1), 1000) > 60.0


def test_the_hand_plan_two_drives_a_bus_at_1khz_nine_buses():
    assert drives_per_bus(1000, 1e6, 70) == 2
    assert drives_per_bus(500, 1e6, 70) == 5
    assert buses_needed(18, 1000, 1e6, 70) == 9
    with pytest.raises(ValueError, match='not one drive fits'):
        buses_needed(18, 5000, 1e6, 70)


def test_fastest_rate_is_the_rate_at_the_limit():
    hb = heartbeat_bits_per_s([50, 50, 100])
    rate = fastest_cycle_hz(2, 1e6, 70, heartbeat_bits_s=hb)
    assert bus_load_pct(cycle_bits(2), rate) + 100 * hb / 1e6 == pytest.approx(70.0)


def test_plan_checks_name_the_bus_and_refuse_reuse():
    drives = (DriveConfig(1, 'a_upper'), DriveConfig(2, 'a_lower'), DriveConfig(3, 'a_extra'))
    ok = BusConfig('a', drives[:2], channel='can0', cycle_hz=1000.0)
    assert check_plan([ok])['a'] == pytest.approx(56.1 + 0.325, abs=0.01)
    with pytest.raises(BusOverload, match="bus 'a' at 1000 Hz: 3 drives .* fits is 854 Hz"):
        check_plan([BusConfig('a', drives, cycle_hz=1000.0)])
    with pytest.raises(ValueError, match='more than one bus'):
        check_plan([ok, BusConfig('b', drives[:1], channel='can1')])
    with pytest.raises(ValueError, match='same channel'):
        check_plan([ok, BusConfig('b', (DriveConfig(1, 'b_upper'),), channel='can0')])


def test_plan_errors_cross_processes_whole():
    """A worker process that refuses a plan hands its parent the same error (pickled)."""
    import pickle

    from vsa_ros.epos4.network import BusCycleError
    drives = (DriveConfig(1, 'a_upper'), DriveConfig(2, 'a_lower'), DriveConfig(3, 'a_extra'))
    for bad in (BusConfig('a', drives, cycle_hz=1000.0),
                BusConfig('a', drives[:2], cycle_hz=300.0)):
        with pytest.raises((BusOverload, BusCycleError)) as caught:
            check_plan([bad])
        again = pickle.loads(pickle.dumps(caught.value))
        assert type(again) is type(caught.value) and str(again) == str(caught.value)
