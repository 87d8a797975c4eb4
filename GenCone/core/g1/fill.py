"""An exactly G1 fill of an n-sided hole with n tensor-product Bezier quads round a central point
(thesis XI's "central point with a tangent plane"; the construction of ../shared/BRANCHING-NOTES.md,
route "low risk"), the triangular holes of a Y junction being n = 3.

The hole is bounded by n Bezier curves E_k (E_k runs from corner V_k to V_(k+1)), each with its
neighbour's derivative across it, D_k, pointing into the neighbour. Quad k covers corner V_k:

    Q_k(0, 0) = the centre,  Q_k(u, 0) = spoke k (centre to the middle M_k of E_k),
    Q_k(0, v) = spoke k-1,   Q_k(1, v) = E_k from M_k back to V_k,
    Q_k(u, 1) = E_(k-1) from M_(k-1) to V_k.

Every seam satisfies a G1 identity (:mod:`.conditions`) exactly, as a polynomial identity:

* along the boundary, Q_u(1, v) = lambda(v) D(v) + mu(v) E'(v) (and likewise on v = 1) with
  lambda > 0 linear and mu cubic: these fix the quad's two outer rows;
* along spoke k, Q_k,v(w, 0) + Q_(k+1),u(0, w) = g(w) S_k'(w), g(w) = 2 cos(2 pi / n) (1 - w):
  the spokes' tangents at the centre form an affine regular n-gon (one tangent plane), and at M_k
  g = 0 where the two quads' boundary tangents are opposite.

The connection functions are fixed first, so that the corners are compatible by construction:
at V_k, lambda and mu come from the two edges' tangents there, and mu' from the twist equation
(the twist seen from both edges must agree: two equations in the two mu' of the corner, whose
normal component is the condition that both neighbours have one second fundamental form there,
BRANCHING-NOTES trap 1, checked and reported); at M_k the twists of the two quads and of the
spoke agree when lambda(M_k) = (lambda_a(V_k) + lambda_b(V_(k+1))) / (2 - g(0)) (derived in
the tests' docstring). The rest is linear in the control points: the spokes' identities, the
spokes shared by neighbouring quads and the outer rows, solved with the free control points
minimising the thin-plate energy sum of |Q_uu|^2 + 2 |Q_uv|^2 + |Q_vv|^2 over the quads (a
null-space solve). The result is certified by the identities' Bernstein coefficients.

For odd n the twists at the centre follow from a cyclic system that is regular; for even n it is
singular (BRANCHING-NOTES trap 2) and the solve reports a residual instead of a fill.
"""

from dataclasses import dataclass, field
from typing import List

import numpy as np

from . import bezier, conditions

#: the least degree of the quads (the boundary data may need more)
MIN_DEGREE = 5
#: the largest relative residual of the linear system (the identities' coefficients over the
#: hole's size) that is a solution, not a least-squares compromise: far above rounding, far below
#: anything a normal could show
SOLVE_RTOL = 1e-10


class FillError(ValueError):
    """The hole cannot be filled: degenerate corners or boundary data that no G1 fill meets."""


@dataclass
class HoleFill:
    """The fill's quads ((N + 1, N + 1, 3) Bezier poles, quad k at corner k), its connection
    functions and the certificate: ``residual`` the largest relative coefficient of the linear
    system, ``seams`` the G1 bound of every seam (boundary seams first, then the spokes),
    ``corner_mismatch`` the normal part of the twist equations (0 when the neighbours agree on
    their curvature at the corners)."""

    quads: List[np.ndarray]
    degree: int
    residual: float
    seams: List[float]
    corner_mismatch: List[float]
    centre: np.ndarray
    lambdas: List[tuple] = field(default_factory=list)


def split(c):
    """The two halves of a Bezier curve at t = 1/2 (de Casteljau), each on [0, 1]."""
    c = np.asarray(c, dtype=float)
    left, right = [c[0]], [c[-1]]
    row = c
    while len(row) > 1:
        row = 0.5 * (row[:-1] + row[1:])
        left.append(row[0])
        right.append(row[-1])
    return np.array(left), np.array(right[::-1])


def _at(c, t, nd=0):
    c = np.asarray(c, dtype=float)
    for _ in range(nd):
        c = bezier.derivative(c)
    return bezier.evaluate(c, [t])[0]


def _decompose(vector, a, b):
    """(x, y, relative residual) with vector = x a + y b (least squares)."""
    m = np.stack([a, b], axis=1)
    xy, *_ = np.linalg.lstsq(m, vector, rcond=None)
    residual = np.linalg.norm(m @ xy - vector) / max(np.linalg.norm(vector), 1e-300)
    return float(xy[0]), float(xy[1]), float(residual)


def _cubic_hermite(v0, d0, v1, d1):
    return np.array([v0, v0 + d0 / 3.0, v1 - d1 / 3.0, v1])


def _thin_plate(n):
    """The thin-plate energy of a degree-(n, n) Bezier patch as a quadratic form in its
    ((n + 1)^2) control points (Gauss-Legendre, exact for these polynomials)."""
    x, w = np.polynomial.legendre.leggauss(n + 1)
    t, w = 0.5 * (x + 1.0), 0.5 * w
    b = bezier.bernstein(n, t)
    d1 = bezier.bernstein(n - 1, t) @ bezier.derivative_matrix(n)
    d2 = bezier.bernstein(n - 2, t) @ bezier.derivative_matrix(n - 1) @ bezier.derivative_matrix(n)
    ww = np.outer(w, w).ravel()

    def tensor(a, c):  # (points, poles) for basis a in u and c in v
        return np.einsum("pi,qj->pqij", a, c).reshape(len(t) ** 2, -1)

    uu, uv, vv = tensor(d2, b), tensor(d1, d1), tensor(b, d2)
    return (uu.T * ww) @ uu + 2.0 * (uv.T * ww) @ uv + (vv.T * ww) @ vv


def fill_hole(curves, crosses, sigma=0.0, degree=None):
    """The :class:`HoleFill` of the hole bounded by ``curves`` (n Bezier curves (d + 1, 3) in
    turn, E_k from V_k to V_(k+1)) with the neighbours' cross derivatives ``crosses`` (Bezier,
    D_k into the neighbour along E_k). ``sigma``: mu' at the edges' middles (0). Raises
    :class:`FillError` for a degenerate corner (its edges tangent, or a neighbour on the hole's
    side) or boundary data no fill of this kind meets."""
    n = len(curves)
    if n < 3 or len(crosses) != n:
        raise FillError("a hole has at least three sides, each with its cross derivative")
    curves = [np.asarray(c, dtype=float) for c in curves]
    crosses = [np.asarray(c, dtype=float) for c in crosses]
    for k in range(n):
        gap = np.linalg.norm(curves[k][-1] - curves[(k + 1) % n][0])
        size = max(np.ptp(np.concatenate(curves), axis=0).max(), 1e-300)
        if gap > 1e-9 * size:
            raise FillError("the hole's sides %d and %d do not meet (%.3g apart)" % (k, (k + 1) % n, gap))
    g0 = 2.0 * np.cos(2.0 * np.pi / n)
    halves = [split(c) for c in curves]
    dhalves = [split(d) for d in crosses]
    # quad k's outer edges: "a" along u = 1 (E_k's first half, reversed: M_k to V_k, param v),
    # "b" along v = 1 (E_(k-1)'s second half: M_(k-1) to V_k, param u); each with its cross field
    edge_a = [(halves[k][0][::-1], dhalves[k][0][::-1]) for k in range(n)]
    edge_b = [(halves[k - 1][1], dhalves[k - 1][1]) for k in range(n)]

    lam_a, lam_b, mu_a, mu_b = [], [], [], []
    for k in range(n):
        (ca, da), (cb, db) = edge_a[k], edge_b[k]
        ta, tb = _at(ca, 1.0, 1), _at(cb, 1.0, 1)  # the edges' tangents at V_k (arriving)
        # Q_u(1, 1) = tb = lambda_a D_a + mu_a ta;  Q_v(1, 1) = ta = lambda_b D_b + mu_b tb
        la, ma, ra = _decompose(tb, _at(da, 1.0), ta)
        lb, mb, rb = _decompose(ta, _at(db, 1.0), tb)
        sine = np.linalg.norm(np.cross(ta, tb)) / max(np.linalg.norm(ta) * np.linalg.norm(tb), 1e-300)
        if sine < 1e-6:
            raise FillError("corner %d of the hole is a cusp (its sides leave it tangent): it has no fill of quads"
                            % k)
        if max(ra, rb) > 1e-6:
            raise FillError("corner %d of the hole: its sides and the neighbours' derivatives are not in one tangent "
                            "plane (off by %.3g)" % (k, max(ra, rb)))
        if la <= 0 or lb <= 0:
            raise FillError("corner %d of the hole: a neighbour lies on the hole's side of its edge" % k)
        lam_a.append(la), lam_b.append(lb), mu_a.append(ma), mu_b.append(mb)
    lam_m = [(lam_a[k] + lam_b[(k + 1) % n]) / (2.0 - g0) for k in range(n)]

    mismatch, mu_a_poly, mu_b_poly, lam_a_poly, lam_b_poly = [], [], [], [], []
    for k in range(n):
        (ca, da), (cb, db) = edge_a[k], edge_b[k]
        la_poly = np.array([lam_m[k], lam_a[k]])
        lb_poly = np.array([lam_m[k - 1], lam_b[k]])
        dla, dlb = lam_a[k] - lam_m[k], lam_b[k] - lam_m[k - 1]
        # the twist Q_uv(1, 1) from both outer edges: x ta - y tb = rhs gives mu_a'(1) = x, mu_b'(1) = y
        ta, tb = _at(ca, 1.0, 1), _at(cb, 1.0, 1)
        rhs = (dlb * _at(db, 1.0) + lam_b[k] * _at(db, 1.0, 1) + mu_b[k] * _at(cb, 1.0, 2)) - \
              (dla * _at(da, 1.0) + lam_a[k] * _at(da, 1.0, 1) + mu_a[k] * _at(ca, 1.0, 2))
        x, y, r = _decompose(rhs, ta, -tb)
        scale = max(np.linalg.norm(lam_a[k] * _at(da, 1.0, 1)), np.linalg.norm(mu_a[k] * _at(ca, 1.0, 2)),
                    np.linalg.norm(lam_b[k] * _at(db, 1.0, 1)), np.linalg.norm(mu_b[k] * _at(cb, 1.0, 2)),
                    np.linalg.norm(rhs), 1e-300)
        mismatch.append(r * np.linalg.norm(rhs) / scale)
        lam_a_poly.append(la_poly), lam_b_poly.append(lb_poly)
        mu_a_poly.append(_cubic_hermite(0.0, sigma, mu_a[k], x))
        mu_b_poly.append(_cubic_hermite(0.0, sigma, mu_b[k], y))

    need = max(max(len(d) - 1 + 1, len(c) - 2 + 3) for c, d in zip(curves, crosses))
    deg = max(MIN_DEGREE, need) if degree is None else int(degree)
    if deg < need:
        raise FillError("the fill needs degree %d for this boundary" % need)
    m = deg + 1

    def outer(edge, lam, mu):
        c, d = edge
        row = bezier.to_degree(c, deg)
        f = bezier.product(lam, d)
        g = bezier.product(mu, bezier.derivative(c))
        cross = bezier.to_degree(f, deg) + bezier.to_degree(g, deg)
        return row, row - cross / deg

    # the linear system: unknowns all poles of all quads, index k m^2 + i m + j
    size = n * m * m

    def index(k, i, j):
        return (k % n) * m * m + i * m + j

    rows, rhs = [], []

    def fix(k, i, j, value):
        r = np.zeros(size)
        r[index(k, i, j)] = 1.0
        rows.append(r)
        rhs.append(value)

    overlap = [0.0] * n
    for k in range(n):
        row_a, next_a = outer(edge_a[k], lam_a_poly[k], mu_a_poly[k])  # poles (deg, j) and (deg - 1, j)
        row_b, next_b = outer(edge_b[k], lam_b_poly[k], mu_b_poly[k])  # poles (i, deg) and (i, deg - 1)
        fixed = {}
        for j in range(m):
            fixed[(deg, j)] = [row_a[j]]
            fixed[(deg - 1, j)] = [next_a[j]]
        for i in range(m):
            fixed.setdefault((i, deg), []).append(row_b[i])
            fixed.setdefault((i, deg - 1), []).append(next_b[i])
        for (i, j), values in fixed.items():
            if len(values) > 1:
                overlap[k] = max(overlap[k], float(np.linalg.norm(values[0] - values[1])))
            fix(k, i, j, values[0])
            for other in values[1:]:  # (the same pole from both outer edges: kept as two equations)
                fix(k, i, j, other)
    for k in range(n):  # spoke k shared: Q_k(w, 0) = Q_(k+1)(0, w)
        for i in range(m):
            r = np.zeros(size)
            r[index(k, i, 0)] += 1.0
            r[index(k + 1, 0, i)] -= 1.0
            rows.append(r)
            rhs.append(np.zeros(3))
    gamma = np.array([g0, 0.0])
    dm = bezier.derivative_matrix(deg)
    gm = bezier.product_matrix(gamma, deg - 1) @ dm  # (deg + 1, deg + 1): g S' from S's poles
    for k in range(n):
        block = np.zeros((m, size))
        for i in range(m):
            # Q_k,v(w, 0) = deg sum (P_k[i, 1] - P_k[i, 0]) B_i;  Q_(k+1),u(0, w) = deg sum (P[1, i] - P[0, i]) B_i
            block[i, index(k, i, 1)] += deg
            block[i, index(k, i, 0)] -= deg
            block[i, index(k + 1, 1, i)] += deg
            block[i, index(k + 1, 0, i)] -= deg
            for j in range(m):
                block[i, index(k, j, 0)] -= gm[i, j]
        rows.extend(block)
        rhs.extend([np.zeros(3)] * m)
    c = np.array(rows)
    d = np.array(rhs)
    energy = np.kron(np.eye(n), _thin_plate(deg))
    # The poles the outer rows fix are set first (the first of two equal values: the residual
    # below compares both), the rest solved on the free poles alone: the spokes' identities and
    # the shared spokes, a system a third of the whole's size (numpy's SVD and least squares on
    # the whole cost 30-40 ms a hole with threads competing for two cores; this a few ms)
    unit = (np.count_nonzero(c, axis=1) == 1) & (np.max(c, axis=1) == 1.0)
    x = np.zeros((size, 3))
    known = np.zeros(size, dtype=bool)
    for r in np.flatnonzero(unit)[::-1]:  # (backwards: the first equation of a pole wins)
        i = int(np.argmax(c[r]))
        x[i], known[i] = d[r], True
    free = ~known
    rest = c[~unit]
    cf = rest[:, free]
    df = d[~unit] - rest[:, known] @ x[known]
    u, sv, vt = np.linalg.svd(cf, full_matrices=True)
    rank = int(np.sum(sv > sv[0] * 1e-12)) if len(sv) else 0
    x0 = vt[:rank].T @ ((u[:, :rank].T @ df) / sv[:rank, None])
    z = vt[rank:].T
    if z.shape[1]:
        ef = energy[np.ix_(free, free)]
        hz = z.T @ ef @ z
        g = ef @ x0 + energy[np.ix_(free, known)] @ x[known]
        y = np.linalg.solve(hz + 1e-14 * np.trace(hz) / len(hz) * np.eye(len(hz)), -z.T @ g)
        x0 = x0 + z @ y
    x[free] = x0
    rank += int(np.sum(known))
    extent = max(float(np.max(np.ptp(np.concatenate(curves), axis=0))), 1e-300)
    residual = float(np.max(np.abs(c @ x - d))) / extent
    quads = [x[k * m * m:(k + 1) * m * m].reshape(m, m, 3) for k in range(n)]
    if residual > SOLVE_RTOL:
        corner = int(np.argmax(overlap))
        raise FillError("the hole has no exact G1 fill of degree %d with these connection functions (relative "
                        "residual %.3g, rank %d of %d): at corner %d the neighbours' curvatures differ by %.3g "
                        "(relative), which no fill of one patch at a corner meets"
                        % (deg, residual, rank, len(c), corner, max(mismatch)))
    seams = []
    for k in range(n):
        q = quads[k]
        # outer edge a: the fill's cross derivative into the fill is -Q_u(1, v); the neighbour's D
        curve, cross_in = bezier.boundary(q, "u1")
        seams.append(conditions.g1_bound([1.0], lam_a_poly[k], mu_a_poly[k], -cross_in, edge_a[k][1], curve))
        curve, cross_in = bezier.boundary(q, "v1")
        seams.append(conditions.g1_bound([1.0], lam_b_poly[k], mu_b_poly[k], -cross_in, edge_b[k][1], curve))
    for k in range(n):
        q, r = quads[k], quads[(k + 1) % n]
        curve, sc = bezier.boundary(q, "v0")
        _, tc = bezier.boundary(r, "u0")
        seams.append(conditions.g1_bound([1.0], [1.0], -gamma, sc, tc, curve))
    return HoleFill(quads, deg, residual, seams, mismatch, quads[0][0, 0].copy(),
                    [(lam_a[k], lam_b[k], lam_m[k]) for k in range(n)])
