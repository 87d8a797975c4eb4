"""The junction patches' spline algebra (GenCone.core.g1.splines) and the bridge patch
(GenCone.core.g1.bridge), against pointwise evaluation (Cox-de Boor) and normals."""

import numpy as np
import pytest

from GenCone.core.bspline import Nurbs, distinct_knots, evaluate_poles
from GenCone.core.g1 import bezier, bridge, splines

T = np.linspace(0.0, 1.0, 61)


def curve(seed, knots=(0, 0, 0, 0, 0.3, 0.3, 0.6, 1, 1, 1, 1), dim=3):
    rng = np.random.default_rng(seed)
    knots = np.asarray(knots, float)
    return Nurbs(3, knots, rng.normal(size=(len(knots) - 4, dim)))


def test_derivative_elevation_and_products_are_the_same_functions():
    c = curve(1)
    d = splines.derivative(c)
    assert d.degree == 2
    np.testing.assert_allclose(d(T), c.evaluate(T, 1)[1], atol=1e-12)
    e = splines.elevate(c, 2)
    assert e.degree == 5 and list(distinct_knots(e.knots)[1]) == [6, 4, 3, 6]  # every knot 2 more times
    np.testing.assert_allclose(e(T), c(T), atol=1e-12)
    f = [1.0, -2.0, 0.5]
    g = splines.times_polynomial(c, f)
    assert g.degree == 5
    np.testing.assert_allclose(g(T), c(T) * bezier.evaluate(f, T)[:, None], atol=1e-12)


def test_a_common_space_holds_curves_of_other_degrees_and_knots():
    a = curve(2)
    b = Nurbs(2, [0, 0, 0, 0.5, 1, 1, 1], np.random.default_rng(3).normal(size=(4, 3)))
    a2, b2 = splines.common_space([a, b])
    assert a2.degree == b2.degree == 3 and np.array_equal(a2.knots, b2.knots)
    # 0.3 (double in the cubic), 0.5 (simple in the quadratic: twice in the cubic), 0.6
    assert list(distinct_knots(a2.knots)[0]) == [0, 0.3, 0.5, 0.6, 1] and list(distinct_knots(a2.knots)[1]) == [4, 2, 2, 1, 4]
    np.testing.assert_allclose(a2(T), a(T), atol=1e-12)
    np.testing.assert_allclose(b2(T), b(T), atol=1e-12)


@pytest.mark.parametrize("lo, hi", [(0.0, 0.45), (0.45, 1.0), (0.3, 0.6), (0.1, 0.3)])
def test_pieces_of_clamped_and_unwrapped_curves(lo, hi):
    c = curve(4)
    q = splines.piece(c, lo, hi)
    t = np.linspace(lo, hi, 41)
    assert q.clamped and q.domain == (lo, hi)
    np.testing.assert_allclose(q(t), c(t), atol=1e-13)
    u = Nurbs(3, np.arange(12.0), np.random.default_rng(5).normal(size=(8, 3)))  # a closed section's storage
    a, b = u.domain
    q = splines.piece(u, a + (b - a) * lo, a + (b - a) * hi)
    t = a + (b - a) * t
    np.testing.assert_allclose(q(t), u(t), atol=1e-13)


def neighbour(boundary, side, seed):
    """A surface, cubic Bezier in v, whose v = 1 (side "before") or v = 0 ("after") row is
    ``boundary``: (poles (n, 4, 3) on boundary's knots, its cross derivative curve there, from
    the surface before the bridge toward the one after)."""
    rng = np.random.default_rng(seed)
    n = len(boundary.poles)
    rows = [boundary.poles + k * rng.normal(size=(n, 3)) * 0.5 + k * np.array([0, 0, 1.0]) for k in range(4)]
    rows = rows[::-1] if side == "before" else rows
    poles = np.stack(rows, axis=1)
    knots_v = np.array([0, 0, 0, 0, 1, 1, 1, 1.0])
    v = 1.0 if side == "before" else 0.0
    cross = np.stack([evaluate_poles(knots_v, 3, poles[i], np.array([v]), nd=1)[1][0] for i in range(n)])
    # d/dv at v = 1 of the surface before and at v = 0 of the one after both point from A to B
    return poles, Nurbs(boundary.degree, boundary.knots, cross)


def patch_point(deg, knots, poles, s, t, ds=0, dt=0):
    """Point or first derivatives of a patch (s: B-spline, t: cubic Bezier) at (s[k], t[k])."""
    out = []
    for si, ti in zip(s, t):
        rows = evaluate_poles(knots, deg, poles, np.array([si]), nd=1)[ds][0]  # (4, 3)
        c = bezier.derivative(rows) if dt else rows
        out.append(bezier.evaluate(c, [ti])[0])
    return np.array(out)


def surface_normal(poles_s_v, knots_s, deg_s, s, v):
    knots_v = np.array([0, 0, 0, 0, 1, 1, 1, 1.0])
    out = []
    for si, vi in zip(s, v):
        d_s = evaluate_poles(knots_s, deg_s, poles_s_v, np.array([si]), nd=1)  # (2, 1, 4, 3)
        ps, pss = d_s[0][0], d_s[1][0]
        a = evaluate_poles(knots_v, 3, ps, np.array([vi]), nd=1)
        b = evaluate_poles(knots_v, 3, pss, np.array([vi]))
        out.append(np.cross(b[0][0], a[1][0]))
    n = np.array(out)
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def angles(a, b):
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.abs(np.sum(a * b, axis=1)))


@pytest.mark.parametrize("tilt", [None, [0.0, 0.4, -0.3]])
def test_a_bridge_joins_its_neighbours_g1_by_construction(tilt):
    """Boundary rows are the neighbours' boundaries; the cross derivatives are la (A_x + m A');
    the normals agree across both boundaries to rounding (with a tilt too)."""
    a = curve(6)
    b = Nurbs(3, a.knots, a.poles + np.array([20.0, 5.0, 0.0]) + np.random.default_rng(7).normal(size=a.poles.shape))
    sa, ax = neighbour(a, "before", 8)
    sb, bx = neighbour(b, "after", 9)
    deg, knots, poles = bridge.bridge(a, ax, b, bx, ma=tilt, mb=tilt)
    s = np.linspace(0.01, 0.99, 101)
    np.testing.assert_allclose(patch_point(deg, knots, poles, s, 0 * s), a(s), atol=1e-12)
    np.testing.assert_allclose(patch_point(deg, knots, poles, s, 0 * s + 1), b(s), atol=1e-12)
    la, lb = bridge.default_scale(a, b, ax), bridge.default_scale(a, b, bx)
    m = 0 if tilt is None else bezier.evaluate(tilt, s)[:, None]
    want = la * (ax(s) + m * a.evaluate(s, 1)[1])
    np.testing.assert_allclose(patch_point(deg, knots, poles, s, 0 * s, dt=1), want, atol=1e-10)
    n_bridge0 = np.cross(patch_point(deg, knots, poles, s, 0 * s, ds=1), patch_point(deg, knots, poles, s, 0 * s, dt=1))
    n_bridge1 = np.cross(patch_point(deg, knots, poles, s, 0 * s + 1, ds=1), patch_point(deg, knots, poles, s, 0 * s + 1, dt=1))
    n_a = surface_normal(sa, a.knots, 3, s, 0 * s + 1)
    n_b = surface_normal(sb, b.knots, 3, s, 0 * s)
    assert angles(n_bridge0, n_a).max() < 1e-12
    assert angles(n_bridge1, n_b).max() < 1e-12


def test_a_quintic_bridge_takes_the_corner_second_derivatives_and_keeps_its_joins():
    """``second``: the patch becomes quintic in t; at its four corners R_tt is what was asked,
    along both boundaries R and R_t stay the cubic's (so the G1 joins are the same), and with
    no corner asked it is the cubic itself, elevated."""
    a = curve(16)
    b = Nurbs(3, a.knots, a.poles + np.array([15.0, 3.0, 2.0]))
    _, ax = neighbour(a, "before", 17)
    _, bx = neighbour(b, "after", 18)
    tilt = [0.3, -0.2]
    cubic = bridge.bridge(a, ax, b, bx, ma=tilt, mb=tilt)
    same = bridge.bridge(a, ax, b, bx, ma=tilt, mb=tilt, second=((None, None), (None, None)))
    assert same[2].shape[1] == 6
    s = np.linspace(0, 1, 41)

    def rows(patch, si):
        return evaluate_poles(patch[1], patch[0], patch[2], np.array([si]))[0][0]

    for si in s:
        np.testing.assert_allclose(bezier.evaluate(rows(same, si), T), bezier.evaluate(rows(cubic, si), T), atol=1e-11)
    rng = np.random.default_rng(19)
    want = rng.normal(size=(4, 3)) * 10
    quintic = bridge.bridge(a, ax, b, bx, ma=tilt, mb=tilt, second=((want[0], want[1]), (want[2], want[3])))
    for si, (ka, kb) in ((0.0, (0, 2)), (1.0, (1, 3))):
        r = rows(quintic, si)
        d2 = bezier.derivative(bezier.derivative(r))
        np.testing.assert_allclose(bezier.evaluate(d2, [0.0])[0], want[ka], atol=1e-10)
        np.testing.assert_allclose(bezier.evaluate(d2, [1.0])[0], want[kb], atol=1e-10)
    for si in s:
        r5, r3 = rows(quintic, si), rows(cubic, si)
        for t in (0.0, 1.0):
            np.testing.assert_allclose(bezier.evaluate(r5, [t]), bezier.evaluate(r3, [t]), atol=1e-11)
            np.testing.assert_allclose(bezier.evaluate(bezier.derivative(r5), [t]),
                                       bezier.evaluate(bezier.derivative(r3), [t]), atol=1e-10)


def test_a_bridge_needs_positive_scales_and_one_domain():
    a = curve(10)
    with pytest.raises(ValueError, match="positive"):
        bridge.bridge(a, a, a, a, la=-1.0)
    other = Nurbs(3, [0, 0, 0, 0, 2, 2, 2, 2], a.poles[:4])
    with pytest.raises(ValueError, match="domain"):
        bridge.bridge(a, a, other, other)


def test_a_piece_of_a_rational_arc_is_the_same_arc():
    """A trajectory's arc trimmed at its limit sections: the weights go with the poles."""
    import math

    half = math.pi / 4
    arc = Nurbs(2, [0, 0, 0, 1, 1, 1], np.array([[1.0, 0, 0], [1.0, 1.0, 0], [0, 1.0, 0]]),
                np.array([1.0, math.cos(half), 1.0]))
    q = splines.piece(arc, 0.2, 0.7)
    t = np.linspace(0.2, 0.7, 31)
    assert q.rational and q.domain == (0.2, 0.7)
    np.testing.assert_allclose(q(t), arc(t), atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(q(t), axis=1), 1.0, atol=1e-14)
