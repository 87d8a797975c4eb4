"""The G1 toolkit (GenCone.core.g1): Bernstein algebra, G1 conditions, chapter X's M_elev.

The references are other code: numpy.polynomial's power-basis arithmetic, GenCone's Cox-de Boor
evaluator and Boehm knot insertion (GenCone.core.bspline), finite differences and normals."""

from math import comb

import numpy as np
import pytest
from numpy.polynomial import Polynomial

from GenCone.core.bspline import Nurbs, evaluate_poles
from GenCone.core.g1 import bezier
from GenCone.core.g1.conditions import g1_bound, g1_matrices, g1_residual
from GenCone.core.g1.elevation import elevation_matrix, uniform_bspline_matrix

T = np.linspace(0.0, 1.0, 23)


def power_form(coefficients):
    """The polynomial sum_i c_i C(n, i) t^i (1 - t)^(n - i) expanded by numpy.polynomial (one
    per coordinate)."""
    c = np.atleast_2d(np.asarray(coefficients, float).T).T
    n = len(c) - 1
    t, s = Polynomial([0, 1]), Polynomial([1, -1])
    return [sum((comb(n, i) * c[i, k]) * t ** i * s ** (n - i) for i in range(n + 1)) for k in range(c.shape[1])]


def values(polys, t):
    return np.stack([p(t) for p in polys], axis=-1)


@pytest.mark.parametrize("n", [0, 1, 2, 3, 5, 7])
def test_bernstein_evaluation_derivative_elevation_against_the_power_form(n):
    rng = np.random.default_rng(n)
    c = rng.normal(size=(n + 1, 3))
    reference = power_form(c)
    np.testing.assert_allclose(bezier.evaluate(c, T), values(reference, T), atol=1e-12)
    if n > 0:
        np.testing.assert_allclose(bezier.evaluate(bezier.derivative(c), T), values([p.deriv() for p in reference], T),
                                   atol=1e-11)
    for r in (1, 2, 4):
        e = bezier.elevate(c, r)
        assert e.shape == (n + r + 1, 3)
        np.testing.assert_allclose(bezier.evaluate(e, T), values(reference, T), atol=1e-12)


@pytest.mark.parametrize("m, n", [(0, 3), (1, 2), (2, 5), (3, 3)])
def test_bernstein_products_against_the_power_form(m, n):
    rng = np.random.default_rng(10 * m + n)
    a, b = rng.normal(size=m + 1), rng.normal(size=(n + 1, 3))
    ab = bezier.product(a, b)
    assert ab.shape == (m + n + 1, 3)
    (pa,) = power_form(a)
    np.testing.assert_allclose(bezier.evaluate(ab, T), values([pa * p for p in power_form(b)], T), atol=1e-11)


def test_patch_derivatives_against_finite_differences():
    rng = np.random.default_rng(3)
    poles = rng.normal(size=(4, 6, 3))  # degree (3, 5)
    u, v, h = np.array([0.3, 0.0, 1.0, 0.71]), np.array([0.6, 0.2, 0.9, 0.0]), 1e-6
    f = lambda du, dv: bezier.patch_evaluate(poles, np.clip(u + du, 0, 1), np.clip(v + dv, 0, 1))
    inner = (u > h) & (u < 1 - h) & (v > h) & (v < 1 - h)
    su = bezier.patch_evaluate(poles, u, v, du=1)
    sv = bezier.patch_evaluate(poles, u, v, dv=1)
    suv = bezier.patch_evaluate(poles, u, v, du=1, dv=1)
    np.testing.assert_allclose(su[inner], ((f(h, 0) - f(-h, 0)) / (2 * h))[inner], atol=1e-6)
    np.testing.assert_allclose(sv[inner], ((f(0, h) - f(0, -h)) / (2 * h))[inner], atol=1e-6)
    fd = (f(h, h) - f(h, -h) - f(-h, h) + f(-h, -h)) / (4 * h * h)
    np.testing.assert_allclose(suv[inner], fd[inner], atol=2e-3)
    # a boundary and its cross derivative
    curve, cross = bezier.boundary(poles, "v0")
    np.testing.assert_allclose(bezier.evaluate(curve, T), bezier.patch_evaluate(poles, T, 0 * T), atol=1e-13)
    np.testing.assert_allclose(bezier.evaluate(cross, T), bezier.patch_evaluate(poles, T, 0 * T, dv=1), atol=1e-12)
    curve, cross = bezier.boundary(poles, "u1")
    np.testing.assert_allclose(bezier.evaluate(curve, T), bezier.patch_evaluate(poles, 0 * T + 1, T), atol=1e-13)
    np.testing.assert_allclose(bezier.evaluate(cross, T), bezier.patch_evaluate(poles, 0 * T + 1, T, du=1), atol=1e-12)


def normal(poles, u, v):
    n = np.cross(bezier.patch_evaluate(poles, u, v, du=1), bezier.patch_evaluate(poles, u, v, dv=1))
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def g1_pair(lam, mu, seed=0):
    """Two patches sharing the boundary v = 0 of T and v = 1 of S: S random (bicubic), T's
    cross derivative built as lam(t) (-S_v) + mu(t) L'(t), with lam and mu polynomials (lam > 0):
    G1 by construction, C1 only when lam = 1, mu = 0."""
    rng = np.random.default_rng(seed)
    s = rng.normal(size=(4, 4, 3)) + np.array([[[i, j, 0.0] for j in range(4)] for i in range(4)])
    curve, s_v = bezier.boundary(s, "v1")  # S_v at v = 1 points out of S
    s_c = -s_v  # into S
    turned, slid = bezier.product(lam, s_v), bezier.product(mu, bezier.derivative(curve))
    q = max(len(turned), len(slid)) - 1
    t_c = bezier.to_degree(turned, q) + bezier.to_degree(slid, q)
    m = 3
    t = np.zeros((q + 1, m + 1, 3))
    t[:, 0] = bezier.to_degree(curve, q)
    t[:, 1] = t[:, 0] + t_c / m
    t[:, 2:] = t[:, 1:2] + rng.normal(size=(q + 1, m - 1, 3)) * 0.3 + np.array([0, 1.0, 0])
    return s, t, curve, s_c, t_c


@pytest.mark.parametrize("lam, mu", [([1.0], [0.0]), ([1.0, 2.0], [0.0, 0.5]), ([0.5, 2.0, 1.0], [0.3, -0.2])])
def test_patches_g1_by_their_connection_functions(lam, mu):
    """alpha S_c + beta T_c + gamma L' = 0 with alpha = lam, beta = 1, gamma = -mu: the residual's
    Bernstein coefficients vanish, and the normals (by finite differences of the patches'
    points, not the toolkit's derivatives) agree along the seam."""
    s, t, curve, s_c, t_c = g1_pair(lam, mu)
    assert g1_bound(lam, [1.0], -np.asarray(mu), s_c, t_c, curve) < 1e-14
    h = 1e-5
    ns = np.cross(bezier.patch_evaluate(s, T + h, 0 * T + 1) - bezier.patch_evaluate(s, T - h, 0 * T + 1),
                  bezier.patch_evaluate(s, T, 0 * T + 1) - bezier.patch_evaluate(s, T, 0 * T + 1 - h))
    nt = np.cross(bezier.patch_evaluate(t, T + h, 0 * T) - bezier.patch_evaluate(t, T - h, 0 * T),
                  bezier.patch_evaluate(t, T, 0 * T + h) - bezier.patch_evaluate(t, T, 0 * T))
    inner = (T > h) & (T < 1 - h)
    cos = np.sum(ns * nt, axis=1) / np.linalg.norm(ns, axis=1) / np.linalg.norm(nt, axis=1)
    assert np.all(cos[inner] > 1 - 1e-8)  # finite differences: ~1e-5 rad
    a, b = normal(s, T, 0 * T + 1), normal(t, T, 0 * T)
    angle = np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.sum(a * b, axis=1))  # (arccos: ~1e-8 at 1)
    assert angle.max() < 1e-12


def test_a_crease_has_a_residual_and_wrong_connection_functions_too():
    """The certificate is not blind: a cross derivative turned out of the tangent plane, or the
    right patches with other connection functions, leave coefficients well above rounding."""
    lam, mu = [1.0, 2.0], [0.0, 0.5]
    s, t, curve, s_c, t_c = g1_pair(lam, mu)
    bent = t_c + np.array([0.0, 0.0, 0.05]) * np.linalg.norm(t_c, axis=1, keepdims=True)
    assert g1_bound(lam, [1.0], -np.asarray(mu), s_c, bent, curve) > 1e-3
    assert g1_bound([1.0, 1.0], [1.0], -np.asarray(mu), s_c, t_c, curve) > 1e-2


def test_the_g1_matrices_are_the_residual_and_have_the_common_degree():
    rng = np.random.default_rng(5)
    alpha, beta, gamma = rng.normal(size=3), rng.normal(size=2), rng.normal(size=4)
    s_c, t_c, curve = rng.normal(size=(4, 3)), rng.normal(size=(5, 3)), rng.normal(size=(6, 3))
    a, b, g = g1_matrices(alpha, beta, gamma, 3, 4, 5)
    assert a.shape == (8, 4) and b.shape == (8, 5) and g.shape == (8, 6)  # degree max(2+3, 1+4, 3+4)
    got = bezier.evaluate(g1_residual(alpha, beta, gamma, s_c, t_c, curve), T)
    (pa,), (pb,), (pg,) = power_form(alpha), power_form(beta), power_form(gamma)
    want = (values([pa * p for p in power_form(s_c)], T) + values([pb * p for p in power_form(t_c)], T)
            + values([pg * p.deriv() for p in power_form(curve)], T))
    np.testing.assert_allclose(got, want, atol=1e-10)


# ------------------------------------------------------------------ chapter X: uniform B-splines

def segment(n, v, u):
    """The uniform B-spline segment of degree n with control points v at u in [0, 1], by
    GenCone's Cox-de Boor evaluator (integer knots 0 .. 2n + 1, the span [n, n + 1])."""
    knots = np.arange(2 * n + 2, dtype=float)
    return evaluate_poles(knots, n, v, n + np.asarray(u), nd=1)


def monomials(n, u):
    return np.asarray(u)[:, None] ** np.arange(n, -1, -1)


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
def test_the_uniform_bspline_matrix_is_cox_de_boor(n):
    rng = np.random.default_rng(n)
    v = rng.normal(size=(n + 1, 3))
    np.testing.assert_allclose(monomials(n, T) @ uniform_bspline_matrix(n) @ v, segment(n, v, T)[0], atol=1e-12)


@pytest.mark.parametrize("n", [2, 3, 4, 5])
def test_m_elev_writes_the_derivative_on_the_same_uniform_basis(n):
    """C'(u) = [U] M (M_elev V), and u C'(u), (1 - u) C'(u) by M_elev^u and M_elev^(1-u); the
    derivative by Cox-de Boor."""
    rng = np.random.default_rng(n)
    v = rng.normal(size=(n + 1, 3))
    m, basis = uniform_bspline_matrix(n), monomials(n, T)
    d = segment(n, v, T)[1]
    np.testing.assert_allclose(basis @ m @ (elevation_matrix(n) @ v), d, atol=1e-11)
    np.testing.assert_allclose(basis @ m @ (elevation_matrix(n, "u") @ v), T[:, None] * d, atol=1e-11)
    np.testing.assert_allclose(basis @ m @ (elevation_matrix(n, "1-u") @ v), (1 - T)[:, None] * d, atol=1e-11)
    np.testing.assert_allclose(elevation_matrix(n, "u") + elevation_matrix(n, "1-u"), elevation_matrix(n), atol=1e-13)


def bezier_of_segment(n, v):
    """The Bezier control points of the uniform segment [n, n + 1], by Boehm knot insertion
    (GenCone.core.bspline) until its ends have multiplicity n: no matrix of the toolkit."""
    knots = np.arange(2 * n + 2, dtype=float)
    curve = Nurbs(n, knots, v)
    curve = curve.insert_knot(float(n), n - 1).insert_knot(float(n + 1), n - 1)
    start = int(np.searchsorted(curve.knots, n, side="left"))
    return curve.poles[start - 1:start + n]


@pytest.mark.parametrize("n", [2, 3, 4, 5])
def test_m_elev_against_an_explicit_bezier_conversion(n):
    """To Bezier form by knot insertion, differentiate there and elevate back to degree n
    (multiplied by u or 1 - u for the variants), back to the uniform basis: M_elev V."""
    rng = np.random.default_rng(20 + n)
    v = rng.normal(size=(n + 1, 3))
    b = bezier_of_segment(n, v)
    np.testing.assert_allclose(bezier.evaluate(b, T), segment(n, v, T)[0], atol=1e-12)
    # the uniform segment's map V -> Bezier points, from the same conversion of unit vectors
    to_bezier = np.stack([bezier_of_segment(n, np.eye(n + 1)[:, [k]])[:, 0] for k in range(n + 1)], axis=1)
    for gamma, factor in (("1", None), ("u", [0.0, 1.0]), ("1-u", [1.0, 0.0])):
        d = bezier.derivative(b)
        d = bezier.elevate(d, 1) if factor is None else bezier.product(factor, d)
        np.testing.assert_allclose(np.linalg.solve(to_bezier, d), elevation_matrix(n, gamma) @ v, atol=1e-10)


# ------------------------------------------------------------------ chapter XI: the tGB patch

def cubic_triangle(net, u, v, w):
    """A cubic triangular Bezier patch by its definition: sum 3!/(i! j! k!) u^i v^j w^k P_ijk."""
    from math import factorial

    return sum((factorial(3) / (factorial(i) * factorial(j) * factorial(k)) * u ** i * v ** j * w ** k)[:, None] * p
               for (i, j, k), p in net.items())


def random_cubic_net(seed):
    rng = np.random.default_rng(seed)
    corner = {(3, 0, 0): [10.0, 0, 0], (0, 3, 0): [0, 10.0, 0], (0, 0, 3): [0, 0, 0.0]}
    net = {}
    for i in range(4):
        for j in range(4 - i):
            k = 3 - i - j
            base = (i * np.array(corner[(3, 0, 0)]) + j * np.array(corner[(0, 3, 0)])) / 3.0
            net[(i, j, k)] = base + rng.normal(size=3) * [1, 1, 3]
    return net


def gregory_of(net, versions=None):
    """The tGB whose edges are the cubic net's and whose interior pairs are the net's elevated
    interior points (or ``versions``)."""
    from GenCone.core.g1.gregory import GregoryTriangle

    def q(i, j, k):  # the quartic elevation's interior point
        return (i * net[(i - 1, j, k)] + j * net[(i, j - 1, k)] + k * net[(i, j, k - 1)]) / 4.0

    corners = [net[(3, 0, 0)], net[(0, 3, 0)], net[(0, 0, 3)]]
    edges = {"u": (net[(0, 1, 2)], net[(0, 2, 1)]), "v": (net[(2, 0, 1)], net[(1, 0, 2)]),
             "w": (net[(1, 2, 0)], net[(2, 1, 0)])}
    interior = versions or {"u": (q(1, 1, 2), q(1, 2, 1)), "v": (q(2, 1, 1), q(1, 1, 2)), "w": (q(1, 2, 1), q(2, 1, 1))}
    return GregoryTriangle(corners, edges, interior)


def barycentric_grid(n=12):
    pts = [(i / n, j / n) for i in range(n + 1) for j in range(n + 1 - i)]
    u, v = np.array(pts).T
    return u, v, 1 - u - v


def test_a_gregory_triangle_with_equal_versions_is_the_cubic_triangle():
    """Its interior pairs equal, the tGB is the quartic elevation of a cubic triangle: the same
    surface, evaluated by the cubic's own definition (partition of unity included)."""
    net = random_cubic_net(1)
    u, v, w = barycentric_grid()
    np.testing.assert_allclose(gregory_of(net).evaluate(u, v, w), cubic_triangle(net, u, v, w), atol=1e-12)


def gregory_with_split_versions(seed=2):
    net = random_cubic_net(seed)
    rng = np.random.default_rng(seed + 100)
    base = gregory_of(net)
    versions = {e: tuple(p + rng.normal(size=3) for p in base.interior[e]) for e in ("u", "v", "w")}
    return net, gregory_of(net, versions)


@pytest.mark.parametrize("edge", ["u", "v", "w"])
def test_gregory_edges_are_their_cubics_and_radial_derivatives_use_their_own_versions(edge):
    """Each edge is its cubic; the radial derivative (Bernstein coefficients 4 c_i (P^T_i - C_i))
    matches finite differences of the patch's points from the edge toward the opposite corner,
    with every interior pair split (the other edges' versions do not enter)."""
    _, g = gregory_with_split_versions()
    t = np.linspace(0.05, 0.95, 19)
    bary, direction = g.point_on_edge(edge, t)
    np.testing.assert_allclose(g.evaluate(*bary), bezier.evaluate(g.edge_cubic(edge), t), atol=1e-12)
    h = 1e-5
    f = [g.evaluate(*(bary + k * h * direction)) for k in range(3)]
    fd = (-3 * f[0] + 4 * f[1] - f[2]) / (2 * h)
    np.testing.assert_allclose(bezier.evaluate(g.radial_coefficients(edge), t), fd, atol=1e-5)
    # another edge's versions moved: this edge's derivative stays
    other = next(e for e in ("u", "v", "w") if e != edge)
    moved = type(g)(g.corners, g.edges, {**g.interior, other: tuple(p + 5.0 for p in g.interior[other])})
    f2 = [moved.evaluate(*(bary + k * h * direction)) for k in range(3)]
    np.testing.assert_allclose((-3 * f2[0] + 4 * f2[1] - f2[2]) / (2 * h), fd, atol=1e-5)


def test_a_bicubic_quad_joined_g1_to_a_gregory_triangle():
    """A quad built on the tGB's edge u = 0 with the opposite cross derivative (alpha = beta = 1,
    gamma = 0): the certificate is zero and the normals of the two (the tGB's by finite
    differences) agree along the edge."""
    _, g = gregory_with_split_versions(3)
    curve, d = g.edge_cubic("u"), g.radial_coefficients("u")
    quad = np.zeros((4, 4, 3))
    quad[:, 0] = curve
    quad[:, 1] = curve - d / 3.0  # its v derivative at v = 0 is -d: pointing away from the tGB
    quad[:, 2] = quad[:, 1] - d / 3.0
    quad[:, 3] = quad[:, 2] - d / 3.0 + [0, 0, 1.0]
    _, q_v = bezier.boundary(quad, "v0")
    assert g1_bound([1.0], [1.0], [0.0], d, q_v, curve) < 1e-15
    t = np.linspace(0.05, 0.95, 19)
    bary, direction = g.point_on_edge("u", t)
    h = 1e-6
    along = (g.evaluate(*(bary + h * np.array([[0], [1], [-1]]))) - g.evaluate(*(bary - h * np.array([[0], [1], [-1]])))) / (2 * h)
    inward = (-3 * g.evaluate(*bary) + 4 * g.evaluate(*(bary + h * direction)) - g.evaluate(*(bary + 2 * h * direction))) / (2 * h)
    n_tri = np.cross(along, inward)
    n_quad = np.cross(bezier.patch_evaluate(quad, t, 0 * t, du=1), bezier.patch_evaluate(quad, t, 0 * t, dv=1))
    angle = np.arctan2(np.linalg.norm(np.cross(n_tri, n_quad), axis=1), np.abs(np.sum(n_tri * n_quad, axis=1)))
    assert angle.max() < 1e-6  # finite differences in the tGB


# ------------------------------------------------------------------ chapter IX: N patches at a vertex

def plane_directions(n, seed):
    """n seam tangents in turn round a vertex, in a random plane of 3D, irregular angles, each
    sector between two seams from 0.3 rad to pi - 0.3 (a patch's corner angle is below pi)."""
    rng = np.random.default_rng(seed)

    def sectors(a):
        return np.diff(np.r_[a, a[0] + 2 * np.pi])

    angles = np.sort(rng.uniform(0, 2 * np.pi, n))
    while np.min(sectors(angles)) < 0.3 or np.max(sectors(angles)) > np.pi - 0.3:
        angles = np.sort(rng.uniform(0, 2 * np.pi, n))
    lengths = rng.uniform(0.5, 2.0, n)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return (lengths[:, None] * np.c_[np.cos(angles), np.sin(angles)]) @ q[:, :2].T


@pytest.mark.parametrize("n", [3, 4, 5, 6, 8])
def test_vertex_values_from_one_tangent_plane_meet_the_four_constraints(n):
    """From tangents in one plane: each seam's identity holds in 3D, M has rank N - 2, the four
    minors vanish and prod alpha = prod beta."""
    from GenCone.core.g1.vertex import vertex_matrix, vertex_minors, vertex_values

    d = plane_directions(n, n)
    alpha, beta, gamma = vertex_values(d)
    for i in range(n):
        np.testing.assert_allclose(alpha[i] * d[(i + 1) % n] + beta[i] * d[i - 1] + gamma[i] * d[i], 0, atol=1e-12)
    m = vertex_matrix(alpha, beta, gamma)
    np.testing.assert_allclose(m @ d, 0, atol=1e-12)
    s = np.linalg.svd(m, compute_uv=False)
    assert s[-2] < 1e-12 * s[0] and s[-3] > 1e-3 * s[0]  # rank exactly N - 2
    np.testing.assert_allclose(vertex_minors(alpha, beta, gamma), 0, atol=1e-10 * s[0] ** (n - 1))
    assert abs(np.prod(alpha) - np.prod(beta)) < 1e-12 * max(1.0, abs(np.prod(beta)))
    assert np.all(beta > 0)  # neighbours on opposite sides of each seam: alpha beta > 0


@pytest.mark.parametrize("n", [3, 4, 5, 6, 8])
def test_values_that_no_tangent_plane_gives_fail_the_constraints(n):
    """Perturbed values (one seam's beta moved 1 %) leave a minor and prod alpha - prod beta
    well above rounding: the constraints are not blind."""
    from GenCone.core.g1.vertex import vertex_minors, vertex_values

    alpha, beta, gamma = vertex_values(plane_directions(n, n))
    beta = beta.copy()
    beta[1] *= 1.01
    assert np.max(np.abs(vertex_minors(alpha, beta, gamma))) > 1e-6
    assert abs(np.prod(alpha) - np.prod(beta)) > 1e-4 * abs(np.prod(beta))


@pytest.mark.parametrize("n", [3, 4, 5, 6, 7, 8])
def test_equal_cross_derivatives_at_a_vertex_only_for_four_patches(n):
    """The thesis' special case: gamma_i = 0, alpha_i = beta_i = 1 (the cross derivatives equal
    and opposite) needs M of rank N - 2, so N a multiple of 4 (M's eigenvalues are 2 cos(2 pi k / N));
    beyond 4 its null vectors make D_(i+4) = D_i, two seams along one tangent: only N = 4."""
    from GenCone.core.g1.vertex import vertex_matrix

    m = vertex_matrix(np.ones(n), np.ones(n), np.zeros(n))
    rank = np.linalg.matrix_rank(m, tol=1e-10)
    assert (rank <= n - 2) == (n % 4 == 0)
    if rank <= n - 2:
        _, _, vt = np.linalg.svd(m)
        d = vt[-2:].T  # the seams' tangents (N, 2): the null space
        if n > 4:
            assert np.allclose(d[4], d[0])
        else:  # four seams, two straight lines through the vertex: D_3 = -D_1
            assert np.allclose(d[2], -d[0]) and np.allclose(d[3], -d[1])
