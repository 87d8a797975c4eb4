"""Arc length and its inverse (GenCone.core.path, thesis III.1.2.3: t = arclength^-1(P_x(p) L)).

Truths: straight lines, exact rational circle arcs (length r a), the parabola y = x^2 as a
quadratic Bezier with its closed-form length and an independently inverted arc length, and the
arc-length parametrisation of a circle (point at s is at angle s / r).
"""

import math

import numpy as np
import pytest

from GenCone.core.bspline import Nurbs
from GenCone.core.errors import InputError, TrajectoryError, ZeroLengthError
from GenCone.core.path import ArcLength, CircularArc, Path, nurbs_line


def arc(radius, angle, start=0.0, center=(0.0, 0.0)):
    """Exact rational quadratic arc (angle < pi), counter-clockwise from angle ``start``:
    middle pole at the tangents' intersection, weight cos(angle / 2)."""
    c = np.asarray(center, float)
    a0, a1 = start, start + angle
    mid = radius / math.cos(angle / 2)
    poles = np.array([
        c + radius * np.array([math.cos(a0), math.sin(a0)]),
        c + mid * np.array([math.cos(a0 + angle / 2), math.sin(a0 + angle / 2)]),
        c + radius * np.array([math.cos(a1), math.sin(a1)]),
    ])
    return Nurbs(2, [0, 0, 0, 1, 1, 1], poles, [1.0, math.cos(angle / 2), 1.0])


def quarter_arcs(radius, center=(0.0, 0.0)):
    """Full circle as 4 rational quarter arcs (weights sqrt(1/2))."""
    return [arc(radius, math.pi / 2, k * math.pi / 2, center) for k in range(4)]


def parabola(a):
    """y = x^2 for x in [0, a] as the quadratic Bezier (0,0), (a/2, 0), (a, a^2): C(u) = (a u, a^2 u^2)."""
    return Nurbs(2, [0, 0, 0, 1, 1, 1], [[0.0, 0.0], [a / 2, 0.0], [a, a * a]])


def parabola_length(x):
    """Closed form of int_0^x sqrt(1 + 4 t^2) dt."""
    return x * np.sqrt(1 + 4 * x * x) / 2 + np.arcsinh(2 * x) / 4


def parabola_inverse(s, a):
    """x with parabola_length(x) = s, by plain bisection on [0, a] (independent of Newton)."""
    lo, hi = np.zeros_like(s), np.full_like(s, a)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        below = parabola_length(mid) < s
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    return 0.5 * (lo + hi)


# --------------------------------------------------------------------------- ArcLength


@pytest.mark.parametrize("dim", [2, 3])
def test_line_length(dim):
    """A segment's length is the distance between its ends; length_at is linear in t."""
    rng = np.random.default_rng(dim)
    a, b = rng.normal(size=dim), rng.normal(size=dim) * 5
    table = ArcLength(nurbs_line(a, b))
    d = np.linalg.norm(b - a)
    assert table.length == pytest.approx(d, rel=1e-14)
    t = np.linspace(0, 1, 11)
    np.testing.assert_allclose(table.length_at(t), d * t, rtol=1e-13, atol=1e-15)


def test_line_with_uneven_parametrisation():
    """A cubic with collinear, unevenly spaced poles: length is still the chord length, and
    parameter_at inverts the (non-linear) length function."""
    curve = Nurbs(3, [0, 0, 0, 0, 1, 1, 1, 1], [[0, 0, 0], [0.1, 0, 0], [0.2, 0, 0], [4.0, 0, 0]])
    table = ArcLength(curve)
    assert table.length == pytest.approx(4.0, rel=1e-13)
    s = np.linspace(0, 4.0, 17)
    t = table.parameter_at(s)
    # the inversion is an interpolant verified to 1e-11 L (GenCone.core.path.ArcLength)
    np.testing.assert_allclose(curve(t)[:, 0], s, rtol=0, atol=2e-11 * table.length)


@pytest.mark.parametrize("angle", [0.01, 0.5, 1.0, math.pi / 2, 2.0, 3.0])
@pytest.mark.parametrize("radius", [0.1, 1.0, 37.0])
def test_rational_arc_length_is_r_times_angle(radius, angle):
    """An exact rational arc of radius r and angle a has length r a."""
    table = ArcLength(arc(radius, angle, start=0.3))
    assert table.length == pytest.approx(radius * angle, rel=1e-12)


@pytest.mark.parametrize("radius", [0.5, 3.0])
def test_full_circle_from_quarter_arcs(radius):
    """Four rational quarter arcs make a closed path of length 2 pi r, joints at k pi r / 2,
    and the point at arc length s is at angle s / r (true arc-length parametrisation)."""
    center = np.array([1.0, -2.0])
    path = Path(quarter_arcs(radius, center))
    assert path.length == pytest.approx(2 * math.pi * radius, rel=1e-12)
    np.testing.assert_allclose(path.joints, [math.pi * radius / 2 * k for k in (1, 2, 3)], rtol=1e-12)
    assert path.closed
    s = np.linspace(0, path.length, 97)
    expected = center + radius * np.c_[np.cos(s / radius), np.sin(s / radius)]
    np.testing.assert_allclose(path.point(s), expected, rtol=0, atol=1e-11 * radius)


def test_nine_pole_circle_is_parametrised_by_arc_length():
    """The single 9-pole clamped rational circle: length 2 pi r, closed, point(s) at angle s / r."""
    w = math.sqrt(0.5)
    sq = np.array([[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0]], float)
    knots = np.array([0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4], float) * np.pi / 2
    circle = Nurbs(2, knots, 2.0 * sq, [1, w, 1, w, 1, w, 1, w, 1])
    path = Path([circle])
    assert path.length == pytest.approx(4 * math.pi, rel=1e-12)
    assert path.closed
    assert len(path.joints) == 0
    s = np.linspace(0, path.length, 201)
    np.testing.assert_allclose(path.point(s), 2.0 * np.c_[np.cos(s / 2), np.sin(s / 2)], atol=1e-11)


@pytest.mark.parametrize("a", [0.1, 0.5, 1.0, 2.0, 5.0])
def test_parabola_length_closed_form(a):
    """y = x^2 on [0, a]: L = a sqrt(1 + 4 a^2) / 2 + asinh(2 a) / 4, and length_at(u) is the
    closed form at x = a u."""
    table = ArcLength(parabola(a))
    assert table.length == pytest.approx(parabola_length(a), rel=1e-12)
    u = np.linspace(0, 1, 23)
    np.testing.assert_allclose(table.length_at(u), parabola_length(a * u), rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("a", [0.1, 1.0, 5.0])
def test_parabola_parameter_at_matches_closed_form_inverse(a):
    """parameter_at(s) = x(s) / a where x(s) inverts the closed-form length by bisection."""
    table = ArcLength(parabola(a))
    s = np.linspace(0, table.length, 41)
    expected = parabola_inverse(s, a) / a
    # 1e-11 L in length; the parameter error is that over the speed |C'| >= a
    np.testing.assert_allclose(table.parameter_at(s), expected, rtol=0, atol=2e-11 * table.length / a)


@pytest.mark.parametrize("seed", range(5))
def test_parameter_at_inverts_length_at(seed):
    """length_at(parameter_at(s)) = s and parameter_at(length_at(t)) = t (1e-10 relative) on
    random 3D cubic and rational curves with uneven knots."""
    rng = np.random.default_rng(seed)
    n = 9
    knots = np.r_[[0.0] * 4, np.sort(rng.uniform(0, 3, n - 4)), [3.0] * 4]
    weights = rng.uniform(0.5, 2.0, n) if seed % 2 else None
    curve = Nurbs(3, knots, rng.normal(size=(n, 3)) * 10, weights)
    table = ArcLength(curve)
    s = np.concatenate([np.linspace(0, table.length, 101), rng.uniform(0, table.length, 50)])
    t = table.parameter_at(s)
    np.testing.assert_allclose(table.length_at(t), s, rtol=0, atol=1e-10 * table.length)
    t0 = np.concatenate([np.linspace(0, 3, 61), rng.uniform(0, 3, 40)])
    np.testing.assert_allclose(table.parameter_at(table.length_at(t0)), t0, rtol=0, atol=1e-10 * 3)


def test_length_at_is_monotone_and_parameter_at_clamps():
    """Arc length increases with t; s outside [0, L] is clamped to the curve ends."""
    table = ArcLength(parabola(2.0))
    t = np.linspace(0, 1, 500)
    assert np.all(np.diff(table.length_at(t)) > 0)
    np.testing.assert_allclose(table.parameter_at(np.array([-1.0, table.length + 5.0])), [0.0, 1.0], atol=1e-14)


# --------------------------------------------------------------------------- Path


def test_path_of_several_edges_has_joints_at_cumulative_lengths():
    """Line (length 3), quarter arc of radius 2 (length pi), line (length 4): joints at 3 and
    3 + pi, total 7 + pi; locate() maps each s into the right edge; not closed."""
    first = nurbs_line([2.0, -3.0], [2.0, 0.0])  # length 3, ends at (2, 0)
    bend = arc(2.0, math.pi / 2)  # (2, 0) -> (0, 2)
    last = nurbs_line([0.0, 2.0], [-4.0, 2.0])  # length 4
    path = Path([first, bend, last])
    assert path.length == pytest.approx(7 + math.pi, rel=1e-13)
    np.testing.assert_allclose(path.joints, [3.0, 3.0 + math.pi], rtol=1e-13)
    assert not path.closed
    idx, t = path.locate(np.array([0.0, 1.5, 3.0 + math.pi / 2, 5.0 + math.pi, 7.0 + math.pi]))
    np.testing.assert_array_equal(idx, [0, 0, 1, 2, 2])
    np.testing.assert_allclose(t[[0, 1, 3, 4]], [0.0, 0.5, 0.5, 1.0], atol=1e-12)
    np.testing.assert_allclose(path.point(3.0 + math.pi / 2)[0], [2 * math.sqrt(0.5)] * 2, atol=1e-12)
    # arc_length_of is the inverse of locate
    s = np.linspace(0, path.length, 37)
    idx, t = path.locate(s)
    back = np.array([path.arc_length_of(i, np.array([ti]))[0] for i, ti in zip(idx, t)])
    np.testing.assert_allclose(back, s, atol=1e-10)


def test_path_evaluate_returns_curve_derivatives():
    """evaluate(s, 1)[1] is the derivative w.r.t. the curve's own parameter (here a line of
    length 5 on [0, 1]: derivative = b - a)."""
    path = Path([nurbs_line([0, 0, 0], [3, 4, 0])])
    d = path.evaluate(np.array([0.0, 2.5, 5.0]), 2)
    assert d.shape == (3, 3, 3)
    np.testing.assert_allclose(d[0], [[0, 0, 0], [1.5, 2, 0], [3, 4, 0]], atol=1e-14)
    np.testing.assert_allclose(d[1], [[3, 4, 0]] * 3, atol=1e-14)
    np.testing.assert_allclose(d[2], 0.0, atol=1e-14)


def test_zero_length_edges_are_dropped():
    """A degenerate edge between two real ones is ignored (its length is below join_tol)."""
    a = nurbs_line([0, 0, 0], [1, 0, 0])
    dot = nurbs_line([1, 0, 0], [1, 0, 0])
    b = nurbs_line([1, 0, 0], [1, 2, 0])
    path = Path([a, dot, b])
    assert len(path.curves) == 2
    assert path.length == pytest.approx(3.0)
    np.testing.assert_allclose(path.joints, [1.0])


def test_degenerate_trajectory_raises_zero_length_error():
    """A curve that is a single point has no length: ZeroLengthError (an InputError) says so."""
    with pytest.raises(ZeroLengthError, match="zero length"):
        Path([nurbs_line([1, 2, 3], [1, 2, 3])])
    point_cubic = Nurbs(3, [0, 0, 0, 0, 1, 1, 1, 1], np.tile([0.5, 0.5, 0.5], (4, 1)))
    with pytest.raises(InputError, match="zero length"):
        Path([point_cubic])


def test_empty_trajectory_raises():
    with pytest.raises(TrajectoryError, match="no edge"):
        Path([])


def test_gap_between_edges_raises_trajectory_error():
    """Edges that do not meet: TrajectoryError naming the gap size and the edge it follows."""
    a = nurbs_line([0, 0, 0], [1, 0, 0])
    b = nurbs_line([1.5, 0, 0], [2.5, 0, 0])
    with pytest.raises(TrajectoryError, match=r"gap of 0\.5 mm follows edge 1"):
        Path([a, b])


def test_tiny_gap_within_tolerance_is_accepted():
    """A gap far below join_tol is not a gap; the path is connected."""
    a = nurbs_line([0, 0, 0], [1, 0, 0])
    b = nurbs_line([1 + 1e-9, 0, 0], [2, 0, 0])
    assert Path([a, b]).length == pytest.approx(2.0, abs=1e-8)


def test_closed_detection():
    """A full circle is closed; an arc of 3/4 circle is not; a closed square polyline is."""
    assert Path(quarter_arcs(1.0)).closed
    assert not Path(quarter_arcs(1.0)[:3]).closed
    sq = [[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]]
    assert Path([nurbs_line(sq[i], sq[i + 1]) for i in range(4)]).closed


def test_breaks_are_joints_and_weak_knots():
    """Path.breaks: the joints between curves plus the interior knots where a curve is less
    smooth than the frames need (a double knot on a cubic makes it only C1): here a line
    (length 1) then a cubic with a double knot at its parameter 1."""
    line = nurbs_line([0, 0, 0], [1, 0, 0])
    cubic = Nurbs(3, [0, 0, 0, 0, 1, 1, 2, 2, 2, 2],
                  [[1, 0, 0], [2, 0, 0], [3, 1, 0], [4, 1, 0], [5, 2, 1], [6, 2, 1]])
    path = Path([line, cubic])
    breaks = path.breaks
    np.testing.assert_allclose(breaks[0], 1.0, rtol=1e-13)
    knot_s = path.arc_length_of(1, np.array([1.0]))[0]
    assert any(abs(b - knot_s) < 1e-12 for b in breaks)
    assert np.all(np.diff(breaks) > 0)
    assert np.all((breaks > 0) & (breaks < path.length))
    # a single straight line has none
    assert len(Path([line]).breaks) == 0


# --------------------------------------------------------------------------- circular arcs by arc length


def lifted(curve, tilt=0.3):
    """A planar 2D curve placed in 3D in a tilted plane through (1, 2, 3)."""
    c, s = math.cos(tilt), math.sin(tilt)
    axes = np.array([[1.0, 0.0, 0.0], [0.0, c, s]])
    return Nurbs(curve.degree, curve.knots, curve.poles @ axes + [1.0, 2.0, 3.0], curve.weights)


def nine_pole_circle(radius):
    w = math.sqrt(0.5)
    sq = np.array([[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0]], float)
    knots = np.array([0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4], float)
    return Nurbs(2, knots, radius * sq, [1, w, 1, w, 1, w, 1, w, 1])


@pytest.mark.parametrize("curve", [
    lifted(nine_pole_circle(2.0)),
    lifted(arc(3.0, 2.5, start=0.4, center=(1.0, -1.0))),
    lifted(arc(0.5, 0.05, start=-1.0)),
], ids=["circle", "arc", "small-arc"])
def test_circular_arc_by_arc_length_equals_the_numerical_table(curve):
    """An exact rational circle or arc is recognised; its analytic arc length r * angle and its
    points by arc length agree with Path's numerical table (Gauss-Legendre and its inverse)."""
    arc_path = CircularArc.of(curve)
    assert arc_path is not None
    table = Path([curve], accuracy=1e-13)
    assert arc_path.length == pytest.approx(table.length, rel=1e-13)
    s = np.linspace(0.0, table.length, 301)
    np.testing.assert_allclose(arc_path.point(s), table.point(s), atol=1e-11 * table.length + 1e-13)


def test_curves_that_are_not_circular_arcs_are_not_recognised():
    """An ellipse (a circle stretched in one direction), a polynomial quadratic and a line
    keep the numerical arc-length table."""
    circle = nine_pole_circle(2.0)
    ellipse = Nurbs(2, circle.knots, circle.poles * [1.0, 1.0 + 1e-7], circle.weights)
    for curve in (ellipse, parabola(1.0), nurbs_line([0, 0], [1, 1])):
        assert CircularArc.of(lifted(curve)) is None
