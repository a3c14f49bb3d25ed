"""Zero offsets from the pots: recover a known offset from a simulated state."""

import math

import numpy as np
import pytest

from vsa_ros.commissioning.zeroing import motor_zero
from vsa_ros.model import AntagonisticJoint, BUILT_LEVER, MechanismCurve, ModelError
from vsa_ros.model.build import joint_model


@pytest.fixture(scope='module')
def joint():
    return joint_model(AntagonisticJoint(MechanismCurve.from_geometry(BUILT_LEVER)))


def test_recovers_the_offset_of_both_motors(joint):
    true_zero, phi, q = np.array([12.345, -3.21]), np.array([1.1, 1.1]), [0.2]
    levers = joint.lever_angles(joint.deflections(phi, q))   # drive counts: any origin
    assert motor_zero(joint, true_zero + phi, levers, q) == pytest.approx(true_zero, abs=1e-6)


def test_slack_lever_cannot_zero(joint):
    with pytest.raises(ModelError, match='motor_lower.lever_angle=0.01745.*wind the cable'):
        motor_zero(joint, [0.0, 0.0], [0.5, math.radians(1.0)], [0.0])


def test_a_reading_that_moved_while_averaged_is_named():
    from vsa_ros.commissioning.zeroing import check_still
    steady = {'motor_upper': [1.0, 1.0005], 'lever_upper': [0.3, 0.31]}
    check_still(steady, ['motor_upper'])
    with pytest.raises(ModelError, match='motor_upper=0.003: moved 0.0030 rad'):
        check_still({**steady, 'motor_upper': [1.0, 1.003]}, ['motor_upper'])
    with pytest.raises(ModelError, match='lever_upper=0.05: moved'):
        check_still({**steady, 'lever_upper': [0.3, 0.35]}, ['motor_upper'])
