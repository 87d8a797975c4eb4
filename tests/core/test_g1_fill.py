"""The exactly G1 hole fill (GenCone.core.g1.fill), judged on holes cut from surfaces with closed
forms: graphs z = h(x, y) of polynomials, whose normal (-h_x, -h_y, 1) is known everywhere. The
boundary of a hole is a polygon of the (x, y) plane lifted onto the graph, and the neighbours'
cross derivatives the graph's derivatives along outward directions, so the neighbours agree on
their curvature at every corner (one surface). The fill's normals are evaluated here with this
file's own Bernstein code, not the toolkit's.

Why lambda(M_k) = (lambda_a(V_k) + lambda_b(V_(k+1))) / (2 - g0) (the module's claim): on edge
E_k, t in [0, 1], M at t = 1/2, quad k's outer edge runs v: M -> V_k (t = (1 - v) / 2) and quad
k+1's u: M -> V_(k+1) (t = (1 + u) / 2). Their cross fields are lambda_a D + mu_a (-E'/2) and
lambda_b D + mu_b (E'/2), with mu = 0 and one lambda_M at M. Differentiating spoke k's identity
Q_k,v(w, 0) + Q_(k+1),u(0, w) = g(w) S'(w) at w = 1 (g(1) = 0, g' = -g0, S'(1) = lambda_M D):
lambda_a'(0) D - lambda_M D'/2 - mu_a'(0) E'/2 + lambda_b'(0) D + lambda_M D'/2 + mu_b'(0) E'/2
= -g0 lambda_M D, so mu_a'(0) = mu_b'(0) and, lambda being linear on each half (lambda' =
lambda(V) - lambda_M), lambda_a(V_k) + lambda_b(V_(k+1)) - 2 lambda_M = -g0 lambda_M.
"""

from math import comb

import numpy as np
import pytest

from GenCone.core.g1 import fill


def lifted_hole(h, grad, polygon, slide=0.0):
    """Boundary curves (cubic Bezier) and outward cross derivatives of the hole of the graph of
    h over ``polygon``; ``slide`` adds a tangential part varying along each edge."""
    curves, crosses = [], []
    centre = polygon.mean(axis=0)
    t = np.linspace(0, 1, 4)
    basis = np.array([[comb(3, i) * x ** i * (1 - x) ** (3 - i) for i in range(4)] for x in t])
    for k in range(len(polygon)):
        a, b = polygon[k], polygon[(k + 1) % len(polygon)]
        xy = a + t[:, None] * (b - a)
        normal = np.array([b[1] - a[1], a[0] - b[0]])
        if normal @ (0.5 * (a + b) - centre) < 0:
            normal = -normal
        dirs = normal[None] + slide * np.outer(t - 0.5, b - a)
        curves.append(np.linalg.solve(basis, np.c_[xy, h(xy)]))
        crosses.append(np.linalg.solve(basis, np.c_[dirs, (grad(xy) * dirs).sum(axis=1)]))
    return curves, crosses


def _bern(n, t):
    return np.array([comb(n, i) * t ** i * (1 - t) ** (n - i) for i in range(n + 1)])


def _dbern(n, t):
    return np.array([n * ((comb(n - 1, i - 1) * t ** (i - 1) * (1 - t) ** (n - i) if i > 0 else 0.0)
                          - (comb(n - 1, i) * t ** i * (1 - t) ** (n - 1 - i) if i < n else 0.0))
                     for i in range(n + 1)])


def point_normal(q, u, v):
    n = q.shape[0] - 1
    bu, bv, du, dv = _bern(n, u), _bern(n, v), _dbern(n, u), _dbern(n, v)
    p = np.einsum("i,j,ijd->d", bu, bv, q)
    nu = np.cross(np.einsum("i,j,ijd->d", du, bv, q), np.einsum("i,j,ijd->d", bu, dv, q))
    return p, nu / np.linalg.norm(nu)


def angle(a, b):
    return float(np.arctan2(np.linalg.norm(np.cross(a, b)), abs(a @ b)))


def graph(seed):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(2, 2))
    a = 0.3 * (a + a.T)
    c = rng.normal(size=2) * 0.3
    return (lambda xy: np.einsum("ki,ij,kj->k", xy, a, xy) + xy @ c,
            lambda xy: 2 * xy @ a + c)


def polygon(n, seed):
    rng = np.random.default_rng(100 + seed)
    ang = np.sort(np.linspace(0, 2 * np.pi, n, endpoint=False) + rng.uniform(-0.3, 0.3, n))
    return np.c_[np.cos(ang), np.sin(ang)] * rng.uniform(0.8, 1.3, n)[:, None]


def seam_angles(result, h, grad, samples=101):
    """(boundary, spokes): the largest angle between the fill's normals and the graph's along the
    hole's boundary, and between neighbouring quads' normals along the spokes."""
    t = np.linspace(0, 1, samples)
    boundary = spokes = 0.0
    n = len(result.quads)
    for k, q in enumerate(result.quads):
        for u, v in [(1.0, x) for x in t] + [(x, 1.0) for x in t]:
            p, normal = point_normal(q, u, v)
            g = grad(p[None, :2])[0]
            exact = np.array([-g[0], -g[1], 1.0])
            boundary = max(boundary, angle(normal, exact / np.linalg.norm(exact)))
        r = result.quads[(k + 1) % n]
        for x in t:
            pa, na = point_normal(q, x, 0.0)
            pb, nb = point_normal(r, 0.0, x)
            assert np.linalg.norm(pa - pb) < 1e-12
            if x > 0:  # (the centre's normal is the plane of the spokes' tangents: checked below)
                spokes = max(spokes, angle(na, nb))
    return boundary, spokes


@pytest.mark.parametrize("n", [3, 4, 5, 6])
@pytest.mark.parametrize("seed", range(4))
def test_a_hole_of_a_graph_is_filled_exactly_g1(n, seed):
    h, grad = graph(seed)
    curves, crosses = lifted_hole(h, grad, polygon(n, seed), slide=0.5)
    result = fill.fill_hole(curves, crosses)
    boundary, spokes = seam_angles(result, h, grad)
    print("n=%d seed %d: degree %d, residual %.2g, certificate %.2g, boundary %.2g rad, spokes %.2g rad" % (
        n, seed, result.degree, result.residual, max(result.seams), boundary, spokes))
    assert result.degree == fill.MIN_DEGREE  # cubic boundary data: lambda D and mu E' are quintic
    assert result.residual < 1e-12
    assert max(result.seams) < 1e-12
    assert boundary < 1e-10 and spokes < 1e-10
    # the centre: every quad's normal there is one
    normals = [point_normal(q, 1e-9, 1e-9)[1] for q in result.quads]
    assert max(angle(normals[0], m) for m in normals) < 1e-6
    # regular everywhere: no quad degenerates (|Q_u x Q_v| bounded away from 0 off the centre)
    for q in result.quads:
        for u in np.linspace(0.05, 1, 12):
            for v in np.linspace(0.05, 1, 12):
                nq = q.shape[0] - 1
                du = np.einsum("i,j,ijd->d", _dbern(nq, u), _bern(nq, v), q)
                dv = np.einsum("i,j,ijd->d", _bern(nq, u), _dbern(nq, v), q)
                assert np.linalg.norm(np.cross(du, dv)) > 1e-3 * np.linalg.norm(du) * np.linalg.norm(dv)


def test_a_planar_hole_gets_a_planar_fill():
    curves, crosses = lifted_hole(lambda xy: 0 * xy[:, 0] + 2.0, lambda xy: 0 * xy, polygon(3, 7), slide=0.7)
    result = fill.fill_hole(curves, crosses)
    assert max(float(np.max(np.abs(q[..., 2] - 2.0))) for q in result.quads) < 1e-12


def test_neighbours_that_disagree_on_the_curvature_at_a_corner_have_no_fill():
    """BRANCHING-NOTES trap 1: the twist at a corner seen from both edges has a normal part that
    only the neighbours' agreement on their curvature there cancels. A cross derivative bent out
    of the plane along its edge, by eps t (1 - t) (its value at the corners kept), breaks it."""
    h, grad = graph(1)
    curves, crosses = lifted_hole(h, grad, polygon(3, 1))
    assert fill.fill_hole(curves, crosses).residual < 1e-12
    bent = [c.copy() for c in crosses]
    # eps t (1 - t) in Bernstein form: (0, eps/3, eps/3, 0), along z
    bent[0][1:3, 2] += 0.05 / 3
    with pytest.raises(fill.FillError, match="no exact G1 fill"):
        fill.fill_hole(curves, bent)


def test_a_cusp_corner_is_refused():
    h, grad = graph(2)
    curves, crosses = lifted_hole(h, grad, polygon(3, 2))
    # the second edge leaves the corner back along the first: a cusp
    c = curves[1].copy()
    c[1] = c[0] + (curves[0][2] - curves[0][3])
    with pytest.raises(fill.FillError, match="cusp"):
        fill.fill_hole([curves[0], c, curves[2]], crosses)


def test_sides_that_do_not_meet_are_refused():
    h, grad = graph(3)
    curves, crosses = lifted_hole(h, grad, polygon(3, 3))
    curves[1] = curves[1] + np.array([0.0, 0.0, 1e-3])
    with pytest.raises(fill.FillError, match="do not meet"):
        fill.fill_hole(curves, crosses)


def test_the_solve_bound_tells_a_solution_from_a_compromise():
    """SOLVE_RTOL sits between the exact fills' residuals (1e-15..1e-14) and the smallest
    inconsistency a curvature mismatch of 1e-6 leaves: both a tenfold smaller and a hundredfold
    larger bound would misjudge one of the two."""
    h, grad = graph(1)
    curves, crosses = lifted_hole(h, grad, polygon(3, 1))
    exact = fill.fill_hole(curves, crosses).residual
    bent = [c.copy() for c in crosses]
    bent[0][1:3, 2] += 1e-6 / 3
    with pytest.raises(fill.FillError) as err:
        fill.fill_hole(curves, bent)
    compromise = float(str(err.value).split("residual ")[1].split(",")[0])
    assert exact < fill.SOLVE_RTOL / 1e3
    assert fill.SOLVE_RTOL < compromise < 100 * fill.SOLVE_RTOL
