"""Trajectory planning (pure): C² interpolation, feed-forward, and every rejection class."""

import math

from joint_solve import joint_band, solve_joint
import numpy as np
import pytest

from vsa_ros.control.interpolation import QuinticPath
from vsa_ros.control.trajectory import (
    DesiredState,
    MotionLimits,
    path_torque,
    plan_trajectory,
    TrajectoryRejected,
    TrajectoryRequest,
)
from vsa_ros.model.build import joint_model
from vsa_ros.model.params import joint_from_yaml


@pytest.fixture(scope='module')
def model():
    return joint_from_yaml()


@pytest.fixture(scope='module')
def joint(model):
    """The single joint as the one planner sees it: a description of one joint."""
    return joint_model(model)


START = DesiredState(0.0, 0.5)
LIMITS = MotionLimits(sample_dt_s=0.01, max_motor_speed_rad_s=2.0)


def _request(points, names=('finger_joint', 'finger_joint_stiffness'), **kw):
    times = tuple(p[0] for p in points)
    return TrajectoryRequest(tuple(names), times, tuple(tuple(p[1:]) for p in points), **kw)


def test_quintic_path_is_c2_and_hits_its_knots():
    path = QuinticPath.through([0.0, 1.0, 2.5, 3.0], [0.0, 0.4, -0.2, 0.1])
    p, _, _ = path(path.times_s)
    assert np.allclose(p, path.positions)
    h = 1e-6
    for knot in path.times_s[1:-1]:                  # value, slope, curvature continuous
        before, after = path(knot - h), path(knot + h)
        for b, a in zip(before, after, strict=True):
            assert abs(float(a - b)) < 1e-3
    t = np.linspace(0, 3, 3001)
    p, v, a = path(t)
    assert np.allclose(np.gradient(p, t)[5:-5], v[5:-5], atol=1e-4)
    assert np.allclose(np.gradient(v, t)[5:-5], a[5:-5], atol=1e-2)
    assert v[0] == pytest.approx(0.0) and v[-1] == pytest.approx(0.0)


def test_given_velocities_are_met():
    path = QuinticPath.through([0.0, 1.0, 2.0], [0.0, 0.5, 0.0], [0.0, 0.3, 0.0])
    assert path(1.0)[1] == pytest.approx(0.3)


def test_feedforward_is_inertia_damping_and_friction(model):
    """The single joint's link (inertia 2e-5 kg*m^2 about its axis): I q'' + b q' + dry
    friction, the inertia the chain's (the model's), the rest the limits'."""
    one = joint_model(model, 2e-5)
    limits = MotionLimits(viscous_nm_s_per_rad=1e-3, coulomb_nm=1e-4)
    tau = path_torque(one, limits, np.zeros((2, 1)), np.array([[1.0], [0.0]]),
                      np.array([[10.0], [-5.0]]))[:, 0]
    assert tau[0] == pytest.approx(2e-4 + 1e-3 + 1e-4, rel=1e-6)
    assert tau[1] == pytest.approx(-1e-4)
    off = dataclasses_replace(limits, feedforward=False)
    assert np.all(path_torque(one, off, np.zeros((1, 1)), np.ones((1, 1)),
                              np.full((1, 1), 10.0)) == 0.0)


def dataclasses_replace(obj, **kw):
    import dataclasses
    return dataclasses.replace(obj, **kw)


def test_a_plan_starts_at_the_current_state_and_solves_every_sample(joint, model):
    plan = plan_trajectory(joint, _request([(1.0, 0.2, 0.6), (2.0, 0.0, 0.5)]),
                           START, LIMITS, now_s=10.0)
    assert plan.start_s == 10.0 and plan.duration_s == pytest.approx(2.0)
    d0 = plan.desired(0.0)
    assert (d0.position_rad[0], d0.stiffness_nm_per_rad[0]) == (0.0, 0.5)
    assert plan.desired(1.0).position_rad[0] == pytest.approx(0.2, abs=1e-9)
    i = 137
    one = solve_joint(model, float(plan.stiffness_nm_per_rad[i, 0]),
                         float(plan.position_rad[i, 0]),
                         external_torque_nm=-float(plan.feedforward_torque_nm[i, 0]))
    assert plan.motor_rad[i, 0] == pytest.approx(one.motor_upper_rad, abs=1e-9)
    assert plan.motor_rad[i, 1] == pytest.approx(one.motor_lower_rad, abs=1e-9)
    (pu, pl), (wu, wl) = plan.motors(plan.times_s[i])
    assert pu == pytest.approx(plan.motor_rad[i, 0])
    assert wu == pytest.approx(plan.motor_rad_s[i, 0])


def test_an_omitted_joint_is_held(joint):
    plan = plan_trajectory(joint, _request([(1.0, 0.2)], names=('finger_joint',)),
                           DesiredState(0.1, 0.8), LIMITS, now_s=0.0)
    assert np.all(plan.stiffness_nm_per_rad == 0.8)
    plan = plan_trajectory(joint, _request([(1.0, 1.5)], names=('finger_joint_stiffness',)),
                           DesiredState(0.1, 0.8), LIMITS, now_s=0.0)
    assert np.all(plan.position_rad == 0.1)


def test_a_future_start_is_kept_a_past_one_is_sampled_from_now_an_old_one_refused(joint):
    req = _request([(1.0, 0.2, 0.5)])
    assert plan_trajectory(joint, dataclasses_replace(req, start_s=12.0), START, LIMITS,
                           now_s=10.0).start_s == 12.0
    assert plan_trajectory(joint, dataclasses_replace(req, start_s=9.5), START, LIMITS,
                           now_s=10.0).start_s == 9.5        # half of it already due
    with pytest.raises(TrajectoryRejected) as err:
        plan_trajectory(joint, dataclasses_replace(req, start_s=3.0), START, LIMITS,
                        now_s=10.0)
    assert err.value.field == 'header.stamp'


@pytest.mark.parametrize('request_, index, field', [
    (_request([(1.0, 0.2)], names=('elbow',)), -1, 'joint_names'),
    (_request([(1.0, 0.2, 0.3)], names=('finger_joint', 'finger_joint')), -1, 'joint_names'),
    (_request([(1.0, math.nan, 0.5)]), 0, 'positions[finger_joint]'),
    (_request([(1.0, 0.1, math.inf)]), 0, 'positions[finger_joint_stiffness]'),
    (_request([(1.0, 0.1, 0.5), (1.0, 0.2, 0.5)]), 1, 'time_from_start'),
    (_request([(0.0, 0.1, 0.5)]), 0, 'time_from_start'),
    (_request([(1.0, 0.1, 0.5), (2.0, 2.0, 0.5)]), 1, 'positions[finger_joint]'),
    (_request([(1.0, 0.1, -0.5)]), 0, 'positions[finger_joint_stiffness]'),
    (_request([(1.0, 0.1, 50.0)]), 0, 'positions[finger_joint_stiffness]'),
    (_request([(0.05, 0.8, 0.5)]), 0, 'time_from_start'),
    (_request([(1.0, 0.1)]), 0, 'positions'),
])
def test_each_rejection_names_point_field_and_value(joint, request_, index, field):
    with pytest.raises(TrajectoryRejected) as info:
        plan_trajectory(joint, request_, START, LIMITS, now_s=0.0)
    assert (info.value.index, info.value.field) == (index, field), str(info.value)


def test_the_speed_rejection_says_what_speed(joint):
    with pytest.raises(TrajectoryRejected, match=r'too fast: needs a motor speed of .* rad/s'):
        plan_trajectory(joint, _request([(0.05, 0.8, 0.5)]), START, LIMITS, now_s=0.0)


def test_reachable_stiffness_is_checked_between_points(joint, model):
    """Both points inside the band, but the path between them (a given velocity makes it
    overshoot) leaves it."""
    k = joint_band(model, 0.0).maximum_nm_per_rad - 0.1
    request = TrajectoryRequest(('finger_joint_stiffness',), (1.0, 2.0), ((k,), (k,)),
                                velocities=((2.0,), (0.0,)))
    with pytest.raises(TrajectoryRejected, match='outside the reachable') as info:
        plan_trajectory(joint, request, DesiredState(0.0, k),
                        MotionLimits(max_motor_speed_rad_s=100.0), now_s=0.0)
    assert info.value.index == 1
