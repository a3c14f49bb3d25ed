"""config/hand.yaml: the thesis' hand and its routings; malformed entries named."""

import copy

import numpy as np
import pytest
import yaml

from vsa_ros.description.description import description_from_mapping, load_description
from vsa_ros.model.errors import ModelError


def test_the_shipped_hand_has_nine_joints_and_18_cables(hand_file):
    hand = load_description(hand_file)
    assert [f.name for f in hand.fingers] == ['index', 'middle', 'thumb']
    assert len(hand.joint_names) == 9 and len(hand.cable_names) == 18
    assert hand.routing_name == 'serial'
    index = hand.finger('index')
    r = index.routing
    assert r.shape == (6, 3)
    # Own joints: +r upper, -r lower; distal cables over the proximal idlers.
    assert r[0, 0] == 0.020 and r[1, 0] == -0.020
    assert r[4, :].tolist() == [0.010, 0.008, 0.012]
    assert r[5, :].tolist() == [-0.010, -0.008, -0.012]
    assert np.all(np.triu(r[::2], 1) == 0)            # no cable crosses a distal joint


def test_the_routing_can_be_chosen(hand_file):
    hand = load_description(hand_file, 'through_axis')
    r = hand.finger('thumb').routing
    assert np.count_nonzero(r) == 6 and hand.routing_name == 'through_axis'


def test_fingers_can_be_picked(hand_file):
    hand = load_description(hand_file, fingers=['thumb'])
    assert hand.joint_names == ['thumb_mcp', 'thumb_pip', 'thumb_dip']


def _data(hand_file):
    return yaml.safe_load(hand_file.read_text())


@pytest.mark.parametrize('change, field', [
    (lambda d: d['routings']['serial']['pip']['upper'][0].update(side='left'),
     'routings.serial.pip.upper[0].side'),
    (lambda d: d['routings']['serial']['pip']['upper'][0].update(joint='dip'),
     'routings.serial.pip.upper[0].joint'),
    (lambda d: d['routings']['serial']['pip']['upper'][0].update(radius_m=0.0),
     'routings.serial.pip.upper[0].radius_m'),
    (lambda d: d.update(routing='crossed'), 'routing'),
    (lambda d: d['fingers']['index']['joints'][1].update(mass_kg=-1.0),
     'fingers.index.joints[1].mass_kg'),
    (lambda d: d['fingers']['index']['joints'][0].update(limit_rad=2.0),
     'fingers.index.joints[0].limit_rad'),
    (lambda d: d['fingers']['index']['joints'][0].update(mechanism='slot'),
     'fingers.index.joints[0].mechanism'),
])
def test_a_malformed_entry_is_named(hand_file, change, field):
    data = copy.deepcopy(_data(hand_file))
    data['fingers']['index']['joints'] = copy.deepcopy(data['fingers']['index']['joints'])
    change(data)
    with pytest.raises(ModelError) as caught:
        description_from_mapping(data)
    assert caught.value.field == field
