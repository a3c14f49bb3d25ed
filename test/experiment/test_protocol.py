"""The thesis protocol as data."""

import math

from joint_solve import solve_joint
import numpy as np
import pytest

from vsa_ros.experiment import (
    hanging_mass_torque,
    plan_runs,
    Protocol,
    SHORT_PROTOCOL,
    stiffness_for_lever_angle,
    THESIS_PROTOCOL,
)
from vsa_ros.model import (
    AntagonisticJoint,
    BUILT_LEVER,
    InfeasibleRequest,
    LinkParams,
    MechanismCurve,
)


@pytest.fixture(scope='module')
def joint():
    return AntagonisticJoint(MechanismCurve.from_geometry(BUILT_LEVER))


def test_lever_angle_setting_puts_both_levers_there_without_gravity():
    joint = AntagonisticJoint(MechanismCurve.from_geometry(BUILT_LEVER),
                              link=LinkParams(mass_kg=0.0))
    k = stiffness_for_lever_angle(joint, 30.0, 0.0)
    sp = solve_joint(joint, k, 0.0)
    angles = joint.curve.lever_angle(np.array([sp.deflection_upper_m, sp.deflection_lower_m]))
    np.testing.assert_allclose(np.degrees(angles), 30.0, atol=1e-6)


def test_thesis_protocol_plan(joint):
    runs = plan_runs(joint, THESIS_PROTOCOL)
    assert len(runs) == 5 * 3 * 2
    assert {r.joint_angle_deg for r in runs} == {0.0, 20.0, -20.0}
    stiff = [r.stiffness_nm_per_rad for r in runs if r.joint_angle_deg == 0 and r.repeat == 1]
    assert stiff == sorted(stiff)                       # higher lever angle, stiffer
    for r in runs:
        # Loading hole by hole, then the load back in reverse order and off.
        assert [s.arm_m for s in r.steps] == [0.0, 0.01, 0.02, 0.03, 0.04, 0.03, 0.02, 0.01,
                                              0.0]
        assert [s.branch for s in r.steps] == ['loading'] * 5 + ['unloading'] * 4
        assert [s.index for s in r.steps] == list(range(9))
        assert r.steps[-1].mass_kg == 0.0 and r.steps[5].mass_kg == r.steps[4].mass_kg
        low, high = r.linear_range_rad
        assert low < r.position_rad < high
        biggest = -hanging_mass_torque(r.steps[4].mass_kg, 0.04, r.position_rad)
        assert biggest / r.stiffness_nm_per_rad == pytest.approx(
            0.3 * min(r.position_rad - low, high - r.position_rad), rel=1e-9)


def test_fixed_mass_and_names(joint):
    run = plan_runs(joint, Protocol(lever_angles_deg=(20,), joint_angles_deg=(-20,),
                                    mass_g=200, repeats=1))[0]
    assert run.steps[1].mass_kg == pytest.approx(0.2)
    assert run.name == 'stiffness_lever20deg_jointm20deg_r1'
    assert len(plan_runs(joint, SHORT_PROTOCOL)) == 6
    only_loading = plan_runs(joint, Protocol(lever_angles_deg=(20,), joint_angles_deg=(0,),
                                             repeats=1, unload=False))[0]
    assert [s.branch for s in only_loading.steps] == ['loading'] * 5


def test_hanging_mass_pulls_down():
    assert hanging_mass_torque(0.1, 0.04, 0.0) == pytest.approx(-0.1 * 9.81 * 0.04)
    assert hanging_mass_torque(0.1, 0.04, math.pi / 2) == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize('kwargs', [{'lever_angles_deg': ()}, {'arms_mm': (0.0,)},
                                    {'repeats': 0}, {'lever_angles_deg': (130.0,)}])
def test_bad_protocols(kwargs):
    with pytest.raises(ValueError):
        Protocol(**kwargs)


def test_unreachable_setting_names_the_lever_angle(joint):
    with pytest.raises(InfeasibleRequest, match='lever_angles_deg'):
        plan_runs(joint, Protocol(lever_angles_deg=(100.0,), joint_angles_deg=(0.0,)))
