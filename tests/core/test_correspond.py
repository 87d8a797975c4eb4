"""The arc-length correspondence of two arcs (GenCone.core.g1.correspond, thesis VII.3.2.2),
judged by code of this file: a Cox-de Boor recursion and arc lengths of dense polylines."""

import numpy as np
import pytest

from GenCone.core.bspline import Nurbs
from GenCone.core.g1 import correspond


def de_boor(knots, degree, poles, t):
    """The B-spline at t by the Cox-de Boor recursion of the basis (written here, not GenCone's)."""
    knots = np.asarray(knots, float)
    poles = np.asarray(poles, float)
    n = len(poles)
    out = []
    for x in np.atleast_1d(t):
        x = min(max(x, knots[degree]), knots[n])
        basis = np.array([1.0 if (knots[i] <= x < knots[i + 1]) else 0.0 for i in range(len(knots) - 1)])
        if x == knots[n]:  # the end: the last non-empty span
            last = max(i for i in range(len(knots) - 1) if knots[i] < knots[i + 1])
            basis[:] = 0.0
            basis[last] = 1.0
        for d in range(1, degree + 1):
            new = np.zeros(len(knots) - d - 1)
            for i in range(len(new)):
                left = 0.0 if knots[i + d] == knots[i] else (x - knots[i]) / (knots[i + d] - knots[i]) * basis[i]
                right = 0.0 if knots[i + d + 1] == knots[i + 1] else \
                    (knots[i + d + 1] - x) / (knots[i + d + 1] - knots[i + 1]) * basis[i + 1]
                new[i] = left + right
            basis = new
        out.append(basis[:n] @ poles)
    return np.array(out)


def polyline_shares(knots, degree, poles, t, dense=20001):
    """Shares of length at the parameters t, from a polyline of ``dense`` points."""
    lo, hi = knots[degree], knots[len(poles)]
    u = np.linspace(lo, hi, dense)
    pts = de_boor(knots, degree, poles, u)
    cumulative = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    return np.interp(t, u, cumulative / cumulative[-1])


# an arc that runs fast at its start and slowly at its end, and one of nearly even speed
FAST = Nurbs(3, [0, 0, 0, 0, 0.5, 1, 1, 1, 1], [[0, 0, 0], [6, 1, 0], [9, 2, 1], [9.8, 2.4, 1.2], [10, 2.5, 1.3]])
EVEN = Nurbs(3, [0, 0, 0, 0, 1, 1, 1, 1], [[0, 5, 0], [3.3, 5.4, 0.2], [6.7, 5.4, 0.4], [10, 5, 0.6]])


def test_the_pace_walks_the_second_arc_at_the_first_ones_shares_of_length():
    phi, before, after = correspond.pace(FAST, EVEN)
    s = np.linspace(0.0, 1.0, 301)
    share_fast = polyline_shares(FAST.knots, 3, FAST.poles, s)
    share_even = polyline_shares(EVEN.knots, 3, EVEN.poles, s)
    assert before == pytest.approx(np.max(np.abs(share_fast - share_even)), abs=2e-4) and before > 0.1
    walked = polyline_shares(EVEN.knots, 3, EVEN.poles, de_boor(phi.knots, 3, phi.poles, s)[:, 0])
    print("\n[correspond] shares apart by %.3g at equal parameters, %.3g at the pace" % (before, after))
    assert np.max(np.abs(walked - share_fast)) < 2e-3 and after < 2e-3
    assert phi(np.array([0.0, 1.0]))[:, 0] == pytest.approx([0.0, 1.0], abs=1e-15)
    assert np.all(np.diff(phi.poles[:, 0]) > 0)  # increasing


def test_compose_is_the_arc_at_the_pace_exactly_and_as_smooth_as_both():
    """A cubic with a double knot (C1 there) composed with a cubic pace of 3 spans: degree 9, the
    composite equal to the arc at the pace to rounding (de Boor written here), knots of
    multiplicity 9 - 1 at the double knot's preimage and 9 - 2 at the pace's knots."""
    curve = Nurbs(3, [0, 0, 0, 0, 0.3, 0.6, 0.6, 1, 1, 1, 1],
                  [[0, 0, 0], [1, 2, 0], [3, 3, 1], [5, 2, 2], [6, 0, 2], [8, -1, 1], [9, 0, 0]])
    phi = Nurbs(3, [0, 0, 0, 0, 1 / 3, 2 / 3, 1, 1, 1, 1], [[0.0], [0.1], [0.3], [0.7], [0.85], [1.0]])
    out = correspond.compose(curve, phi)
    assert out.degree == 9
    s = np.random.default_rng(4).uniform(0, 1, 200)
    expected = de_boor(curve.knots, 3, curve.poles, de_boor(phi.knots, 3, phi.poles, s)[:, 0])
    assert np.max(np.linalg.norm(de_boor(out.knots, 9, out.poles, s) - expected, axis=1)) < 1e-11
    inner = out.knots[(out.knots > 0) & (out.knots < 1)]
    values, counts = np.unique(np.round(inner, 10), return_counts=True)
    at_double = float(correspond.inverse(phi, [0.6])[0])
    assert dict(zip(values.tolist(), counts.tolist())) == pytest.approx(
        {round(1 / 3, 10): 7, round(2 / 3, 10): 7, round(float(correspond.inverse(phi, [0.3])[0]), 10): 7,
         round(at_double, 10): 8})
    assert de_boor(phi.knots, 3, phi.poles, [at_double])[0, 0] == pytest.approx(0.6, abs=1e-14)


def test_arcs_that_are_not_clamped_polynomials_are_refused():
    closed = Nurbs(3, np.arange(11.0), np.zeros((7, 3)), periodic=True)
    with pytest.raises(ValueError, match="clamped polynomial"):
        correspond.pace(closed, EVEN)



@pytest.mark.parametrize("degrees", [30.0, 90.0, 150.0])
def test_coons_lengths_put_the_armatures_middle_on_the_circular_arc(degrees):
    """VII.3.2.2's armature takes Coons' tangent lengths: the cubic from P0 to P1 whose end
    tangents turn by theta, with tangents of chord x coons_factor, passes through the middle of
    the circular arc with those ends and tangents (closed form: its radius, R = chord / (2
    sin(theta / 2))), which the chord alone (factor 1) misses."""
    from GenCone.core.branching import coons_factor

    theta = np.radians(degrees)
    R = 7.0
    p0, p1 = R * np.array([np.cos(-theta / 2), np.sin(-theta / 2), 0]), R * np.array([np.cos(theta / 2), np.sin(theta / 2), 0])
    t0 = np.array([-np.sin(-theta / 2), np.cos(-theta / 2), 0.0])
    t1 = np.array([-np.sin(theta / 2), np.cos(theta / 2), 0.0])
    field = lambda v: Nurbs(1, [0, 0, 1, 1], [v * 2.0, v * 2.0])  # constant cross fields of length 2
    factor = coons_factor(field(t0), field(t1))
    chord = np.linalg.norm(p1 - p0)

    def middle(length):
        return 0.5 * (p0 + p1) + 0.125 * length * (t0 - t1)  # the cubic Hermite at t = 1/2

    assert np.linalg.norm(middle(chord * factor)) == pytest.approx(R, rel=1e-12)
    assert abs(np.linalg.norm(middle(chord)) - R) > 1e-4 * R
