"""Zero offsets from the pots: recover a known offset from a simulated state."""

import math

import numpy as np
import pytest

from vsa_ros.commissioning.zeroing import motor_zero
from vsa_ros.model import AntagonisticJoint, BUILT_LEVER, MechanismCurve, ModelError


@pytest.fixture(scope='module')
def joint():
    return AntagonisticJoint(MechanismCurve.from_geometry(BUILT_LEVER))


@pytest.mark.parametrize('side', ['upper', 'lower'])
def test_recovers_the_offset(joint, side):
    true_zero, phi, q = 12.345, 1.1, 0.2           # drive counts from an arbitrary origin
    d_u, d_l = joint.cable_deflections(phi, phi, q)
    lever = joint.curve.lever_angle(np.array(d_u if side == 'upper' else d_l))
    assert motor_zero(joint, side, true_zero + phi, float(lever), q) == pytest.approx(
        true_zero, abs=1e-6)


def test_slack_lever_cannot_zero(joint):
    with pytest.raises(ModelError, match='wind the cable'):
        motor_zero(joint, 'upper', 0.0, math.radians(1.0), 0.0)
    with pytest.raises(ValueError, match='side'):
        motor_zero(joint, 'middle', 0.0, 0.5, 0.0)


def test_a_reading_that_moved_while_averaged_is_named():
    from vsa_ros.commissioning.zeroing import check_still
    steady = {'motor_upper': [1.0, 1.0005], 'lever_upper': [0.3, 0.31]}
    check_still(steady, ['motor_upper'])
    with pytest.raises(ModelError, match='motor_upper=0.003: moved 0.0030 rad'):
        check_still({**steady, 'motor_upper': [1.0, 1.003]}, ['motor_upper'])
    with pytest.raises(ModelError, match='lever_upper=0.05: moved'):
        check_still({**steady, 'lever_upper': [0.3, 0.35]}, ['motor_upper'])
