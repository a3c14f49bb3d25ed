import pytest

from vsa_ros.model.build import model_from_file
from vsa_ros.paths import config_file


@pytest.fixture(scope='session')
def hand_file():
    return config_file('hand.yaml')


@pytest.fixture(scope='session')
def serial_hand(hand_file):
    return model_from_file(hand_file, 'serial')


@pytest.fixture(scope='session')
def axis_hand(hand_file):
    return model_from_file(hand_file, 'through_axis')
