"""B-spline and NURBS kernel (GenCone.core.bspline): evaluation, derivatives, interpolation.

Truths used here are independent of the code under test: the Cox-de Boor recursion of thesis
Annexe 1 written out naively, Bernstein polynomials, central finite differences, the exact
rational circle, polynomial reproduction, and the thesis Annexe 2 interpolation systems solved
with a dense numpy solver and evaluated as an unclamped uniform B-spline.
"""

import math

import numpy as np
import pytest

from GenCone.core.bspline import (
    Nurbs,
    PolyCurve,
    basis_derivatives,
    cubic_interpolation,
    end_derivatives,
    evaluate_poles,
    find_span,
    interpolate_uniform,
    rational_derivatives,
    spline_interpolation,
)

SQRT_HALF = math.sqrt(0.5)


# --------------------------------------------------------------------------- helpers


def random_clamped_knots(rng, degree, n_poles, repeat=True):
    """A clamped knot vector on [a, b] with random interior knots (some repeated)."""
    a = rng.uniform(-2.0, 1.0)
    b = a + rng.uniform(0.5, 4.0)
    n_inner = n_poles - degree - 1
    inner = np.sort(rng.uniform(a, b, n_inner))
    if repeat and n_inner >= 2 and degree >= 2:
        # give one interior knot multiplicity 2 (still < degree + 1)
        inner[1] = inner[0]
    return np.concatenate([[a] * (degree + 1), inner, [b] * (degree + 1)])


def cox_de_boor(knots, degree, i, u):
    """N_{i,degree}(u) by the plain recursion of thesis Annexe 1 (0/0 := 0), half-open spans."""
    if degree == 0:
        return 1.0 if knots[i] <= u < knots[i + 1] else 0.0
    out = 0.0
    d1 = knots[i + degree] - knots[i]
    if d1 > 0:
        out += (u - knots[i]) / d1 * cox_de_boor(knots, degree - 1, i, u)
    d2 = knots[i + degree + 1] - knots[i + 1]
    if d2 > 0:
        out += (knots[i + degree + 1] - u) / d2 * cox_de_boor(knots, degree - 1, i + 1, u)
    return out


def span_sample_points(knots, fractions=(0.17, 0.5, 0.83)):
    """Points strictly inside every non-empty knot span, with the span width."""
    uniq = np.unique(knots)
    pts, widths = [], []
    for a, b in zip(uniq[:-1], uniq[1:]):
        for f in fractions:
            pts.append(a + f * (b - a))
            widths.append(b - a)
    return np.array(pts), np.array(widths)


def central_difference(fn, u, h):
    """Fourth-order central difference of fn (returns (m, dim)) at u, step h (per point)."""
    h = h[:, None]
    return (-fn(u + 2 * h[:, 0]) + 8 * fn(u + h[:, 0]) - 8 * fn(u - h[:, 0]) + fn(u - 2 * h[:, 0])) / (12 * h)


def quarter_circle(radius=1.0):
    """Exact rational quadratic arc of angle pi/2 from (r, 0) to (0, r)."""
    return Nurbs(2, [0, 0, 0, 1, 1, 1], radius * np.array([[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]), [1.0, SQRT_HALF, 1.0])


def full_circle_9(radius=1.0, center=(0.0, 0.0)):
    """Clamped 9-pole rational quadratic full circle, knots [0,0,0,1,1,2,2,3,3,4,4,4] * pi/2."""
    sq = np.array([[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0]], float)
    weights = [1, SQRT_HALF, 1, SQRT_HALF, 1, SQRT_HALF, 1, SQRT_HALF, 1]
    knots = np.array([0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4], float) * np.pi / 2
    return Nurbs(2, knots, radius * sq + np.asarray(center), weights)


def random_curve(rng, degree, n_poles, dim=3, rational=False):
    knots = random_clamped_knots(rng, degree, n_poles)
    poles = rng.normal(size=(n_poles, dim))
    weights = rng.uniform(0.3, 3.0, n_poles) if rational else None
    return Nurbs(degree, knots, poles, weights)


def thesis_open_poles(points):
    """Thesis Annexe 2, case 1: P_i = (V_{i-1} + 4 V_i + V_{i+1}) / 6, i = 1..n, plus the
    natural end rows V_0 - 2 V_1 + V_2 = 0 and V_{n-1} - 2 V_n + V_{n+1} = 0, solved densely."""
    pts = np.asarray(points, float)
    n = len(pts)
    m = np.zeros((n + 2, n + 2))
    rhs = np.zeros((n + 2, pts.shape[1]))
    m[0, 0:3] = [1.0, -2.0, 1.0]
    for i in range(1, n + 1):
        m[i, i - 1:i + 2] = np.array([1.0, 4.0, 1.0]) / 6.0
        rhs[i] = pts[i - 1]
    m[n + 1, n - 1:n + 2] = [1.0, -2.0, 1.0]
    return np.linalg.solve(m, rhs)


def thesis_closed_poles(points):
    """Thesis Annexe 2, case 2: the cyclic system M_F V = P (indices modulo n), solved densely."""
    pts = np.asarray(points, float)
    n = len(pts)
    m = np.zeros((n, n))
    for i in range(n):
        m[i, (i - 1) % n] += 1.0 / 6.0
        m[i, i] += 4.0 / 6.0
        m[i, (i + 1) % n] += 1.0 / 6.0
    return np.linalg.solve(m, pts)


# --------------------------------------------------------------------------- basis functions


@pytest.mark.parametrize("degree", [1, 2, 3, 4, 5])
@pytest.mark.parametrize("seed", range(4))
def test_partition_of_unity_and_derivative_sums(degree, seed):
    """sum_r N_r(u) = 1 and sum_r N_r^(k)(u) = 0 on the whole domain (thesis Annexe 1),
    N_r >= 0, over random clamped knot vectors with repeated interior knots."""
    rng = np.random.default_rng(100 * degree + seed)
    n_poles = int(rng.integers(degree + 1, degree + 15))
    knots = random_clamped_knots(rng, degree, n_poles)
    a, b = knots[degree], knots[n_poles]
    u = np.concatenate([np.linspace(a, b, 501), np.unique(knots), rng.uniform(a, b, 200)])
    spans = find_span(knots, degree, n_poles, u)
    ders = basis_derivatives(knots, degree, spans, u, degree)
    assert ders.shape == (len(u), degree + 1, degree + 1)
    np.testing.assert_allclose(ders[:, 0, :].sum(axis=1), 1.0, rtol=0, atol=1e-13)
    assert ders[:, 0, :].min() >= -1e-14
    scale = np.abs(ders[:, 1:, :]).max() if degree >= 1 else 1.0
    np.testing.assert_allclose(ders[:, 1:, :].sum(axis=2), 0.0, rtol=0, atol=1e-11 * max(scale, 1.0))


@pytest.mark.parametrize("degree", [1, 2, 3, 4, 5])
def test_basis_matches_cox_de_boor_recursion(degree):
    """Values of basis_derivatives equal the naive Cox-de Boor recursion (thesis Annexe 1)."""
    rng = np.random.default_rng(7 + degree)
    n_poles = degree + 6
    knots = random_clamped_knots(rng, degree, n_poles)
    a, b = knots[degree], knots[n_poles]
    u = np.concatenate([rng.uniform(a, b, 60), np.unique(knots)[:-1]])
    spans = find_span(knots, degree, n_poles, u)
    ders = basis_derivatives(knots, degree, spans, u, 0)[:, 0, :]
    for m, (uu, k) in enumerate(zip(u, spans)):
        assert knots[k] <= uu < knots[k + 1]
        full = np.array([cox_de_boor(knots, degree, i, uu) for i in range(n_poles)])
        expected = full[k - degree:k + 1]
        np.testing.assert_allclose(ders[m], expected, rtol=0, atol=1e-13)
        # the functions outside the span window vanish
        assert np.abs(np.delete(full, np.arange(k - degree, k + 1))).max(initial=0.0) == 0.0


def test_find_span_clamps_to_domain():
    """find_span returns the last non-empty span at the domain end and stays inside the domain."""
    knots = np.array([0, 0, 0, 1, 2, 2, 3, 3, 3], float)
    spans = find_span(knots, 2, 6, np.array([-1.0, 0.0, 0.5, 1.0, 2.0, 2.5, 3.0, 4.0]))
    np.testing.assert_array_equal(spans, [2, 2, 2, 3, 5, 5, 5, 5])


@pytest.mark.parametrize("degree", [1, 2, 3, 4, 5])
def test_bezier_matches_bernstein_polynomials(degree):
    """On knots [0]*(p+1) + [1]*(p+1) the curve is sum P_i C(p,i) t^i (1-t)^(p-i); its
    derivatives (exact polynomial differentiation) match evaluate() of every order."""
    rng = np.random.default_rng(degree)
    poles = rng.normal(size=(degree + 1, 3))
    curve = Nurbs(degree, [0.0] * (degree + 1) + [1.0] * (degree + 1), poles)
    P = np.polynomial.Polynomial
    t = np.linspace(0.0, 1.0, 41)
    got = curve.evaluate(t, degree + 1)
    for dim in range(3):
        poly = sum(
            poles[i, dim] * math.comb(degree, i) * P([0, 1]) ** i * P([1, -1]) ** (degree - i) for i in range(degree + 1)
        )
        for k in range(degree + 2):
            np.testing.assert_allclose(got[k, :, dim], poly.deriv(k)(t), rtol=0, atol=1e-11 * (1 + 4**k))


# --------------------------------------------------------------------------- derivatives


@pytest.mark.parametrize("rational", [False, True], ids=["polynomial", "rational"])
@pytest.mark.parametrize("degree", [1, 2, 3, 4, 5])
@pytest.mark.parametrize("order", [1, 2, 3])
def test_derivatives_match_finite_differences(rational, degree, order):
    """The derivative of order k from Nurbs.evaluate equals a 4th-order central difference of
    the order k-1 derivative, strictly inside knot spans (rational derivatives: P&T A4.2)."""
    rng = np.random.default_rng(1000 * order + 10 * degree + rational)
    curve = random_curve(rng, degree, degree + 5, rational=rational)
    u, widths = span_sample_points(curve.knots[degree:len(curve.poles) + 1])
    h = 1e-3 * widths
    got = curve.evaluate(u, order)[order]
    fd = central_difference(lambda x: curve.evaluate(x, order - 1)[order - 1], u, h)
    scale = max(1.0, np.abs(fd).max())
    np.testing.assert_allclose(got, fd, rtol=0, atol=1e-6 * scale)
    if not rational and order > degree:
        assert np.abs(got).max() == 0.0  # a polynomial of degree p has no derivative above p


def test_rational_derivatives_of_homogeneous_parts():
    """rational_derivatives reproduces the quotient rule on a/w for polynomials a, w known in
    closed form: a = (t^2, t^3), w = 1 + t^2."""
    t = np.linspace(-1.0, 2.0, 13)
    a = np.array([
        np.c_[t**2, t**3],
        np.c_[2 * t, 3 * t**2],
        np.c_[2 + 0 * t, 6 * t],
        np.c_[0 * t, 6 + 0 * t],
    ])
    w = np.array([1 + t**2, 2 * t, 2 + 0 * t, 0 * t])
    out = rational_derivatives(a, w)
    # f1 = t^2/(1+t^2) = 1 - 1/(1+t^2);  f2 = t^3/(1+t^2) = t - t/(1+t^2)
    g = 1 + t**2
    f1 = [1 - 1 / g, 2 * t / g**2, (2 - 6 * t**2) / g**3, (24 * t**3 - 24 * t) / g**4]
    f2 = [t - t / g, 1 - (1 - t**2) / g**2, (6 * t - 2 * t**3) / g**3, (6 - 36 * t**2 + 6 * t**4) / g**4]
    for k in range(4):
        np.testing.assert_allclose(out[k, :, 0], f1[k], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(out[k, :, 1], f2[k], rtol=1e-12, atol=1e-12)


# --------------------------------------------------------------------------- rational circle


@pytest.mark.parametrize("radius", [1.0, 0.01, 250.0])
def test_rational_quarter_circle_is_exact(radius):
    """Weights (1, sqrt(1/2), 1) make the quadratic arc a true circle: |C| = r, C . C' = 0
    (tangent), C(1/2) at 45 degrees by symmetry, and curvature |C' x C''| / |C'|^3 = 1/r."""
    curve = quarter_circle(radius)
    assert curve.rational
    u = np.linspace(0.0, 1.0, 1001)
    d = curve.evaluate(u, 2)
    np.testing.assert_allclose(np.linalg.norm(d[0], axis=1), radius, rtol=1e-14, atol=0)
    speed = np.linalg.norm(d[1], axis=1)
    assert speed.min() > 0.5 * radius
    cosine = np.sum(d[0] * d[1], axis=1) / (radius * speed)
    np.testing.assert_allclose(cosine, 0.0, atol=1e-14)
    np.testing.assert_allclose(curve(0.5)[0], radius * np.array([SQRT_HALF, SQRT_HALF]), rtol=1e-14)
    cross = d[1][:, 0] * d[2][:, 1] - d[1][:, 1] * d[2][:, 0]
    np.testing.assert_allclose(cross / speed**3, 1.0 / radius, rtol=1e-12)
    # counter-clockwise: the tangent at the start is +Y
    np.testing.assert_allclose(d[1][0] / speed[0], [0.0, 1.0], atol=1e-15)


def test_nine_pole_full_circle_is_exact_and_closed():
    """The 9-pole clamped rational circle: on the circle everywhere, closed, and with its
    domain [0, 2 pi]; the point at u = k pi/2 is the k-th axis point."""
    curve = full_circle_9(3.0, center=(1.0, -2.0))
    u = np.linspace(*curve.domain, 4001)
    p = curve(u)
    np.testing.assert_allclose(np.linalg.norm(p - [1.0, -2.0], axis=1), 3.0, rtol=1e-14)
    np.testing.assert_allclose(curve.domain, (0.0, 2 * np.pi))
    axes = curve(np.arange(5) * np.pi / 2) - [1.0, -2.0]
    np.testing.assert_allclose(axes, 3.0 * np.array([[1, 0], [0, 1], [-1, 0], [0, -1], [1, 0]]), atol=1e-14)
    # the parametrisation is not by angle but the angle increases monotonically
    angle = np.unwrap(np.arctan2(p[:, 1] + 2.0, p[:, 0] - 1.0))
    assert np.all(np.diff(angle) > 0)


# --------------------------------------------------------------------------- reversed / transformed


@pytest.mark.parametrize("rational", [False, True], ids=["polynomial", "rational"])
@pytest.mark.parametrize("degree", [1, 2, 3, 5])
def test_reversed_runs_the_same_points_backwards(rational, degree):
    """c.reversed()(a + b - u) == c(u) over the same domain; first derivatives change sign,
    second derivatives do not."""
    rng = np.random.default_rng(50 + degree + 10 * rational)
    curve = random_curve(rng, degree, degree + 6, rational=rational)
    rev = curve.reversed()
    a, b = curve.domain
    assert rev.domain == pytest.approx((a, b), abs=1e-14)
    u = np.linspace(a, b, 301)
    d = curve.evaluate(u, 2)
    r = rev.evaluate(a + b - u, 2)
    np.testing.assert_allclose(r[0], d[0], rtol=0, atol=1e-12)
    inside, _ = span_sample_points(curve.knots[degree:len(curve.poles) + 1])
    d = curve.evaluate(inside, 2)
    r = rev.evaluate(a + b - inside, 2)
    np.testing.assert_allclose(r[1], -d[1], rtol=1e-9, atol=1e-9)
    if degree >= 2:
        np.testing.assert_allclose(r[2], d[2], rtol=1e-8, atol=1e-8)
    # twice reversed is the original curve
    np.testing.assert_allclose(rev.reversed()(u), curve(u), atol=1e-12)


@pytest.mark.parametrize("rational", [False, True], ids=["polynomial", "rational"])
def test_transformed_equals_transforming_the_points(rational):
    """NURBS are affine invariant: transformed(M, o)(u) = M c(u) + o and derivatives map by M."""
    rng = np.random.default_rng(3 + rational)
    curve = random_curve(rng, 3, 9, rational=rational)
    matrix = rng.normal(size=(3, 3))
    offset = rng.normal(size=3)
    u = np.linspace(*curve.domain, 257)
    moved = curve.transformed(matrix, offset)
    d, m = curve.evaluate(u, 1), moved.evaluate(u, 1)
    np.testing.assert_allclose(m[0], d[0] @ matrix.T + offset, rtol=0, atol=1e-12)
    np.testing.assert_allclose(m[1], d[1] @ matrix.T, rtol=1e-10, atol=1e-10)
    linear = curve.transformed(matrix)
    np.testing.assert_allclose(linear(u), d[0] @ matrix.T, atol=1e-12)
    # the original is untouched
    assert moved.poles is not curve.poles
    np.testing.assert_allclose(curve(u), d[0], atol=0)


def test_transformed_rotation_keeps_circle():
    """A rotated + translated rational circle stays a circle around the moved centre."""
    angle = 0.7
    rot = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    moved = full_circle_9(2.0).transformed(rot, [5.0, 1.0])
    p = moved(np.linspace(*moved.domain, 999))
    np.testing.assert_allclose(np.linalg.norm(p - [5.0, 1.0], axis=1), 2.0, rtol=1e-14)


# --------------------------------------------------------------------------- Nurbs bookkeeping


def test_nurbs_rejects_bad_knot_vectors():
    """Wrong knot count and decreasing knots raise ValueError with what is expected."""
    with pytest.raises(ValueError, match="needs 6 knots for 3 poles of degree 2, got 5"):
        Nurbs(2, [0, 0, 0, 1, 1], np.zeros((3, 2)))
    with pytest.raises(ValueError, match="must not decrease"):
        Nurbs(1, [0, 0, 2, 1, 3], np.zeros((3, 2)))


def test_equal_weights_make_a_polynomial_curve():
    """Constant weights cancel: the curve is stored as polynomial and evaluates the same."""
    rng = np.random.default_rng(5)
    knots = random_clamped_knots(rng, 3, 7)
    poles = rng.normal(size=(7, 3))
    weighted = Nurbs(3, knots, poles, np.full(7, 2.5))
    plain = Nurbs(3, knots, poles)
    assert not weighted.rational
    u = np.linspace(*plain.domain, 50)
    np.testing.assert_allclose(weighted(u), plain(u), atol=1e-15)


def test_one_dimensional_poles_become_columns():
    """Poles given as a flat array are a 1D curve of dim 1."""
    curve = Nurbs(1, [0, 0, 1, 1], [2.0, 5.0])
    assert curve.dim == 1
    np.testing.assert_allclose(curve(np.array([0.0, 0.5, 1.0]))[:, 0], [2.0, 3.5, 5.0])


def test_is_smooth_and_is_straight():
    """is_smooth: interior knot multiplicity < degree; is_straight: poles on the chord."""
    assert full_circle_9().is_smooth() is False  # double knots on a quadratic: C0 joints
    assert quarter_circle().is_smooth() is True
    assert Nurbs(3, [0, 0, 0, 0, 1, 1, 2, 2, 2, 2], np.random.default_rng(0).normal(size=(6, 3))).is_smooth() is True
    assert Nurbs(3, [0, 0, 0, 0, 1, 1, 1, 2, 2, 2, 2], np.random.default_rng(0).normal(size=(7, 3))).is_smooth() is False
    line = Nurbs(3, [0, 0, 0, 0, 1, 1, 1, 1], [[0, 0, 0], [1, 1, 1], [2.5, 2.5, 2.5], [3, 3, 3]])
    assert line.is_straight() is True
    assert quarter_circle().is_straight() is False
    bent = Nurbs(2, [0, 0, 0, 1, 1, 1], [[0, 0], [1, 1e-6], [2, 0]])
    assert bent.is_straight() is False
    assert bent.is_straight(tol=1e-5) is True


# --------------------------------------------------------------------------- interpolation


def random_params(rng, n):
    """Strictly increasing parameters with spacing ratios up to 30."""
    return np.cumsum(np.concatenate([[rng.uniform(-1, 1)], rng.uniform(0.05, 1.5, n - 1)]))


SIZES = [2, 3, 4, 5, 7, 12, 25, 50]


@pytest.mark.parametrize("end", ["natural", "derivative"])
@pytest.mark.parametrize("n", SIZES)
def test_cubic_interpolation_hits_its_points(end, n):
    """The open interpolant passes through every (params[i], values[i]), for any trailing
    shape of the values; the knots are clamped at the data sites."""
    rng = np.random.default_rng(n + (end == "natural") * 1000)
    x = random_params(rng, n)
    for shape in [(n,), (n, 3), (n, 2, 3)]:
        d = rng.normal(size=shape)
        knots, poles = cubic_interpolation(x, d, end=end)
        assert poles.shape == (n + 2,) + shape[1:]
        np.testing.assert_allclose(knots, np.r_[[x[0]] * 4, x[1:-1], [x[-1]] * 4])
        got = evaluate_poles(knots, 3, poles, x)[0]
        np.testing.assert_allclose(got, d, rtol=0, atol=1e-11 * max(1.0, np.abs(d).max()))


@pytest.mark.parametrize("n", [3, 4, 6, 20])
def test_natural_end_has_zero_second_derivative(n):
    """'natural' (thesis Annexe 2 case 1): C''(x_0) = C''(x_{n-1}) = 0."""
    rng = np.random.default_rng(n)
    x = random_params(rng, n)
    knots, poles = cubic_interpolation(x, rng.normal(size=(n, 3)), end="natural")
    d2 = evaluate_poles(knots, 3, poles, x[[0, -1]], 2)[2]
    scale = np.abs(evaluate_poles(knots, 3, poles, x, 2)[2]).max()
    np.testing.assert_allclose(d2, 0.0, atol=1e-10 * max(1.0, scale))


@pytest.mark.parametrize("n", [2, 3, 4, 5, 8, 30])
def test_derivative_end_reproduces_polynomials(n):
    """'derivative' ends make the interpolant exact for polynomials of degree min(3, n - 1)
    (the end slopes come from the cubic through the 4 end points): values and all
    derivatives match the polynomial everywhere, so lines are reproduced too."""
    rng = np.random.default_rng(40 + n)
    deg = min(3, n - 1)
    coefs = rng.normal(size=(deg + 1, 3))
    polys = [np.polynomial.Polynomial(coefs[:, k]) for k in range(3)]
    x = random_params(rng, n)
    values = np.stack([p(x) for p in polys], axis=1)
    knots, poles = cubic_interpolation(x, values, end="derivative")
    t = np.linspace(x[0], x[-1], 777)
    got = evaluate_poles(knots, 3, poles, t, 3)
    scale = max(1.0, np.abs(values).max())
    for k in range(4):
        want = np.stack([p.deriv(k)(t) for p in polys], axis=1)
        np.testing.assert_allclose(got[k], want, rtol=0, atol=1e-8 * scale * 10**k)


@pytest.mark.parametrize("end", ["natural", "derivative"])
def test_lines_are_reproduced_by_both_ends(end):
    """A straight line with uniform parameters is reproduced by either end condition
    (natural: a line has zero second derivative)."""
    x = np.linspace(0.0, 3.0, 7)
    values = np.c_[1 + 2 * x, -x, 0.5 * x]
    knots, poles = cubic_interpolation(x, values, end=end)
    t = np.linspace(0, 3, 101)
    np.testing.assert_allclose(evaluate_poles(knots, 3, poles, t)[0], np.c_[1 + 2 * t, -t, 0.5 * t], atol=1e-12)


@pytest.mark.parametrize("orders", [1, 2, 3])
def test_end_derivatives_are_exact_for_polynomials(orders):
    """Derivatives 1..orders at x_0 of the polynomial through the first 2 * orders + 2 points
    are exact for polynomials of degree 2 * orders + 1 (and of degree k - 1 for k points);
    reversing the data gives the derivatives at the last point."""
    rng = np.random.default_rng(9 + orders)
    for k in [2, 3, 2 * orders + 2, 2 * orders + 5]:
        deg = min(2 * orders + 1, k - 1)
        polys = [np.polynomial.Polynomial(rng.normal(size=deg + 1)) for _ in range(2)]
        x = np.sort(rng.uniform(0, 2, k)) + np.arange(k) * 0.1
        y = np.stack([q(x) for q in polys], axis=1)
        got = end_derivatives(x, y, orders)
        assert got.shape == (orders, 2)
        want = np.array([[q.deriv(r)(x[0]) for q in polys] for r in range(1, orders + 1)])
        np.testing.assert_allclose(got, want, rtol=1e-8, atol=1e-8 * (1 + np.abs(want).max()))
        back = end_derivatives(x[::-1], y[::-1], orders)
        want = np.array([[q.deriv(r)(x[-1]) for q in polys] for r in range(1, orders + 1)])
        np.testing.assert_allclose(back, want, rtol=1e-8, atol=1e-8 * (1 + np.abs(want).max()))


@pytest.mark.parametrize("n", [4, 5, 6, 9, 17, 50])
def test_periodic_interpolation_hits_points_and_is_c2_across_the_seam(n):
    """Periodic interpolation (thesis Annexe 2 case 2, non-uniform parameters) passes through
    every point, its value and first two derivatives agree at both ends of the domain, the
    knot vector is periodic and the last 3 poles repeat the first 3 (unwrapped storage)."""
    rng = np.random.default_rng(200 + n)
    x = random_params(rng, n + 1)
    d = rng.normal(size=(n, 3))
    knots, poles = cubic_interpolation(x, d, periodic=True)
    assert len(poles) == n + 3 and len(knots) == n + 7
    period = x[-1] - x[0]
    curve = Nurbs(3, knots, poles, periodic=True)
    a, b = curve.domain
    assert (a, b) == pytest.approx((x[0], x[-1]), abs=1e-12)
    np.testing.assert_allclose(curve(x[:-1]), d, atol=1e-11)
    np.testing.assert_allclose(curve(x[-1])[0], d[0], atol=1e-11)
    ends = curve.evaluate(np.array([a, b]), 2)
    for k in range(3):
        scale = max(1.0, np.abs(ends[k]).max())
        np.testing.assert_allclose(ends[k][0], ends[k][1], rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(knots[n:] - knots[:-n], period, atol=1e-12)
    np.testing.assert_allclose(poles[-3:], poles[:3], atol=0)


def test_periodic_interpolation_of_a_constant_is_constant():
    """The periodic operator reproduces constants (rows of a partition of unity)."""
    x = np.array([0.0, 0.3, 1.1, 1.5, 2.6, 3.0])
    knots, poles = cubic_interpolation(x, np.tile([1.0, -2.0, 3.0], (5, 1)), periodic=True)
    np.testing.assert_allclose(evaluate_poles(knots, 3, poles, np.linspace(0, 3, 50))[0], [[1.0, -2.0, 3.0]] * 50, atol=1e-13)


def test_periodic_interpolation_of_a_circle_converges():
    """Periodic interpolation of (cos, sin) on a uniform grid of 2 pi: error falls like h^4."""
    errs = []
    for n in [16, 32, 64]:
        x = np.linspace(0, 2 * np.pi, n + 1)
        knots, poles = cubic_interpolation(x, np.c_[np.cos(x[:-1]), np.sin(x[:-1])], periodic=True)
        t = np.linspace(0, 2 * np.pi, 5001)
        errs.append(np.abs(evaluate_poles(knots, 3, poles, t)[0] - np.c_[np.cos(t), np.sin(t)]).max())
    ratios = np.array(errs[:-1]) / np.array(errs[1:])
    assert np.all((ratios > 14) & (ratios < 18)), ratios


def test_cubic_interpolation_rejects_bad_input():
    """Too few points, mismatched lengths, non-increasing parameters, unknown end condition."""
    with pytest.raises(ValueError, match="at least 2 points"):
        cubic_interpolation([0.0], [[1.0, 2.0]])
    with pytest.raises(ValueError, match="one value per parameter"):
        cubic_interpolation([0.0, 1.0, 2.0], [[1.0], [2.0]])
    with pytest.raises(ValueError, match="increase strictly"):
        cubic_interpolation([0.0, 1.0, 1.0, 2.0], np.zeros((4, 3)))
    with pytest.raises(ValueError, match="unknown end condition 'clamped'"):
        cubic_interpolation([0.0, 1.0, 2.0, 3.0], np.zeros((4, 3)), end="clamped")
    with pytest.raises(ValueError, match="n values and n \\+ 1 parameters"):
        cubic_interpolation(np.arange(5.0), np.zeros((5, 3)), periodic=True)
    with pytest.raises(ValueError, match="needs at least 4 points"):
        cubic_interpolation(np.arange(4.0), np.zeros((3, 3)), periodic=True)
    with pytest.raises(ValueError, match="increase strictly"):
        cubic_interpolation([0.0, 1.0, 3.0, 2.0, 4.0, 5.0], np.zeros((5, 3)), periodic=True)


@pytest.mark.parametrize("end", ["natural", "derivative"])
@pytest.mark.parametrize("count", [2, 5])
def test_value_count_must_match_parameter_count(end, count):
    """Three parameters with 2 or 5 values: a ValueError saying one value per parameter is
    needed, for either end condition (not an IndexError or a broadcasting error)."""
    with pytest.raises(ValueError, match="one value per parameter"):
        cubic_interpolation([0.0, 1.0, 2.0], np.arange(float(count))[:, None], end=end)


def test_unknown_end_condition_is_rejected_for_two_points():
    """An unknown end condition is an error whatever the number of points (a misspelt
    option must not be accepted silently just because 2 points make any end a line)."""
    with pytest.raises(ValueError, match="unknown end condition"):
        cubic_interpolation([0.0, 1.0], [[0.0, 0.0], [1.0, 1.0]], end="clamped")


# --------------------------------------------------------------------------- convergence


@pytest.mark.parametrize("fn", [np.sin, np.cos], ids=["sin", "cos"])
def test_derivative_end_converges_fourth_order(fn):
    """Interpolating sin (and cos) on [0, pi] with 'derivative' ends: each halving of h cuts
    the max error by at least ~16 (fourth order up to the ends) and asymptotically by 16."""
    errs = []
    t = np.linspace(0.0, np.pi, 20001)
    for n in [11, 21, 41, 81, 161]:
        x = np.linspace(0.0, np.pi, n)
        knots, poles = cubic_interpolation(x, fn(x), end="derivative")
        errs.append(np.abs(evaluate_poles(knots, 3, poles, t)[0] - fn(t)).max())
    ratios = np.array(errs[:-1]) / np.array(errs[1:])
    assert np.all(ratios > 14.0), ratios
    assert 14.0 < ratios[-1] < 18.0, ratios


def test_natural_end_is_only_second_order_when_curvature_is_not_zero():
    """The thesis' natural ends force C'' = 0: for cos on [0, pi] (cos'' != 0 at the ends)
    the error only falls ~4x per halving, which is why 'derivative' is the default."""
    errs = []
    t = np.linspace(0.0, np.pi, 20001)
    for n in [21, 41, 81]:
        x = np.linspace(0.0, np.pi, n)
        knots, poles = cubic_interpolation(x, np.cos(x), end="natural")
        errs.append(np.abs(evaluate_poles(knots, 3, poles, t)[0] - np.cos(t)).max())
    ratios = np.array(errs[:-1]) / np.array(errs[1:])
    assert np.all((ratios > 3.5) & (ratios < 4.5)), ratios


# --------------------------------------------------------------------------- thesis Annexe 2


@pytest.mark.parametrize("n", [2, 3, 4, 5, 8, 13, 30])
def test_interpolate_uniform_open_equals_thesis_construction(n):
    """interpolate_uniform(points) equals the thesis' open construction: solve
    P_i = (V_{i-1} + 4 V_i + V_{i+1}) / 6 with V_0 = 2 V_1 - V_2, V_{n+1} = 2 V_n - V_{n-1},
    then the UNCLAMPED uniform cubic B-spline on knots -3..n+2 (point i at parameter i)."""
    rng = np.random.default_rng(300 + n)
    pts = rng.normal(size=(n, 3)) * 10
    v = thesis_open_poles(pts)
    reference = Nurbs(3, np.arange(n + 6, dtype=float) - 3.0, v)
    assert reference.domain == (0.0, n - 1.0)
    np.testing.assert_allclose(reference(np.arange(n, dtype=float)), pts, atol=1e-12)  # sanity of the reference
    curve = interpolate_uniform(pts)
    assert curve.domain == pytest.approx((0.0, n - 1.0))
    t = np.linspace(0.0, n - 1.0, 50 * n + 1)
    np.testing.assert_allclose(curve(t), reference(t), rtol=0, atol=1e-11)
    # also the first two derivatives: same curve, same parametrisation
    np.testing.assert_allclose(curve.evaluate(t, 2)[1:], reference.evaluate(t, 2)[1:], rtol=0, atol=1e-10)


@pytest.mark.parametrize("n", [4, 5, 6, 10, 31])
@pytest.mark.parametrize("repeat_first", [False, True], ids=["distinct", "closing-point-repeated"])
def test_interpolate_uniform_closed_equals_thesis_construction(n, repeat_first):
    """interpolate_uniform(points, closed=True) equals the thesis' closed construction: solve
    the cyclic system M_F V = P and evaluate the unclamped periodic uniform B-spline with poles
    (V_{n-1}, V_0, ..., V_{n-1}, V_0, V_1) on knots -3..n+3; a repeated closing point is dropped."""
    rng = np.random.default_rng(400 + n)
    pts = rng.normal(size=(n, 2))
    v = thesis_closed_poles(pts)
    unwrapped = np.concatenate([v[-1:], v, v[:2]])
    reference = Nurbs(3, np.arange(n + 7, dtype=float) - 3.0, unwrapped)
    assert reference.domain == (0.0, float(n))
    given = np.concatenate([pts, pts[:1]]) if repeat_first else pts
    curve = interpolate_uniform(given, closed=True)
    assert curve.periodic
    assert curve.domain == pytest.approx((0.0, float(n)))
    t = np.linspace(0.0, float(n), 40 * n + 1)
    np.testing.assert_allclose(curve(t), reference(t), rtol=0, atol=1e-12)
    np.testing.assert_allclose(curve(np.arange(n + 1.0)), np.concatenate([pts, pts[:1]]), atol=1e-12)


# --------------------------------------------------------------------------- odd-degree interpolation


def unit_params(rng, n, length=3.0):
    """Strictly increasing parameters on [0, length] with spacing ratios up to ~30."""
    steps = rng.uniform(0.05, 1.5, n - 1)
    return np.concatenate([[0.0], np.cumsum(steps) / steps.sum() * length])


@pytest.mark.parametrize("degree", [1, 3, 5, 7])
@pytest.mark.parametrize("n", [2, 3, 4, 6, 9, 20, 50])
def test_spline_interpolation_hits_points_and_reproduces_polynomials(degree, n):
    """Odd-degree interpolation (thesis Annexe 2 generalised): passes through every point and
    reproduces polynomials of degree min(degree, n - 1) exactly, values and derivatives (the
    end derivatives come from the polynomial through the end points)."""
    rng = np.random.default_rng(1000 * degree + n)
    x = unit_params(rng, n)
    d = rng.normal(size=(n, 2, 3))
    knots, poles = spline_interpolation(x, d, degree)
    assert poles.shape == (n + degree - 1, 2, 3)
    np.testing.assert_allclose(evaluate_poles(knots, degree, poles, x)[0], d, rtol=0, atol=1e-10)
    deg = min(degree, n - 1)
    polys = [np.polynomial.Polynomial(rng.normal(size=deg + 1)) for _ in range(3)]
    values = np.stack([q(x) for q in polys], axis=1)
    knots, poles = spline_interpolation(x, values, degree)
    t = np.linspace(0.0, 3.0, 601)
    got = evaluate_poles(knots, degree, poles, t, 2)
    scale = max(1.0, np.abs(values).max())
    for k in range(3):
        want = np.stack([q.deriv(k)(t) for q in polys], axis=1)
        np.testing.assert_allclose(got[k], want, rtol=0, atol=1e-8 * scale * 10**k)


@pytest.mark.parametrize("degree", [1, 3, 5, 7])
@pytest.mark.parametrize("extra", [0, 1, 5, 30])
def test_periodic_spline_interpolation_is_smooth_across_the_seam(degree, extra):
    """Periodic interpolation of odd degree p: hits its points and is C^(p-1) at the seam
    (derivatives 0..p-1 equal at both domain ends); the last p poles repeat the first p."""
    n = degree + 1 + extra
    rng = np.random.default_rng(77 * degree + extra)
    x = unit_params(rng, n + 1)
    d = rng.normal(size=(n, 3))
    knots, poles = spline_interpolation(x, d, degree, periodic=True)
    assert len(poles) == n + degree
    np.testing.assert_allclose(evaluate_poles(knots, degree, poles, x[:-1])[0], d, atol=1e-10)
    np.testing.assert_allclose(poles[-degree:], poles[:degree], atol=0)
    ends = evaluate_poles(knots, degree, poles, x[[0, -1]], degree - 1)
    for k in range(degree):
        scale = max(1.0, np.abs(ends[k]).max())
        np.testing.assert_allclose(ends[k][0], ends[k][1], rtol=0, atol=1e-9 * scale)


@pytest.mark.parametrize("degree", [3, 5])
def test_spline_interpolation_converges_at_order_degree_plus_one(degree):
    """Interpolating sin on [0, pi]: halving h divides the max error by ~2^(degree + 1)."""
    t = np.linspace(0.0, np.pi, 20001)
    errs = []
    sizes = [21, 41, 81] if degree == 5 else [41, 81, 161]
    for n in sizes:
        x = np.linspace(0.0, np.pi, n)
        knots, poles = spline_interpolation(x, np.sin(x), degree)
        errs.append(np.abs(evaluate_poles(knots, degree, poles, t)[0] - np.sin(t)).max())
    order = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(order > degree + 1 - 0.3), order


def test_spline_interpolation_rejects_bad_input():
    """Even degree, non-increasing parameters, too few periodic points."""
    with pytest.raises(ValueError, match="degree must be odd, got 4"):
        spline_interpolation([0.0, 1.0, 2.0], np.zeros((3, 2)), 4)
    with pytest.raises(ValueError, match="increase strictly"):
        spline_interpolation([0.0, 2.0, 1.0], np.zeros((3, 2)), 5)
    with pytest.raises(ValueError, match="degree 5 needs at least 6 points"):
        spline_interpolation(np.arange(6.0), np.zeros((5, 2)), 5, periodic=True)


# --------------------------------------------------------------------------- PolyCurve


@pytest.mark.parametrize("rational", [False, True], ids=["polynomial", "rational"])
@pytest.mark.parametrize("degree", [1, 2, 3, 5, 7])
def test_polycurve_equals_nurbs_evaluation(rational, degree):
    """The per-span Horner form evaluates the same points and derivatives as Cox-de Boor,
    over the whole domain including the knots and the ends."""
    rng = np.random.default_rng(31 * degree + rational)
    curve = random_curve(rng, degree, degree + 7, rational=rational)
    fast = PolyCurve(curve)
    assert fast.domain == curve.domain
    u = np.concatenate([np.linspace(*curve.domain, 401), np.unique(curve.knots)])
    want = curve.evaluate(u, 3)
    got = fast.evaluate(u, 3)
    for k in range(4):
        scale = max(1.0, np.abs(want[k]).max())
        np.testing.assert_allclose(got[k], want[k], rtol=0, atol=1e-10 * scale)


@pytest.mark.parametrize("spans", [1, 3, 60], ids=["one-span", "few-spans", "many-spans"])
@pytest.mark.parametrize("count", [1, 5, 24, 25, 200, 5000], ids=lambda m: "%d-points" % m)
@pytest.mark.parametrize("rational", [False, True], ids=["polynomial", "rational"])
def test_polycurve_every_evaluation_path(spans, count, rational):
    """PolyCurve sums its span polynomials three ways (a few points at once; one matrix
    product per span, cut into blocks; Horner's rule when the points spread over many spans):
    each gives Cox-de Boor's values and derivatives, for points in any order, from either
    side of the knots, and ``derivative`` gives the same as ``evaluate``."""
    rng = np.random.default_rng(7 * spans + count + rational)
    degree = 12 if spans == 1 else 5
    # knots a jittered uniform grid (random ones can make a span of 1e-5, whose third
    # derivative, ~1e7, neither evaluation gets to 1e-9)
    inner = (np.arange(1, spans) + rng.uniform(-0.3, 0.3, spans - 1)) / spans
    knots = np.concatenate([[0.0] * (degree + 1), inner, [1.0] * (degree + 1)])
    n_poles = degree + spans
    curve = Nurbs(degree, knots, rng.normal(size=(n_poles, 3)), rng.uniform(0.3, 3.0, n_poles) if rational else None)
    fast = PolyCurve(curve)
    lo, hi = curve.domain
    knots = np.unique(curve.knots)
    u = rng.uniform(lo, hi, count)  # unsorted
    u[: min(count, len(knots))] = knots[: min(count, len(knots))]
    for left in (False, True):
        got = fast.evaluate(u, 3, left=left)
        want = curve.evaluate(u, 3)
        if left:  # at an interior knot, the limit from the left: the end of the piece before it
            for i in np.flatnonzero(np.isin(u, knots) & (u > lo) & (u < hi)):
                want[:, i] = curve.split(float(u[i]))[0].evaluate(np.array([u[i]]), 3)[:, 0]
        for k in range(4):
            scale = max(1.0, np.abs(want[k]).max())
            np.testing.assert_allclose(got[k], want[k], rtol=0, atol=1e-9 * scale)
    mixed = rng.random(count) < 0.5  # one side per point: each point as evaluated on its side alone
    got = fast.evaluate(u, 3, left=mixed)
    want = np.where(mixed[None, :, None], fast.evaluate(u, 3, left=True), fast.evaluate(u, 3, left=False))
    for k in range(4):
        np.testing.assert_allclose(got[k], want[k], rtol=0, atol=1e-12 * max(1.0, np.abs(want[k]).max()))
    for order in (1, 2):
        np.testing.assert_allclose(fast.derivative(u, order), fast.evaluate(u, order)[order], rtol=0,
                                   atol=1e-12 * max(1.0, np.abs(fast.evaluate(u, order)[order]).max()))


def test_polycurve_of_the_rational_circle():
    """Horner evaluation keeps the 9-pole rational circle exact."""
    fast = PolyCurve(full_circle_9(2.0))
    p = fast(np.linspace(0, 2 * np.pi, 1001))
    np.testing.assert_allclose(np.linalg.norm(p, axis=1), 2.0, rtol=1e-14)


@pytest.mark.parametrize("degree", [1, 3, 5, 7])
def test_batched_interpolations_equal_one_at_a_time(degree):
    """spline_interpolations (every face of a refinement round at once) gives each data set the
    knots and poles spline_interpolation gives it alone, down to 2 points per set; and the
    sampler's midpoint evaluation of them equals evaluate_poles."""
    from GenCone.core.bspline import evaluate_poles, spline_interpolation, spline_interpolations
    from GenCone.core.sampling import _at_midpoints

    rng = np.random.default_rng(degree)
    sizes = [2, 3, 6, 9, 31]
    params = [np.cumsum(rng.uniform(0.1, 1.0, m)) + 10.0 * i for i, m in enumerate(sizes)]
    values = [rng.normal(size=(m, 4, 3)) for m in sizes]
    fits = spline_interpolations(params, values, degree)
    for (knots, poles), x, v, mid in zip(fits, params, values, _at_midpoints(fits, degree)):
        k0, p0 = spline_interpolation(x, v, degree)
        assert np.array_equal(knots, k0)
        np.testing.assert_allclose(poles, p0, rtol=0, atol=1e-10 * np.abs(p0).max())
        np.testing.assert_allclose(evaluate_poles(knots, degree, poles, x)[0], v, atol=1e-9)  # hits its points
        np.testing.assert_allclose(mid, evaluate_poles(knots, degree, poles, 0.5 * (x[1:] + x[:-1]))[0], atol=1e-12)


@pytest.mark.parametrize("degree", [3, 5, 7])
def test_batched_interpolations_of_equally_spaced_sites_equal_one_at_a_time(degree):
    """Equally spaced sites (every first round of sampling) take cached systems and end
    weights (from 4 up to 96 sites): mixed with unequally spaced sets, with and without given
    end slopes, every set gets the knots and poles spline_interpolation gives it alone, and
    the interpolants hit their points."""
    from GenCone.core.bspline import _UNIFORM_MAX, evaluate_poles, spline_interpolation, spline_interpolations
    from GenCone.core.sampling import _at_midpoints

    rng = np.random.default_rng(100 + degree)
    sizes = [2, 3, 4, 5, 6, 9, 31, 35, 35, _UNIFORM_MAX, _UNIFORM_MAX + 1]
    params, values, slopes = [], [], []
    for i, m in enumerate(sizes):
        a, b = 10.0 * i + rng.uniform(0, 1), 10.0 * i + rng.uniform(2, 9)
        x = np.linspace(a, b, m)
        if i % 4 == 3:  # some sets unequally spaced
            x = np.sort(np.concatenate([[a, b], rng.uniform(a, b, m - 2)]))
        params.append(x)
        values.append(rng.normal(size=(m, 3, 2)))
        slopes.append(None if i % 3 else (rng.normal(size=(3, 2)), None if i % 2 else rng.normal(size=(3, 2))))
    for given in (None, slopes):
        fits = spline_interpolations(params, values, degree, given)
        mids = _at_midpoints(fits, degree)  # cached bases at the midpoints of equally spaced sites
        for i, ((knots, poles), x, v, mid) in enumerate(zip(fits, params, values, mids)):
            k0, p0 = spline_interpolation(x, v, degree, slopes=None if given is None else given[i])
            assert np.array_equal(knots, k0)
            np.testing.assert_allclose(poles, p0, rtol=0, atol=1e-9 * max(1.0, np.abs(p0).max()))
            np.testing.assert_allclose(evaluate_poles(knots, degree, poles, x)[0], v, atol=1e-9)
            np.testing.assert_allclose(mid, evaluate_poles(knots, degree, poles, 0.5 * (x[1:] + x[:-1]))[0],
                                       atol=1e-11 * max(1.0, np.abs(p0).max()))
            alone = spline_interpolations([x], [v], degree, None if given is None else [given[i]])[0][1]
            np.testing.assert_allclose(alone, p0, rtol=0, atol=1e-9 * max(1.0, np.abs(p0).max()))  # a set alone
