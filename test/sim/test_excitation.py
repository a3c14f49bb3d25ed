"""sim/excitation requests: parsed, checked, and the torque they give."""


import pytest

from vsa_ros.sim.excitation import ExcitationError, parse_excitation


def test_a_sine_starts_now_and_ends_after_its_duration():
    e = parse_excitation('{"kind": "sine", "amplitude_nm": 0.01, "frequency_hz": 10, '
                         '"duration_s": 0.5}', now_s=2.0)
    assert e.torque(2.0 + 0.025) == pytest.approx(0.01)          # a quarter period
    assert e.torque(1.9) == 0.0 and e.torque(2.6) == 0.0
    assert e.active(2.9) and not e.finished(2.9) and e.finished(3.1)


def test_a_delayed_step_waits_and_is_not_finished_before_it_starts():
    e = parse_excitation('{"kind": "step", "amplitude_nm": -0.05, "duration_s": 1, '
                         '"delay_s": 0.2}', now_s=0.0)
    assert e.torque(0.1) == 0.0 and not e.active(0.1) and not e.finished(0.1)
    assert e.torque(0.5) == -0.05


@pytest.mark.parametrize('text, field', [
    ('not json', 'json'), ('[1, 2]', 'json'), ('{"kind": "ramp"}', 'kind'),
    ('{"kind": "sine", "amplitude_nm": 0.01, "duration_s": 1}', 'frequency_hz'),
    ('{"kind": "step", "amplitude_nm": NaN, "duration_s": 1}', 'amplitude_nm'),
    ('{"kind": "step", "amplitude_nm": 5, "duration_s": 1}', 'amplitude_nm'),
    ('{"kind": "step", "amplitude_nm": 0.1, "duration_s": -1}', 'duration_s'),
    ('{"kind": "sine", "amplitude_nm": 0.1, "duration_s": 1, "frequency_hz": 1e4}',
     'frequency_hz'),
])
def test_bad_requests_name_the_field(text, field):
    with pytest.raises(ExcitationError) as info:
        parse_excitation(text, now_s=0.0)
    assert info.value.field == field and f'sim/excitation {field}=' in str(info.value)


def test_the_joint_is_one_of_the_plants_and_the_only_one_by_default():
    step = '{"kind": "step", "amplitude_nm": 0.01, "duration_s": 1'
    assert parse_excitation(step + '}', 0.0, joints=['finger_joint']).joint == 'finger_joint'
    e = parse_excitation(step + ', "joint": "index_dip"}', 0.0, joints=['index_pip', 'index_dip'])
    assert e.joint == 'index_dip'
    for text in (step + '}', step + ', "joint": "thumb"}'):     # none named of two; unknown
        with pytest.raises(ExcitationError) as info:
            parse_excitation(text, 0.0, joints=['index_pip', 'index_dip'])
        assert info.value.field == 'joint' and "['index_pip', 'index_dip']" in str(info.value)
