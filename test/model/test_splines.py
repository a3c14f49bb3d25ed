"""The model's own piecewise cubics and root finder against scipy's (vsa_ros.model.splines,
vsa_ros.model.roots): the same interpolants and roots to rounding, without scipy's import."""

import math

import numpy as np
import pytest
from scipy.interpolate import CubicSpline, PchipInterpolator
from scipy.optimize import brentq as scipy_brentq

from vsa_ros.model.roots import brentq, RootNotBracketed
from vsa_ros.model.splines import cubic_spline, cubic_spline_slopes, pchip


def _knots(rng, n):
    return np.cumsum(rng.uniform(0.2, 1.5, n))


@pytest.mark.parametrize('n', [4, 5, 17, 2000])
def test_the_not_a_knot_spline_is_scipys(n):
    rng = np.random.default_rng(n)
    x, y = _knots(rng, n), rng.normal(size=n).cumsum()
    ours, theirs = cubic_spline(x, y), CubicSpline(x, y)
    at = np.linspace(x[0] - 0.3, x[-1] + 0.3, 997)
    scale = np.abs(y).max()
    assert np.abs(ours(at) - theirs(at)).max() < 1e-11 * scale
    assert np.abs(ours.derivative()(at) - theirs(at, 1)).max() < 1e-10 * scale
    assert np.abs(ours.derivative().derivative()(at) - theirs(at, 2)).max() < 1e-9 * scale
    assert np.array_equal(ours(x), y) or np.abs(ours(x) - y).max() < 1e-13 * scale


@pytest.mark.parametrize('n', [2, 3, 9])
def test_clamped_slopes_of_several_paths_at_once_are_scipys(n):
    rng = np.random.default_rng(10 + n)
    t, p = _knots(rng, n), rng.normal(size=(n, 3))
    start = np.array([0.5, -1.0, 0.0])
    ours = cubic_spline_slopes(t, p, start, np.zeros(3))
    theirs = CubicSpline(t, p, bc_type=((1, start), (1, np.zeros(3))))(t, 1)
    assert np.abs(ours - theirs).max() < 1e-12


def test_pchip_is_scipys_monotone_and_flat_at_extrema():
    rng = np.random.default_rng(3)
    x = _knots(rng, 40)
    for y in (np.cumsum(rng.uniform(0.0, 1.0, 40)),            # rising, with flat steps
              np.sin(x), np.where(x > x[20], 1.0, 0.0)):
        ours, theirs = pchip(x, y), PchipInterpolator(x, y)
        at = np.linspace(x[0], x[-1], 1500)
        assert np.abs(ours(at) - theirs(at)).max() < 1e-12 * max(1.0, np.abs(y).max())
    two = pchip(np.array([0.0, 2.0]), np.array([1.0, 5.0]))
    assert two(np.array([0.5]))[0] == pytest.approx(2.0)


def test_a_rising_cubic_is_inverted_where_it_reaches_the_value(curve):
    for fraction in (0.0, 1e-6, 0.3, 0.77, 1.0):
        tension = fraction * float(curve.tension(np.array(curve.max_deflection_m)))
        d = curve.deflection_at_tension(tension)
        assert 0.0 <= d <= curve.max_deflection_m
        assert float(curve.tension(np.array(d))) == pytest.approx(tension, rel=1e-9, abs=1e-9)


@pytest.mark.parametrize('f, a, b', [
    (lambda x: x ** 3 - 2 * x - 5, 2.0, 3.0),
    (lambda x: math.cos(x) - x, 0.0, 1.0),
    (lambda x: math.exp(x) - 10.0, -3.0, 5.0),
    (lambda x: (x - 0.3) ** 5, -1.0, 2.0),                    # flat at its root
    (lambda x: math.atan(1e4 * (x - 0.123)), -2.0, 2.0),     # steep at its root
])
def test_brent_finds_scipys_root(f, a, b):
    for xtol, rtol in ((2e-12, 4 * np.finfo(float).eps), (1e-15, 1e-13), (1e-6, 1e-8)):
        try:
            expected = scipy_brentq(f, a, b, xtol=xtol, rtol=rtol)
        except RuntimeError:            # no convergence (the flat root at 1e-15): ours too
            with pytest.raises(RootNotBracketed, match='no convergence'):
                brentq(f, a, b, xtol=xtol, rtol=rtol)
            continue
        assert brentq(f, a, b, xtol=xtol, rtol=rtol) == expected


def test_brent_refuses_an_unbracketed_root_and_bad_tolerances():
    with pytest.raises(RootNotBracketed, match='same sign'):
        brentq(lambda x: x * x + 1.0, -1.0, 1.0)
    with pytest.raises(ValueError, match='xtol'):
        brentq(lambda x: x, -1.0, 1.0, xtol=0.0)
    with pytest.raises(ValueError, match='rtol'):
        brentq(lambda x: x, -1.0, 1.0, rtol=1e-17)
    assert brentq(lambda x: x, 0.0, 1.0) == 0.0                 # a root at an end
