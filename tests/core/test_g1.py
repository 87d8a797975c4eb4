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
