"""Adaptive interpolation of an exactly known function (GenCone.core.sampling).

adaptive_interpolation samples fn, interpolates it by an odd-degree B-spline (cubic: thesis
Annexe 2; quintic: what the cone uses) and refines until the midpoint errors meet tol.
The sampler only checks interval midpoints; here the returned B-spline is compared with the
exact function on a dense grid of 2000 points (not the midpoints), so a tolerance that holds
only where it was measured would be caught. A factor 1.5 of slack is allowed for the
unmeasured points between samples; the measured ratio is printed (pytest -s) and asserted.
"""

import math

import numpy as np
import pytest

from GenCone.core.bspline import evaluate_poles
from GenCone.core.errors import InputError
from GenCone.core.sampling import MIDPOINT_MARGIN, adaptive_interpolation, adaptive_segments

SLACK = 1.5
DEGREES = [3, 5]


def helix(radius=3.0, pitch=2.0, turns=1.5):
    """A helix-like curve with varying curvature: exact values at any parameters, (m, 3)."""

    def fn(t):
        t = np.asarray(t, float)
        w = 2 * math.pi * turns
        return np.c_[radius * np.cos(w * t) * (1 + 0.3 * t), radius * np.sin(w * t), pitch * t + 0.5 * np.sin(7 * t)]

    return fn


def closed_curve(t):
    """A smooth closed curve of period 2 pi (a trefoil-like knot)."""
    t = np.asarray(t, float)
    return np.c_[np.sin(t) + 2 * np.sin(2 * t), np.cos(t) - 2 * np.cos(2 * t), -np.sin(3 * t)]


def dense_error(knots, poles, fn, a, b, degree, m=2000):
    t = np.linspace(a, b, m)
    diff = evaluate_poles(knots, degree, poles, t)[0] - fn(t)
    return np.linalg.norm(diff.reshape(m, -1, diff.shape[-1]), axis=-1).max()


@pytest.mark.parametrize("degree", DEGREES)
@pytest.mark.parametrize("tol", [1e-2, 1e-4, 1e-6])
def test_adaptive_interpolation_meets_tolerance_on_dense_points(tol, degree):
    """Open sampling of a helix: the B-spline is within tol * 1.5 of the exact curve at 2000
    points, interpolates its samples, and the reported error is <= tol."""
    fn = helix()
    a, b = 0.0, 2.0
    params, knots, poles, err = adaptive_interpolation(fn, a, b, tol, degree)
    assert params[0] == a and params[-1] == b
    assert np.all(np.diff(params) > 0)
    assert err <= tol
    np.testing.assert_allclose(evaluate_poles(knots, degree, poles, params)[0], fn(params), atol=1e-10)
    worst = dense_error(knots, poles, fn, a, b, degree)
    ratio = worst / tol
    print("open degree %d tol=%g: dense error / tol = %.3f with %d samples" % (degree, tol, ratio, len(params)))
    assert ratio <= SLACK, ratio


@pytest.mark.parametrize("degree", DEGREES)
def test_adaptive_interpolation_refines_only_where_needed(degree):
    """A function that is a straight line on [0, 1] and wiggles on [1, 2] gets most of its
    samples in [1, 2]."""

    def fn(t):
        t = np.asarray(t, float)
        w = np.where(t > 1, np.sin(20 * (t - 1)) * (t - 1) ** 6, 0.0)
        return np.c_[t, w, 0 * t]

    params, knots, poles, err = adaptive_interpolation(fn, 0.0, 2.0, 1e-6, degree)
    assert err <= 1e-6
    assert np.sum(params > 1) > 3 * np.sum(params < 1)
    assert dense_error(knots, poles, fn, 0.0, 2.0, degree) <= SLACK * 1e-6


@pytest.mark.parametrize("degree", DEGREES)
@pytest.mark.parametrize("tol", [1e-3, 1e-5])
def test_adaptive_interpolation_periodic_on_a_closed_curve(tol, degree):
    """Periodic sampling of a closed curve: params end with the period end b, the spline is
    stored unwrapped and within tol * 1.5 at 2000 dense points, C^(degree-1) across the seam."""
    a, b = 0.0, 2 * math.pi
    params, knots, poles, err = adaptive_interpolation(closed_curve, a, b, tol, degree, periodic=True)
    assert params[0] == a and params[-1] == b
    assert err <= tol
    np.testing.assert_allclose(poles[-degree:], poles[:degree], atol=0)
    worst = dense_error(knots, poles, closed_curve, a, b, degree)
    ratio = worst / tol
    print("periodic degree %d tol=%g: dense error / tol = %.3f with %d samples" % (degree, tol, ratio, len(params)))
    assert ratio <= SLACK, ratio
    ends = evaluate_poles(knots, degree, poles, np.array([a, b]), degree - 1)
    for k in range(degree):
        np.testing.assert_allclose(ends[k][0], ends[k][1], atol=1e-8 * max(1.0, np.abs(ends[k]).max()))


@pytest.mark.parametrize("degree", DEGREES)
def test_adaptive_interpolation_with_pole_tracks(degree):
    """fn may return (m, K, 3) (one curve per section pole); the error is the worst track."""
    offsets = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 5.0, 0.0]])

    def fn(t):
        t = np.asarray(t, float)
        c, s = np.cos(3 * t), np.sin(3 * t)
        z = 0 * t
        rot = np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, 1 + z], -1)], 1)
        return np.einsum("mij,kj->mki", rot, offsets) + np.c_[t, z, t][:, None, :]

    tol = 1e-4
    params, knots, poles, err = adaptive_interpolation(fn, 0.0, 1.0, tol, degree)
    assert poles.shape[1:] == (3, 3)
    assert err <= tol
    ratio = dense_error(knots, poles, fn, 0.0, 1.0, degree) / tol
    assert ratio <= SLACK, ratio


def test_reported_error_is_the_midpoint_error():
    """max_error is the largest distance at the interval midpoints, recomputed here, times the
    margin that covers the error between midpoints."""
    fn = helix()
    params, knots, poles, err = adaptive_interpolation(fn, 0.0, 2.0, 1e-3, 3)
    mids = 0.5 * (params[:-1] + params[1:])
    mid_err = np.linalg.norm(evaluate_poles(knots, 3, poles, mids)[0] - fn(mids), axis=1).max()
    assert err == pytest.approx(MIDPOINT_MARGIN * mid_err, rel=1e-9, abs=1e-15)


@pytest.mark.parametrize("degree", DEGREES)
def test_exact_polynomial_needs_no_refinement(degree):
    """A polynomial of the interpolation degree is reproduced (end derivatives from the end
    points): the first n0 samples suffice and the error is at round-off level."""

    def fn(t):
        t = np.asarray(t, float)
        return np.c_[t**degree - t, 2 * t**2, 1 - t]

    params, knots, poles, err = adaptive_interpolation(fn, -1.0, 2.0, 1e-10, degree, n0=degree + 3)
    assert len(params) == degree + 3
    assert err < 1e-11


def test_more_accurate_with_higher_degree():
    """For the same tolerance the quintic needs fewer samples than the cubic (h^6 vs h^4)."""
    fn = helix()
    cubic = adaptive_interpolation(fn, 0.0, 2.0, 1e-7, 3)[0]
    quintic = adaptive_interpolation(fn, 0.0, 2.0, 1e-7, 5)[0]
    assert len(quintic) < len(cubic)


@pytest.mark.parametrize("degree", DEGREES)
def test_too_small_tolerance_raises_input_error(degree):
    """A tolerance at round-off level cannot be met: InputError naming what failed and
    Tolerance, telling the user to increase it."""

    def fn(t):
        t = np.asarray(t, float)
        return 10 * np.c_[np.cos(5 * t), np.sin(5 * t), t]

    with pytest.raises(InputError, match=r"the section edge 1 cannot reach Tolerance=1e-14 mm.*increase Tolerance"):
        adaptive_interpolation(fn, 0.0, 2 * math.pi, 1e-14, degree, what="the section edge 1")


@pytest.mark.parametrize("degree", DEGREES)
def test_adaptive_segments_refines_each_segment_to_tolerance(degree):
    """Several segments (the faces of one cone) refined together: each result interpolates
    fn on its own [a, b], ends exactly at its bounds and meets tol on 2000 dense points."""
    fn = helix()
    segments = [(0.0, 0.3), (0.3, 1.1), (1.1, 2.0)]
    tol = 1e-5
    results = adaptive_segments(fn, segments, tol, degree, counts=[4, 6, 5])
    assert len(results) == 3
    for (a, b), (params, knots, poles, err) in zip(segments, results):
        assert params[0] == a and params[-1] == b
        assert err <= tol
        np.testing.assert_allclose(evaluate_poles(knots, degree, poles, params)[0], fn(params), atol=1e-10)
        ratio = dense_error(knots, poles, fn, a, b, degree) / tol
        assert ratio <= SLACK, ratio


def test_adaptive_segments_equals_single_segment_calls():
    """Refining segments together gives the same samples as refining each one alone."""
    fn = helix()
    segments = [(0.0, 0.7), (0.7, 2.0)]
    together = adaptive_segments(fn, segments, 1e-6, 5, counts=[6, 6])
    for (a, b), res in zip(segments, together):
        alone = adaptive_interpolation(fn, a, b, 1e-6, 5, n0=6)
        np.testing.assert_allclose(res[0], alone[0], rtol=0, atol=0)
        np.testing.assert_allclose(res[2], alone[2], rtol=0, atol=1e-12)


@pytest.mark.parametrize("tol", [1e-2, 1e-4, 3e-6, 1e-8])
def test_a_whole_circle_in_closed_form_is_the_least_uniform_spline_within_tol(tol):
    """circle_interpolation against its definition: the periodic interpolant at n equal steps
    (solved here by the banded system), scaled about the centre; its radius on a dense grid
    errs at most the reported error (which meets tol), as much outwards as inwards, with no
    bias; n is the least such count (n - 1 steps would miss tol)."""
    from GenCone.core.bspline import spline_interpolation
    from GenCone.core.path import CircularArc
    from GenCone.core.sampling import circle_interpolation

    centre = np.array([1.0, -2.0, 0.0])
    arc = CircularArc(centre, np.array([0.6, 0.8, 0.0]), np.array([-0.8, 0.6, 0.0]), 2.5, 2 * math.pi)
    params, knots, poles, err = circle_interpolation(arc, tol)
    n = len(params) - 1
    assert err <= tol
    ref_knots, ref_poles = spline_interpolation(params, arc.point(params[:n]), 5, True)
    np.testing.assert_allclose(knots, ref_knots, atol=1e-12)
    ratio = np.linalg.norm(poles - centre, axis=1) / np.linalg.norm(ref_poles - centre, axis=1)
    np.testing.assert_allclose(ratio, ratio[0], rtol=1e-12)  # the same scaling for every pole
    s = np.linspace(0.0, arc.length, 20001)
    radius = np.linalg.norm(evaluate_poles(knots, 5, poles, s)[0] - centre, axis=1) - 2.5
    assert np.abs(radius).max() <= err / MIDPOINT_MARGIN * (1 + 1e-6)
    assert abs(radius.max() + radius.min()) <= 0.01 * np.abs(radius).max()
    assert abs(radius.mean()) <= 0.05 * np.abs(radius).max()
    if n > 7:  # fewer steps would not do
        fewer = np.linspace(0.0, arc.length, n)
        k2, p2 = spline_interpolation(fewer, arc.point(fewer[:-1]), 5, True)
        r2 = np.linalg.norm(evaluate_poles(k2, 5, p2, s)[0] - centre, axis=1) - 2.5
        assert MIDPOINT_MARGIN * (r2.max() - r2.min()) / 2 > tol
