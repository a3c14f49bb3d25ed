"""Lever statics: agreement with the thesis algorithm, physics checks, degenerate geometry."""

import math

import numpy as np
import pytest
from thesis_reference import thesis_lever_static_analysis, thesis_objective

from vsa_ros.model import lever as lever_module
from vsa_ros.model.errors import ModelError
from vsa_ros.model.geometry import BUILT_LEVER, LeverGeometry, UNCONSTRAINED_LEVER
from vsa_ros.model.lever import lever_state, sweep_lever, taut_angle_deg
from vsa_ros.model.objective import band_objective

PRETENSIONED = BUILT_LEVER.replace(pretension=0.0744, spring_length=0.508)


def _vector(g: LeverGeometry) -> list[float]:
    return [g.motor_radius, g.spring_radius, g.guide_radius, g.lever_length, g.spring_length,
            g.theta_i_deg, g.spring_constant, g.pretension, g.cable_constant]


@pytest.mark.parametrize('geometry', [BUILT_LEVER, UNCONSTRAINED_LEVER, PRETENSIONED],
                         ids=['built', 'unconstrained', 'pretensioned'])
def test_sweep_agrees_with_thesis_loop_to_1e9(geometry):
    sweep = sweep_lever(geometry)
    theta, tension, length = thesis_lever_static_analysis(_vector(geometry))
    np.testing.assert_allclose(sweep.theta_deg, theta, rtol=1e-12)
    np.testing.assert_allclose(sweep.tension, tension, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(sweep.deflection, length, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(sweep.forward_stiffness(), np.diff(tension) / np.diff(length),
                               rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize('geometry', [BUILT_LEVER, UNCONSTRAINED_LEVER], ids=['built', 'free'])
def test_objective_agrees_with_thesis_logic(geometry):
    sweep = sweep_lever(geometry)
    assert band_objective(sweep).objective == pytest.approx(
        thesis_objective(sweep.tension, sweep.deflection), rel=1e-12)


def test_tension_obeys_virtual_work():
    """Independent of the force balance: T = dE_spring / d(path shortening)."""
    g = BUILT_LEVER
    theta = np.linspace(g.theta_i_deg - 5, taut_angle_deg(g) + 5, 200)
    h = 1e-5
    path_lo, _ = lever_state(g, theta - h)
    path_hi, _ = lever_state(g, theta + h)
    _, tension = lever_state(g, theta)

    def energy(t_deg):
        th, th_i = np.radians(t_deg), math.radians(g.theta_i_deg)
        reach = g.lever_length + g.pretension + g.spring_length
        sx = reach * math.cos(th_i) - g.lever_length * np.cos(th)
        sy = reach * math.sin(th_i) - g.lever_length * np.sin(th)
        return 0.5 * g.spring_constant * (np.hypot(sx, sy) - g.spring_length) ** 2

    work_tension = (energy(theta + h) - energy(theta - h)) / -(path_hi - path_lo)
    np.testing.assert_allclose(tension, work_tension, rtol=1e-5, atol=1e-8)


def test_sweep_starts_at_zero_stiffness_configuration():
    sweep = sweep_lever(BUILT_LEVER)
    assert sweep.deflection[0] == pytest.approx(0.0, abs=1e-15)
    assert sweep.tension[0] == pytest.approx(0.0, abs=1e-15)
    assert sweep.lever_angle_deg[0] == 0.0
    assert sweep.stiffness[0] == pytest.approx(0.0, abs=0.05)   # zero-stiffness start
    assert np.all(np.diff(sweep.deflection) > 0) and np.all(np.diff(sweep.tension) > 0)


def test_sweep_ends_two_degrees_before_cable_taut():
    g = BUILT_LEVER
    sweep = sweep_lever(g, 50)
    expected = math.degrees(math.asin(-(g.motor_radius + g.spring_radius) / g.lever_length))
    assert sweep.theta_deg[-1] == pytest.approx(expected + 2.0)
    assert sweep.lever_angle_deg[-1] == pytest.approx(g.theta_i_deg - expected - 2.0)


def test_built_objective_and_band_match_thesis_figure_16():
    result = band_objective(sweep_lever(BUILT_LEVER))
    assert result.objective == pytest.approx(0.50, abs=0.01)
    assert result.band_start == pytest.approx(0.25, abs=0.02)
    assert result.band_end == pytest.approx(0.75, abs=0.02)


def test_unconstrained_objective_reproduces_thesis_value():
    result = band_objective(sweep_lever(UNCONSTRAINED_LEVER))
    assert round(result.objective, 4) == 0.7942
    assert result.band_start == pytest.approx(0.5, abs=0.05)
    assert result.band_end == pytest.approx(1.3, abs=0.05)


def test_cable_stretch_adds_t_over_kc():
    stiff = sweep_lever(BUILT_LEVER.replace(cable_constant=math.inf))
    real = sweep_lever(BUILT_LEVER)
    np.testing.assert_allclose(real.deflection - stiff.deflection,
                               real.tension / BUILT_LEVER.cable_constant, rtol=1e-9, atol=1e-15)


@pytest.mark.parametrize('change, field', [
    ({'lever_length': 0.3}, 'lever_length'),                 # motor + spring pulleys overlap
    ({'motor_radius': -0.1}, 'motor_radius'),
    ({'spring_constant': 0.0}, 'spring_constant'),
    ({'pretension': -0.01}, 'pretension'),
    ({'theta_i_deg': float('nan')}, 'theta_i_deg'),
    ({'spring_length': float('inf')}, 'spring_length'),
    ({'theta_i_deg': 200.0}, 'theta_i_deg'),
])
def test_invalid_parameters_raise_naming_the_field(change, field):
    with pytest.raises(ModelError, match=field) as info:
        BUILT_LEVER.replace(**change)
    assert info.value.field == field


def test_guide_pulley_overlap_raises():
    g = BUILT_LEVER.replace(guide_radius=0.6)   # spring pulley runs into the guide pulley
    with pytest.raises(ModelError, match='guide_radius'):
        sweep_lever(g)


def test_start_below_taut_angle_raises():
    # Tiny pulleys put the cable-taut angle (+2 deg margin) above a 1 deg start.
    g = BUILT_LEVER.replace(theta_i_deg=1.0, motor_radius=0.001, spring_radius=0.001)
    with pytest.raises(ModelError, match='theta_i_deg'):
        sweep_lever(g)


def test_cable_past_straight_raises():
    # Far beyond the taut angle the cable would have to wrap the spring pulley backwards.
    with pytest.raises(ModelError, match='passed straight'):
        lever_state(BUILT_LEVER, np.array([BUILT_LEVER.theta_i_deg, -85.0]))


def test_singular_force_balance_raises(monkeypatch):
    monkeypatch.setattr(lever_module, '_SINGULAR_DET', 10.0)
    with pytest.raises(ModelError, match='singular'):
        sweep_lever(BUILT_LEVER)


def test_sweep_needs_three_points():
    with pytest.raises(ValueError, match='n=2'):
        sweep_lever(BUILT_LEVER, 2)
