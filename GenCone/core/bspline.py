"""B-spline and NURBS curves in pure numpy: evaluation, derivatives and interpolation.

Evaluation follows the Cox-de Boor recursion (thesis Annexe 1) in the vectorised form of
Piegl & Tiller (A2.3, A4.2): one call evaluates a curve and its derivatives at many
parameters at once. Interpolation generalises thesis Annexe 2 from uniform to arbitrary
increasing parameters (knots at the data sites); its systems stay tridiagonal, or cyclic
tridiagonal for closed curves, and are solved in O(n) by :mod:`GenCone.core.linalg`.
"""

from dataclasses import dataclass
from math import comb
from typing import Optional

import numpy as np

from .linalg import solve_cyclic_tridiagonal, solve_tridiagonal


def find_span(knots, degree, n_poles, u):
    """Index k of the knot span with ``knots[k] <= u < knots[k+1]`` (clamped to the domain)."""
    k = np.searchsorted(knots, u, side="right") - 1
    return np.clip(k, degree, n_poles - 1)


def basis_derivatives(knots, degree, spans, u, nd):
    """Non-zero basis functions and their derivatives up to order ``nd`` (Piegl & Tiller A2.3).

    Returns an array (m, nd + 1, degree + 1): ``[i, k, r]`` is the k-th derivative of
    N_{span_i - degree + r} at ``u[i]``.
    """
    u = np.asarray(u, dtype=float)
    m = u.shape[0]
    p = degree
    nd = min(nd, p)
    ndu = np.zeros((m, p + 1, p + 1))
    ndu[:, 0, 0] = 1.0
    left = np.zeros((m, p + 1))
    right = np.zeros((m, p + 1))
    for j in range(1, p + 1):
        left[:, j] = u - knots[spans + 1 - j]
        right[:, j] = knots[spans + j] - u
        saved = np.zeros(m)
        for r in range(j):
            ndu[:, j, r] = right[:, r + 1] + left[:, j - r]
            temp = ndu[:, r, j - 1] / ndu[:, j, r]
            ndu[:, r, j] = saved + right[:, r + 1] * temp
            saved = left[:, j - r] * temp
        ndu[:, j, j] = saved
    ders = np.zeros((m, nd + 1, p + 1))
    ders[:, 0, :] = ndu[:, :, p]
    for r in range(p + 1):
        a = np.zeros((m, 2, p + 1))
        a[:, 0, 0] = 1.0
        s1, s2 = 0, 1
        for k in range(1, nd + 1):
            d = np.zeros(m)
            rk = r - k
            pk = p - k
            if r >= k:
                a[:, s2, 0] = a[:, s1, 0] / ndu[:, pk + 1, rk]
                d = a[:, s2, 0] * ndu[:, rk, pk]
            j1 = 1 if rk >= -1 else -rk
            j2 = k - 1 if r - 1 <= pk else p - r
            for j in range(j1, j2 + 1):
                a[:, s2, j] = (a[:, s1, j] - a[:, s1, j - 1]) / ndu[:, pk + 1, rk + j]
                d = d + a[:, s2, j] * ndu[:, rk + j, pk]
            if r <= pk:
                a[:, s2, k] = -a[:, s1, k - 1] / ndu[:, pk + 1, r]
                d = d + a[:, s2, k] * ndu[:, r, pk]
            ders[:, k, r] = d
            s1, s2 = s2, s1
    factor = p
    for k in range(1, nd + 1):
        ders[:, k, :] *= factor
        factor *= p - k
    return ders


@dataclass
class Nurbs:
    """A (possibly rational) B-spline curve.

    ``knots`` is the full knot vector (length n + degree + 1), ``poles`` an (n, dim) array,
    ``weights`` None for a polynomial curve. A periodic curve is stored unwrapped: its last
    ``degree`` poles repeat the first ones and ``periodic`` is True.
    """

    degree: int
    knots: np.ndarray
    poles: np.ndarray
    weights: Optional[np.ndarray] = None
    periodic: bool = False

    def __post_init__(self):
        self.knots = np.asarray(self.knots, dtype=float)
        self.poles = np.asarray(self.poles, dtype=float)
        if self.poles.ndim == 1:
            self.poles = self.poles[:, None]
        if self.weights is not None:
            self.weights = np.asarray(self.weights, dtype=float)
            if np.allclose(self.weights, self.weights[0], rtol=0, atol=1e-15):
                self.weights = None
        if len(self.knots) != len(self.poles) + self.degree + 1:
            raise ValueError(
                "B-spline needs %d knots for %d poles of degree %d, got %d"
                % (len(self.poles) + self.degree + 1, len(self.poles), self.degree, len(self.knots))
            )
        if np.any(np.diff(self.knots) < 0):
            raise ValueError("B-spline knots must not decrease")

    @property
    def rational(self):
        return self.weights is not None

    @property
    def dim(self):
        return self.poles.shape[1]

    @property
    def domain(self):
        n = len(self.poles)
        return float(self.knots[self.degree]), float(self.knots[n])

    def evaluate(self, u, nd=0):
        """Points and derivatives: array (nd + 1, m, dim) at the parameters ``u``."""
        if self.rational:
            pw = np.concatenate([self.poles * self.weights[:, None], self.weights[:, None]], axis=1)
            raw = evaluate_poles(self.knots, self.degree, pw, u, nd)
            return rational_derivatives(raw[..., :-1], raw[..., -1])
        return evaluate_poles(self.knots, self.degree, self.poles, u, nd)

    def __call__(self, u):
        return self.evaluate(u)[0]

    def reversed(self):
        """The same curve run backwards over the same domain."""
        a, b = self.domain
        knots = (a + b) - self.knots[::-1]
        weights = None if self.weights is None else self.weights[::-1].copy()
        return Nurbs(self.degree, knots, self.poles[::-1].copy(), weights, self.periodic)

    def is_smooth(self):
        """True when no interior knot makes the curve less than C1 (multiplicity < degree)."""
        lo, hi = self.domain
        inner = self.knots[(self.knots > lo) & (self.knots < hi)]
        if len(inner) == 0:
            return True
        _, counts = np.unique(inner, return_counts=True)
        return bool(counts.max() < self.degree)

    def is_straight(self, tol=1e-9):
        """True when every pole lies on the chord: the curve is a straight segment."""
        a, b = self.poles[0], self.poles[-1]
        length = np.linalg.norm(b - a)
        if length == 0.0:
            return bool(np.all(np.linalg.norm(self.poles - a, axis=1) <= tol))
        d = (b - a) / length
        rel = self.poles - a
        off = rel - np.outer(rel @ d, d)
        return bool(np.all(np.linalg.norm(off, axis=1) <= tol * max(1.0, length)))

    def transformed(self, matrix, offset=None):
        """Image under the affine map x -> matrix @ x + offset (NURBS are affine invariant)."""
        matrix = np.asarray(matrix, dtype=float)
        poles = self.poles @ matrix.T
        if offset is not None:
            poles = poles + np.asarray(offset, dtype=float)
        weights = None if self.weights is None else self.weights.copy()
        return Nurbs(self.degree, self.knots.copy(), poles, weights, self.periodic)


def evaluate_poles(knots, degree, poles, u, nd=0):
    """Evaluate a polynomial B-spline whose poles have any trailing shape (n, ...).

    Returns (nd + 1, m, ...): the value and derivatives at each parameter of ``u``.
    """
    u = np.atleast_1d(np.asarray(u, dtype=float))
    poles = np.asarray(poles, dtype=float)
    spans = find_span(knots, degree, len(poles), u)
    ders = basis_derivatives(knots, degree, spans, u, nd)
    idx = spans[:, None] - degree + np.arange(degree + 1)
    out = np.einsum("mkj,mj...->km...", ders, poles[idx])
    if out.shape[0] < nd + 1:
        out = np.concatenate([out, np.zeros((nd + 1 - out.shape[0],) + out.shape[1:])], axis=0)
    return out


def rational_derivatives(a, w):
    """Derivatives of a/w from those of the homogeneous parts (Piegl & Tiller A4.2).

    ``a`` is (nd + 1, m, dim), ``w`` is (nd + 1, m).
    """
    out = np.empty_like(a)
    for k in range(a.shape[0]):
        v = a[k].copy()
        for i in range(1, k + 1):
            v -= comb(k, i) * w[i][:, None] * out[k - i]
        out[k] = v / w[0][:, None]
    return out


def lagrange_end_derivative(params, values):
    """Derivative at ``params[0]`` of the polynomial through the first (up to) 4 data points.

    Used as the end condition of :func:`cubic_interpolation`: it is exact for cubics, so the
    interpolant reproduces cubic data and converges as h^4 up to the ends.
    """
    k = min(4, len(params))
    x = np.asarray(params[:k], dtype=float)
    y = np.asarray(values[:k], dtype=float)
    # l_j'(x0) for the Lagrange basis on x[0..k-1]
    coefs = np.empty(k)
    coefs[0] = np.sum(1.0 / (x[0] - x[1:]))
    for j in range(1, k):
        rest = [i for i in range(1, k) if i != j]
        coefs[j] = np.prod(x[0] - x[rest]) / np.prod(x[j] - np.delete(x, j))
    return np.tensordot(coefs, y, axes=1)


def cubic_interpolation(params, values, end="derivative", periodic=False):
    """Cubic B-spline through ``values[i]`` at ``params[i]``, knots at the data sites.

    ``values`` has shape (n, ...): any trailing shape is interpolated component-wise, so one
    call interpolates many pole tracks. Returns (knots, poles) of a clamped curve, or of an
    unwrapped periodic curve when ``periodic`` is True (then ``params`` has n + 1 entries,
    the last one closing the period, and ``values`` n entries).

    End conditions for open curves:
    - ``"natural"``: zero second derivative at both ends (thesis Annexe 2, case 1);
    - ``"derivative"``: end slopes of the cubics through the four end points, which makes the
      interpolant exact for cubic data (better accuracy at the ends than the thesis' choice).
    """
    x = np.asarray(params, dtype=float)
    d = np.asarray(values, dtype=float)
    if periodic:
        return _periodic_cubic(x, d)
    n = len(x)
    if n < 2 or len(d) != n:
        raise ValueError("cubic interpolation needs at least 2 points and one value per parameter")
    if np.any(np.diff(x) <= 0):
        raise ValueError("interpolation parameters must increase strictly")
    knots = np.concatenate([[x[0]] * 4, x[1:-1], [x[-1]] * 4])
    poles = np.empty((n + 2,) + d.shape[1:])
    poles[0] = d[0]
    poles[-1] = d[-1]
    if n == 2 or end == "derivative":
        d0 = lagrange_end_derivative(x, d)
        d1 = lagrange_end_derivative(x[::-1], d[::-1])
        poles[1] = d[0] + (x[1] - x[0]) / 3.0 * d0
        poles[-2] = d[-1] - (x[-1] - x[-2]) / 3.0 * d1
        if n > 2:
            lo, di, up = _interior_rows(knots, x)
            rhs = d[1:-1].copy()
            rhs[0] -= lo[0] * poles[1]
            rhs[-1] -= up[-1] * poles[-2]
            poles[2:-2] = solve_tridiagonal(lo, di, up, rhs)
        return knots, poles
    if end != "natural":
        raise ValueError("unknown end condition %r" % (end,))
    lo, di, up = _interior_rows(knots, x)
    h0, big0 = x[1] - x[0], x[2] - x[0]
    h1, big1 = x[-1] - x[-2], x[-1] - x[-3]
    lower = np.concatenate([[0.0], lo, [1.0 / big1]])
    diag = np.concatenate([[-(1.0 / big0 + 1.0 / h0)], di, [-(1.0 / big1 + 1.0 / h1)]])
    upper = np.concatenate([[1.0 / big0], up, [0.0]])
    rhs = np.concatenate([[-d[0] / h0], d[1:-1], [-d[-1] / h1]])
    poles[1:-1] = solve_tridiagonal(lower, diag, upper, rhs)
    return knots, poles


def _interior_rows(knots, x):
    """Collocation coefficients of the rows C(x_i) = d_i, i = 1..n-2 (three per row)."""
    sites = x[1:-1]
    spans = np.arange(4, 4 + len(sites))
    ders = basis_derivatives(knots, 3, spans, sites, 0)[:, 0, :]
    return ders[:, 0], ders[:, 1], ders[:, 2]


def _periodic_cubic(x, d):
    n = len(d)
    if len(x) != n + 1:
        raise ValueError("periodic interpolation needs n values and n + 1 parameters (period end)")
    if n < 4:
        raise ValueError("periodic cubic interpolation needs at least 4 distinct points")
    if np.any(np.diff(x) <= 0):
        raise ValueError("interpolation parameters must increase strictly")
    period = x[-1] - x[0]
    knots = np.concatenate([x[n - 3:n] - period, x, x[1:4] + period])
    spans = np.arange(3, 3 + n)
    ders = basis_derivatives(knots, 3, spans, x[:n], 0)[:, 0, :]
    u = solve_cyclic_tridiagonal(ders[:, 0], ders[:, 1], ders[:, 2], d)
    poles = np.concatenate([u[-1:], u, u[:2]], axis=0)
    return knots, poles


def interpolate_uniform(points, closed=False):
    """Thesis Annexe 2: uniform cubic B-spline through ``points`` (natural ends if open).

    The parameter of point i is i; a closed curve gets one more span from the last point back
    to the first (a repeated closing point is dropped).
    """
    pts = np.asarray(points, dtype=float)
    if closed:
        if np.allclose(pts[0], pts[-1]):
            pts = pts[:-1]
        n = len(pts)
        knots, poles = cubic_interpolation(np.arange(n + 1, dtype=float), pts, periodic=True)
        return Nurbs(3, knots, poles, periodic=True)
    n = len(pts)
    knots, poles = cubic_interpolation(np.arange(n, dtype=float), pts, end="natural")
    return Nurbs(3, knots, poles)
