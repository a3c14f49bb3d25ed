"""Smooth SI curve of one mechanism."""

import numpy as np
import pytest

from vsa_ros.model import BUILT_LEVER, ModelError, PROTOTYPE_SCALE, sweep_lever


def test_curve_passes_through_the_sweep_in_si(curve):
    sweep = sweep_lever(BUILT_LEVER, 2000)
    unit, force = PROTOTYPE_SCALE.unit_length_m, PROTOTYPE_SCALE.force_unit_n(BUILT_LEVER)
    np.testing.assert_allclose(curve.tension(sweep.deflection * unit), sweep.tension * force,
                               rtol=1e-9, atol=1e-12)


def test_force_unit_from_the_real_spring():
    # four 0.473 N/mm springs, 50 mm per unit, K_s = 3.7411
    assert PROTOTYPE_SCALE.force_unit_n(BUILT_LEVER) == pytest.approx(1.892 * 50 / 3.7411)
    assert PROTOTYPE_SCALE.cable_stiffness_n_per_mm(BUILT_LEVER) == pytest.approx(
        485.67 * 1.892 / 3.7411)


def test_stiffness_is_the_derivative_of_tension(curve):
    d = np.linspace(0.002, curve.max_deflection_m - 0.002, 50)
    h = 1e-7
    numeric = (curve.tension(d + h) - curve.tension(d - h)) / (2 * h)
    np.testing.assert_allclose(curve.stiffness(d), numeric, rtol=1e-5)


def test_slack_cable_has_no_tension_or_stiffness(curve):
    d = np.array([-0.01, -1e-9, 0.0])
    assert np.all(curve.tension(d) == 0.0)
    assert np.all(curve.stiffness(d) == 0.0)
    assert np.all(curve.lever_angle(d) == 0.0)


def test_beyond_travel_raises_unless_extrapolating(curve):
    beyond = curve.max_deflection_m * 1.01
    with pytest.raises(ModelError, match='deflection'):
        curve.tension(np.array([beyond]))
    end_tension, end_slope, _ = curve.values(curve.max_deflection_m)
    extended = curve.tension(np.array([beyond]), extrapolate=True)[0]
    assert extended == pytest.approx(end_tension + end_slope * (beyond - curve.max_deflection_m))


def test_nan_deflection_raises(curve):
    with pytest.raises(ModelError, match='not a finite'):
        curve.tension(np.array([0.01, np.nan]))


def test_lever_angle_round_trip(curve):
    d = np.linspace(0.0, curve.max_deflection_m, 300)
    # two monotone interpolants, not exact inverses: agree to 10 nm of cable
    np.testing.assert_allclose(curve.deflection_from_lever_angle(curve.lever_angle(d)), d,
                               atol=1e-8)


def test_lever_angle_out_of_travel_raises(curve):
    with pytest.raises(ModelError, match='lever_angle'):
        curve.deflection_from_lever_angle(np.array([curve.max_lever_angle_rad + 0.1]))
    with pytest.raises(ModelError, match='lever_angle'):
        curve.deflection_from_lever_angle(np.array([-0.06]))
    with pytest.raises(ModelError, match='lever_angle'):
        curve.deflection_from_lever_angle(np.array([np.inf]))


def test_small_negative_lever_angle_reads_as_zero(curve):
    assert curve.deflection_from_lever_angle(np.array([-0.01]))[0] == 0.0


def test_inverse_tension(curve):
    for d in (0.004, 0.02, 0.05):
        assert curve.deflection_at_tension(float(curve.tension(np.array([d]))[0])) == \
            pytest.approx(d, rel=1e-9)
    with pytest.raises(ModelError, match='tension'):
        curve.deflection_at_tension(-1.0)


def test_scalar_and_array_paths_match_the_vector_path(curve):
    """`values` (the solver's and plant's floats) and `values_array` (the solver's arrays)
    are the spline and its derivatives, as `tension` and `stiffness` are."""
    ds = np.array([1e-4, 0.013, 0.0411, curve.max_deflection_m])
    arrays = curve.values_array(ds)
    for i, d in enumerate(ds.tolist()):
        t, k, c = curve.values(d)
        assert t == pytest.approx(float(curve.tension(np.array([d]))[0]), rel=1e-12)
        assert k == pytest.approx(float(curve.stiffness(np.array([d]))[0]), rel=1e-12)
        assert (t, k, c) == pytest.approx((arrays[0][i], arrays[1][i], arrays[2][i]), rel=1e-12)
    assert curve.values(0.0013)[2] == pytest.approx(
        (curve.values(0.0013 + 1e-7)[1] - curve.values(0.0013 - 1e-7)[1]) / 2e-7, rel=1e-4)


def test_other_springs_rescale_the_curve_as_a_fresh_sweep_would(curve):
    """A fit steps the spring rate: `rescaled` gives what sweeping anew gives (tension, its
    slopes and inverse, the scalar path and the tables), and refuses another unit length."""
    from vsa_ros.model import MechanismCurve, PhysicalScale
    stiffer = PhysicalScale(PROTOTYPE_SCALE.unit_length_mm, 2.3)
    fresh, rescaled = MechanismCurve.from_geometry(BUILT_LEVER, stiffer), curve.rescaled(stiffer)
    ds = np.linspace(-1e-3, 1.2 * curve.max_deflection_m, 301)
    for name in ('tension', 'stiffness', 'lever_angle'):
        expected = getattr(fresh, name)(ds, extrapolate=True)
        assert np.allclose(getattr(rescaled, name)(ds, extrapolate=True), expected,
                           rtol=1e-12, atol=1e-12 * np.abs(expected).max()), name
    assert rescaled.tension(np.array([0.02]))[0] == pytest.approx(
        curve.tension(np.array([0.02]))[0] * 2.3 / PROTOTYPE_SCALE.spring_rate_n_per_mm,
        rel=1e-12)
    assert rescaled.values(0.0213) == pytest.approx(fresh.values(0.0213), rel=1e-9)
    assert rescaled.tension_unchecked(ds) == pytest.approx(fresh.tension_unchecked(ds), rel=1e-9)
    assert rescaled.slope_inverse[0] == pytest.approx(fresh.slope_inverse[0], rel=1e-9, abs=1e-6)
    assert rescaled.deflection_at_tension(20.0) == pytest.approx(
        fresh.deflection_at_tension(20.0), rel=1e-9)
    assert curve.tension(np.array([0.02]))[0] < rescaled.tension(np.array([0.02]))[0]  # kept
    with pytest.raises(ValueError, match='unit_length_mm=40'):
        curve.rescaled(PhysicalScale(40.0, 2.3))
