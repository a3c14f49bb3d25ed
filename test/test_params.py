"""Misspelt parameter names are found, and names meant for other nodes pass."""

from vsa_ros.params import misspelt_names

DECLARED = ['rate_hz', 'max_motor_speed_rad_s', 'scale.spring_rate_n_per_mm', 'joint.radius_m']


def test_a_dotted_name_in_a_declared_group_that_is_none_of_it():
    assert misspelt_names(['scale.spring_rate_n_per_mmm'], DECLARED) == \
        [('scale.spring_rate_n_per_mmm', 'scale.spring_rate_n_per_mm')]
    assert misspelt_names(['joint.qqqqqqqqqqqqqqqqqqqqqqq'], DECLARED) == \
        [('joint.qqqqqqqqqqqqqqqqqqqqqqq', '')]          # none close: still refused


def test_a_plain_name_close_to_a_declared_one():
    assert misspelt_names(['rate_hzz'], DECLARED) == [('rate_hzz', 'rate_hz')]


def test_names_of_other_groups_and_far_plain_names_pass():
    assert misspelt_names(['mechanism.theta_i_deg', 'output_dir', 'rate_hz',
                           'joint.radius_m'], DECLARED) == []
