"""Forward model of the antagonistic joint."""

import math

import numpy as np
import pytest

from vsa_ros.model import AntagonisticJoint, LinkParams, ModelError


def test_symmetric_winding_at_zero_gives_no_cable_torque(joint):
    f = joint.forces(1.5, 1.5, 0.0)
    assert float(f.cable_torque_nm) == pytest.approx(0.0, abs=1e-15)
    assert float(f.tension_upper_n) > 0


def test_upper_motor_pulls_toward_positive_q(joint):
    assert float(joint.forces(2.0, 1.5, 0.0).cable_torque_nm) > 0
    assert float(joint.forces(1.5, 2.0, 0.0).cable_torque_nm) < 0


def test_stiffness_is_minus_dtau_dq(joint):
    q = np.linspace(-0.3, 0.3, 13)
    h = 1e-6
    torque = lambda x: joint.net_torque(2.0, 1.6, x)   # noqa: E731
    numeric = -(torque(q + h) - torque(q - h)) / (2 * h)
    np.testing.assert_allclose(joint.forces(2.0, 1.6, q).stiffness_nm_per_rad, numeric,
                               rtol=1e-5)


def test_slack_flags(joint):
    f = joint.forces(1.0, 0.0, -0.3)          # -q pays out the lower cable: slack
    assert bool(f.slack_lower) and not bool(f.slack_upper)
    assert float(f.tension_lower_n) == 0.0


def test_gravity_pulls_the_link_down():
    link = LinkParams(mass_kg=0.02, com_m=0.025)
    assert link.torque(0.0) == pytest.approx(-0.02 * 9.81 * 0.025)
    assert link.torque(math.pi / 2) == pytest.approx(0.0, abs=1e-15)


def test_equilibrium_balances_torques(joint):
    q = joint.equilibrium(2.0, 1.7, external_torque_nm=0.01)
    assert float(joint.net_torque(2.0, 1.7, q, 0.01)) == pytest.approx(0.0, abs=1e-10)


def test_equilibrium_without_cables_raises(joint):
    with pytest.raises(ModelError, match='equilibrium'):
        joint.equilibrium(-5.0, -5.0)


@pytest.mark.parametrize('kwargs, field', [
    ({'joint_radius_m': 0.0}, 'joint_radius_m'),
    ({'joint_radius_m': float('nan')}, 'joint_radius_m'),
    ({'joint_limit_rad': 2.0}, 'joint_limit_rad'),
    ({'max_lever_angle_rad': 3.0}, 'max_lever_angle_rad'),
])
def test_bad_joint_parameters(curve, kwargs, field):
    with pytest.raises(ModelError, match=field):
        AntagonisticJoint(curve, **kwargs)
