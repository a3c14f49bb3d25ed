"""CAN bit budget against the reference table (DESIGN ref §5)."""

import pytest

from vsa_ros.epos4.busload import bus_load_pct, cycle_bits, frame_bits


@pytest.mark.parametrize('n, nominal, worst', [(0, 47, 55), (2, 63, 75), (6, 95, 115),
                                               (8, 111, 135)])
def test_frame_bits(n, nominal, worst):
    assert frame_bits(n, worst_case=False) == nominal
    assert frame_bits(n) == worst


def test_two_drives_at_1khz_fit_1_mbit():
    bits = cycle_bits(2)
    assert bits == pytest.approx(55 + 4 * 115 + 2 * 135 / 10)
    assert bus_load_pct(bits, 1000) < 60.0
    assert bus_load_pct(cycle_bits(2, slow_tpdo_every=1), 1000) > 60.0
