"""Slot mechanism: the lever as a constant-radius slot, path generation, failure cases."""

import numpy as np
import pytest

from vsa_ros.design.params_io import load_geometry
from vsa_ros.model import BUILT_LEVER, ModelError, sweep_lever
from vsa_ros.model.slot import (
    as_sweep,
    generate_path,
    load_path_csv,
    path_normals,
    save_path_csv,
    slot_state,
    slot_sweep,
)
from vsa_ros.paths import config_file


@pytest.fixture(scope='module')
def table2():
    return load_geometry(config_file('presets/slot_table2.yaml'))


@pytest.fixture(scope='module')
def table2_path(table2):
    return generate_path(table2)


def test_constant_radius_slot_is_the_lever():
    lever = sweep_lever(BUILT_LEVER)
    radius = np.full(lever.theta_deg.size, BUILT_LEVER.lever_length)
    theta = np.radians(lever.theta_deg)
    analytic = np.stack([-np.cos(theta), -np.sin(theta)])     # the path's analytic normal
    deflection, tension = slot_sweep(BUILT_LEVER, radius, lever.theta_deg, analytic)
    np.testing.assert_allclose(deflection, lever.deflection, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(tension, lever.tension, rtol=1e-6, atol=1e-9)


def test_polyline_normals_converge_to_the_analytic_one():
    errors = []
    for n in (100, 1000, 10000):
        lever = sweep_lever(BUILT_LEVER, n)
        radius = np.full(n, BUILT_LEVER.lever_length)
        _, tension = slot_sweep(BUILT_LEVER, radius, lever.theta_deg)
        errors.append(np.max(np.abs(tension - lever.tension)[:-n // 10]))
    assert errors[0] > errors[1] > errors[2]


def test_table2_path_tracks_the_quadratic_exactly(table2_path):
    p = table2_path
    assert p.objective == pytest.approx(1.035, abs=0.01)            # thesis: 1.1685
    np.testing.assert_allclose(p.tension, p.deflection ** 2, atol=1e-5)
    assert np.all(np.diff(p.theta_deg) < 0)                         # one way along the slot
    assert np.all(np.diff(p.deflection) > 0)
    step = np.hypot(np.diff(p.radius), np.radians(np.diff(p.theta_deg)) * p.radius[1:])
    assert step.max() < 0.02                                        # no jumps in the path
    assert p.halvings > 0 and p.steps > 500


def test_table2_preset_with_as_sweep(table2, table2_path):
    sweep = as_sweep(table2, table2_path.radius, table2_path.theta_deg)
    assert sweep.lever_angle_deg[0] == 0.0
    np.testing.assert_allclose(sweep.tension, table2_path.tension, atol=1e-5)


def test_path_csv_round_trip(tmp_path, table2_path):
    save_path_csv(table2_path, tmp_path / 'p.csv')
    radius, theta = load_path_csv(tmp_path / 'p.csv')
    np.testing.assert_allclose(radius, table2_path.radius, rtol=1e-11)
    np.testing.assert_allclose(theta, table2_path.theta_deg, rtol=1e-11)


def test_bad_path_files(tmp_path):
    (tmp_path / 'up.csv').write_text('radius,theta_deg\n0.5,10\n0.5,20\n0.5,30\n')
    with pytest.raises(ModelError, match='decrease'):
        load_path_csv(tmp_path / 'up.csv')
    (tmp_path / 'short.csv').write_text('radius,theta_deg\n0.5,10\n0.5,5\n')
    with pytest.raises(ModelError, match='at least 3'):
        load_path_csv(tmp_path / 'short.csv')


def test_pulley_collisions_are_errors():
    normal = path_normals(np.array([0.5, 0.5]), np.array([10.0, 9.0]))
    with pytest.raises(ModelError, match='motor pulley'):
        slot_state(BUILT_LEVER, np.array([0.3, 0.3]), np.array([10.0, 9.0]), normal)
    with pytest.raises(ModelError, match='guide pulley'):
        slot_state(BUILT_LEVER, np.array([0.9, 0.9]), np.array([-10.0, -11.0]), normal)


def test_a_geometry_that_cannot_start_raises():
    with pytest.raises(ModelError, match='guide_radius'):
        generate_path(BUILT_LEVER.replace(guide_radius=0.7))


def test_stiffer_spring_shortens_the_exact_run(table2, table2_path):
    shorter = generate_path(table2.replace(spring_constant=table2.spring_constant * 3))
    assert 0 < shorter.objective < table2_path.objective


def test_the_scalar_point_is_slot_state(table2):
    from vsa_ros.model.slot import _slot_point
    radius, theta = np.array([0.50, 0.55, 0.48]), np.array([60.0, 40.0, 10.0])
    normals = np.array([[-0.3, 0.2, -0.9], [-0.95, -0.98, -0.43]])
    normals /= np.hypot(*normals)
    path, tension = slot_state(table2, radius, theta, normals)
    for i in range(3):
        p, t = _slot_point(table2, radius[i], theta[i], *normals[:, i])
        assert p == pytest.approx(path[i], abs=1e-12) and t == pytest.approx(tension[i],
                                                                             abs=1e-12)


def test_collision_constraints_end_the_path_and_say_so(table2):
    """At a stiff spring-to-cable ratio the exact path runs into the motor-pulley clearance
    (Appendix A: R_M + R_S − R ≤ −0.1) unless the constraints are switched off."""
    from vsa_ros.model.slot import radius_limits
    soft_cable = table2.replace(cable_constant=100.0)
    constrained = generate_path(soft_cable)
    free = generate_path(soft_cable, constraints=False)
    assert constrained.ended_by == 'motor-pulley clearance'
    assert constrained.objective == pytest.approx(0.82, abs=0.01)
    assert free.objective == pytest.approx(1.087, abs=0.01)
    limits = np.array([radius_limits(soft_cable, t) for t in constrained.theta_deg])
    assert np.all(constrained.radius >= limits[:, 0] - 1e-9)
    assert np.all(constrained.radius <= limits[:, 1] + 1e-9)
    assert np.any(free.radius < np.array([radius_limits(soft_cable, t)[0]
                                          for t in free.theta_deg]))


def test_the_table2_path_ends_by_losing_tracking(table2_path):
    assert table2_path.ended_by == 'tracking lost'


def test_a_cable_softer_than_ten_springs_is_refused(table2):
    with pytest.raises(ModelError, match='cable_constant.*at least 10 x spring_constant'):
        generate_path(table2.replace(cable_constant=9.0 * table2.spring_constant))
    assert generate_path(table2.replace(cable_constant=9.0 * table2.spring_constant),
                         constraints=False).objective > 0


def test_the_listing_read_literally_gives_the_short_path(table2):
    """`theta_i = x0(6) - 3`: the spring anchor 3° off the θ_i line; with the collision
    constraints the path ends near 0.48 (msg_docs/design_presets.md)."""
    literal = generate_path(table2, anchor_offset_deg=-3.0)
    assert literal.objective == pytest.approx(0.48, abs=0.01)


def test_the_slot_optimiser_improves_on_its_start_within_the_constraints():
    from vsa_ros.design.optimize import constraint_values, optimize_slot, SLOT_START
    from vsa_ros.model.slot import radius_limits
    best, objective, evaluations = optimize_slot(SLOT_START, max_generations=4,
                                                 population=6)
    start = generate_path(SLOT_START).objective
    assert objective > start and evaluations > 6 * 8
    assert np.all(constraint_values(best) <= 0)
    path = generate_path(best)
    assert path.objective == pytest.approx(objective)
    limits = np.array([radius_limits(best, t) for t in path.theta_deg])
    assert np.all((path.radius >= limits[:, 0] - 1e-9) & (path.radius <= limits[:, 1] + 1e-9))
    assert best.cable_constant == SLOT_START.cable_constant
