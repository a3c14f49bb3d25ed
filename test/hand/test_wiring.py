"""hand.wiring.diagnose: each miswiring of one joint, from the signs of its inputs'
responses to its two motors (levers rise with either; the joint turns + with the upper,
- with the lower)."""

import pytest

from vsa_ros.commissioning.wiring import diagnose, findings, JointPlan

PLAN = JointPlan('j', ('up', 'low'), ('lever_u', 'lever_l', 'q'),
                 {'lever_u': 'up:1', 'q': 'up:2', 'lever_l': 'low:1'},
                 ('up:1', 'up:2', 'low:1', 'low:2'))
LEVER, JOINT, NONE = (0.02, 0.021), (0.044, -0.042), (0.0004, -0.0003)


def _run(responses):
    d = diagnose(PLAN, responses, threshold_v=0.005)
    return d, {f.subject: f for f in findings(d)}


def test_as_planned_departs_nothing():
    d, said = _run({'up:1': LEVER, 'up:2': JOINT, 'low:1': LEVER, 'low:2': NONE})
    assert d.as_planned and not d.ambiguous
    assert all(f.level == 'pass' for f in said.values())


@pytest.mark.parametrize('responses, named, text', [
    ({'up:1': JOINT, 'up:2': LEVER, 'low:1': LEVER, 'low:2': NONE}, ['lever_u', 'q'],
     'swapped analog inputs on up'),
    ({'up:1': (-0.02, 0.021), 'up:2': (-0.044, -0.042), 'low:1': (-0.02, 0.021),
      'low:2': NONE}, ['up'], 'a reversed motor'),
    ({'up:1': LEVER, 'up:2': (-0.044, 0.042), 'low:1': LEVER, 'low:2': NONE}, ['q'],
     'reading backwards'),
    ({'up:1': LEVER, 'up:2': JOINT, 'low:1': NONE, 'low:2': LEVER}, ['lever_l'],
     'on low:2, not low:1'),
    ({'up:1': LEVER, 'up:2': JOINT, 'low:1': NONE, 'low:2': NONE}, ['lever_l'],
     'on none of the inputs'),
])
def test_each_miswiring_is_named_and_only_it(responses, named, text):
    d, said = _run(responses)
    failing = sorted(s for s, f in said.items() if f.level == 'fail')
    assert failing == sorted(named), [f.line() for f in said.values()]
    assert all(text in said[s].text for s in named)
    assert not d.ambiguous


def test_both_motors_reversed_is_the_simpler_story_than_three_reversed_pots():
    flipped = {k: (-v[0], -v[1]) for k, v in
               {'up:1': LEVER, 'up:2': JOINT, 'low:1': LEVER, 'low:2': NONE}.items()}
    d, _ = _run(flipped)
    assert d.reversed_motors == ('up', 'low') and not d.reversed_pots


def test_a_pot_found_nowhere_is_looked_for_on_the_inputs_no_joint_explains():
    from vsa_ros.commissioning.wiring import locate_elsewhere
    responses = {'up:1': LEVER, 'up:2': NONE, 'low:1': LEVER, 'low:2': NONE,
                 'other:1': (0.0, 0.0), 'other:2': (-0.03, 0.03)}     # q, mounted reversed
    d = diagnose(PLAN, responses, threshold_v=0.005)
    assert d.found['q'] is None
    (moved,) = locate_elsewhere([d], {'j': responses}, threshold_v=0.005)
    assert moved.found['q'] == 'other:2' and moved.reversed_pots == ('q',)
    said = {f.subject: f for f in findings(moved)}
    assert 'a drive of another joint than j' in said['q'].text
    assert 'reading backwards' in said['q'].text
