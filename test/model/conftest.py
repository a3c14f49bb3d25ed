import pytest

from vsa_ros.model import AntagonisticJoint, BUILT_LEVER, MechanismCurve


@pytest.fixture(scope='session')
def curve():
    return MechanismCurve.from_geometry(BUILT_LEVER)


@pytest.fixture(scope='session')
def joint(curve):
    return AntagonisticJoint(curve)
