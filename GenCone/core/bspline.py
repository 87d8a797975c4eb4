"""B-spline and NURBS curves in pure numpy: evaluation, derivatives and interpolation.

Evaluation follows the Cox-de Boor recursion (thesis Annexe 1) in the vectorised form of
Piegl & Tiller (A2.3, A4.2): one call evaluates a curve and its derivatives at many
parameters at once. Interpolation generalises thesis Annexe 2 from uniform to arbitrary
increasing parameters (knots at the data sites); its systems stay tridiagonal, or cyclic
tridiagonal for closed curves, and are solved in O(n) by :mod:`GenCone.core.linalg`.
"""

import functools
from dataclasses import dataclass
from math import comb, factorial
from typing import Optional

import numpy as np

from .linalg import clip, norm, solve_banded, solve_cyclic_banded, solve_lower_triangular, solve_tridiagonal


def find_span(knots, degree, n_poles, u):
    """Index k of the knot span with ``knots[k] <= u < knots[k+1]`` (clamped to the domain; at its
    end the last span of non-zero length: a periodic curve stored unwrapped may have a knot of
    multiplicity above one there, a closed spline of FreeCAD's its double knot)."""
    k = np.searchsorted(knots, u, side="right") - 1
    top = n_poles - 1
    if knots[top] == knots[n_poles]:
        top = int(np.searchsorted(knots, knots[n_poles], side="left")) - 1
    return clip(k, degree, top)


def basis_values(knots, degree, spans, u):
    """Non-zero basis functions at ``u`` (Cox-de Boor, Piegl & Tiller A2.2): (m, degree + 1).

    The inner recurrence is done for all r at once, so the cost is O(degree) array operations.
    """
    return _basis_triangle(knots, degree, spans, u)[-1]


def _basis_triangle(knots, degree, spans, u):
    """The Cox-de Boor triangle at ``u``: level d (d = 0..degree) holds N_{span-d .. span, d}(u),
    (m, d + 1). Its last level is :func:`basis_values`; the lower ones are the bases of the
    derivative curves (:func:`_derivatives_at`)."""
    u = np.asarray(u, dtype=float)
    m = u.shape[0]
    steps = np.arange(1, degree + 1)
    # left[:, j - 1] = u - t_{span + 1 - j}, right[:, j - 1] = t_{span + j} - u, j = 1..degree
    left = u[:, None] - knots[spans[:, None] + 1 - steps]
    right = knots[spans[:, None] + steps] - u[:, None]
    level = [np.ones((m, 1))]
    for j in range(1, degree + 1):
        r_part = right[:, :j]
        l_part = left[:, j - 1::-1]
        temp = level[-1] / (r_part + l_part)
        nxt = np.empty((m, j + 1))
        nxt[:, :j] = r_part * temp
        nxt[:, j] = 0.0
        nxt[:, 1:] += l_part * temp
        level.append(nxt)
    return level


def basis_derivatives(knots, degree, spans, u, nd):
    """Non-zero basis functions and their derivatives up to order ``nd``.

    Returns an array (m, nd + 1, degree + 1): ``[i, k, r]`` is the k-th derivative of
    N_{span_i - degree + r} at ``u[i]``.

    From the Cox-de Boor triangle (:func:`_basis_triangle`): the k-th derivatives are the
    degree - k basis raised k times by N'_{i,q} = q (N_{i,q-1} / (t_{i+q} - t_i) -
    N_{i+1,q-1} / (t_{i+q+1} - t_{i+1})) (0 where the knots coincide). O(degree nd) array
    operations instead of Piegl & Tiller A2.3's O(degree^2 nd) loops (the angle estimate's
    derivatives: 0.5 -> 0.1 ms a call).
    """
    u = np.asarray(u, dtype=float)
    spans = np.asarray(spans)
    m = u.shape[0]
    p = degree
    nd = min(nd, p)
    level = _basis_triangle(knots, p, spans, u)
    out = np.zeros((m, nd + 1, p + 1))
    out[:, 0] = level[p]
    if nd == 0 or p == 0:
        return out
    t = np.asarray(knots, dtype=float)
    # E_q[:, j] = t_{span + j} - t_{span - q + j}, j = 0 .. q + 1, and its reciprocal (0 on
    # zero-length spans, whose basis functions are zero)
    inverse = {}
    for q in range(p - nd + 1, p + 1):
        j = np.arange(q + 2)
        e = t[spans[:, None] + j] - t[spans[:, None] - q + j]
        inverse[q] = np.divide(1.0, e, out=np.zeros_like(e), where=e > 0)
    for k in range(1, nd + 1):
        d = level[p - k]
        for q in range(p - k + 1, p + 1):
            pad = np.zeros((m, q + 2))
            pad[:, 1:q + 1] = d
            scaled = pad * inverse[q]
            d = q * (scaled[:, :q + 1] - scaled[:, 1:])
        out[:, k] = d
    return out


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
            if np.abs(self.weights - self.weights[0]).max() <= 1e-15:  # (np.allclose: 10x slower)
                self.weights = None
        if len(self.knots) != len(self.poles) + self.degree + 1:
            raise ValueError(
                "B-spline needs %d knots for %d poles of degree %d, got %d"
                % (len(self.poles) + self.degree + 1, len(self.poles), self.degree, len(self.knots))
            )
        if (self.knots[1:] < self.knots[:-1]).any():  # (np.any(np.diff(...)): 3x the numpy calls)
            raise ValueError("B-spline knots must not decrease")

    @property
    def rational(self):
        return self.weights is not None

    def distinct_knots(self):
        """(distinct knots, multiplicities) of the knot vector (:func:`distinct_knots`), made
        once per knot vector: the path, the frames and the build each ask for them."""
        found = self.__dict__.get("_distinct_knots")
        if found is None or found[0] is not self.knots:
            found = self.__dict__["_distinct_knots"] = (self.knots, distinct_knots(self.knots))
        return found[1]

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

    @property
    def clamped(self):
        """Whether the knots are there degree + 1 times at both ends (as OCC hands curves over):
        the curve then starts at its first pole and ends at its last."""
        p = self.degree
        k = self.knots
        return bool(k[0] == k[p] and k[-1] == k[-p - 1])

    def ends(self):
        """(start point, end point): the end poles of a clamped curve, else evaluated
        (Cox-de Boor at degree 12 costs 0.3 ms a point)."""
        if self.clamped:
            return self.poles[0].copy(), self.poles[-1].copy()
        points = self.evaluate(np.array(self.domain))[0]
        return points[0], points[1]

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
        return bool(distinct_knots(inner)[1].max() < self.degree)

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

    def insert_knot(self, u, times=1):
        """The same curve with knot u inserted ``times`` more times (Boehm, Piegl & Tiller A5.1)."""
        p = self.degree
        knots = self.knots
        pw = self.poles if not self.rational else np.c_[self.poles * self.weights[:, None], self.weights]
        for _ in range(times):
            n = len(pw)
            k = int(clip(np.searchsorted(knots, u, side="right") - 1, p, n - 1))
            new = np.empty((n + 1, pw.shape[1]))
            new[: k - p + 1] = pw[: k - p + 1]
            new[k + 1:] = pw[k:]
            i = np.arange(k - p + 1, k + 1)  # the poles that move, all at once
            denom = knots[i + p] - knots[i]
            a = np.where(denom > 0, (u - knots[i]) / np.where(denom > 0, denom, 1.0), 0.0)[:, None]
            new[k - p + 1:k + 1] = a * pw[k - p + 1:k + 1] + (1 - a) * pw[k - p:k]
            knots = np.concatenate([knots[:k + 1], [u], knots[k + 1:]])  # (np.insert: 10x slower)
            pw = new
        if self.rational:
            return Nurbs(p, knots, pw[:, :-1] / pw[:, -1:], pw[:, -1])
        return Nurbs(p, knots, pw)

    def split(self, u):
        """The two curves on either side of parameter u (interior), same parametrisation."""
        p = self.degree
        present = int(np.sum(np.abs(self.knots - u) <= 1e-14 * max(1.0, abs(u))))
        full = self.insert_knot(u, p - present) if present < p else self
        knots = full.knots
        k = int(np.searchsorted(knots, u - 1e-14 * max(1.0, abs(u)), side="left"))  # first copy of u
        n_left = k  # poles 0 .. k-1 belong to the left curve, with pole k-1 the point at u
        left_knots = np.concatenate([knots[:k], [u] * (p + 1)])
        right_knots = np.concatenate([[u] * (p + 1), knots[k + p:]])
        w = full.weights
        left = Nurbs(p, left_knots, full.poles[:n_left], None if w is None else w[:n_left])
        right = Nurbs(p, right_knots, full.poles[n_left - 1:], None if w is None else w[n_left - 1:])
        return left, right

    def transformed(self, matrix, offset=None):
        """Image under the affine map x -> matrix @ x + offset (NURBS are affine invariant)."""
        matrix = np.asarray(matrix, dtype=float)
        poles = self.poles @ matrix.T
        if offset is not None:
            poles = poles + np.asarray(offset, dtype=float)
        weights = None if self.weights is None else self.weights.copy()
        return Nurbs(self.degree, self.knots.copy(), poles, weights, self.periodic)


class PolyCurve:
    """A :class:`Nurbs` as one polynomial per knot span, evaluated by Horner's rule.

    Curves that are evaluated over and over (the trajectory, during arc-length inversion and
    sampling) are converted once: each span's Taylor coefficients about its midpoint, in the
    local variable tau = (t - mid) / h in [-1/2, 1/2] (well conditioned up to high degrees).
    Evaluation then costs O(degree) array operations for all derivative orders together,
    instead of the O(degree^2) of Cox-de Boor.
    """

    def __init__(self, curve):
        self.curve = curve
        p = curve.degree
        lo, hi = curve.domain
        knots = curve.distinct_knots()[0]
        knots = knots[(knots >= lo) & (knots <= hi)]
        a, b = knots[:-1], knots[1:]
        self.a, self.b = a, b
        self.h = b - a
        self.mid = 0.5 * (a + b)
        if curve.rational:
            pw = np.concatenate([curve.poles * curve.weights[:, None], curve.weights[:, None]], axis=1)
        else:
            pw = curve.poles
        ders = _derivatives_at(curve.knots, p, pw, self.mid)  # (p + 1, m, dim)
        scale = np.array([1.0 / factorial(k) for k in range(p + 1)])
        powers = self.h[None, :] ** np.arange(p + 1)[:, None]  # (p + 1, m)
        coef = ders * (scale[:, None] * powers)[..., None]  # Taylor coefficients in tau
        index, ratio = _derivative_alignment(p)
        self._set_coefficients(coef[index] * ratio)
        self.degree = p
        self.rational = curve.rational
        self.domain = (lo, hi)
        speed = norm(self.evaluate(np.concatenate([a, self.mid, b[-1:]]), 1)[1])
        n = len(a)
        #: the largest speed at each span's start, middle and end (its pieces' scales)
        self._span_speed = np.maximum(np.maximum(speed[:n], speed[n:2 * n]), np.concatenate([speed[1:n], speed[-1:]]))
        #: (typical |C'|, typical knot span): the references below which derivatives vanish
        self.scales = (max(float(self._span_speed.max()), 1e-300), _median(self.h))

    def restricted(self, piece):
        """The PolyCurve of ``piece``, a part of this curve cut at knots (:meth:`Nurbs.split`,
        same parametrisation): its spans' coefficients are ours, so nothing is recomputed."""
        lo, hi = piece.domain
        tol = 1e-12 * max(1.0, abs(lo), abs(hi))
        keep = (self.a >= lo - tol) & (self.b <= hi + tol)
        out = PolyCurve.__new__(PolyCurve)
        out.curve = piece
        out.a, out.b, out.h, out.mid = self.a[keep], self.b[keep], self.h[keep], self.mid[keep]
        out._set_coefficients(self.stacked[:, :, keep])
        out.degree, out.rational, out.domain = self.degree, self.rational, (lo, hi)
        out._span_speed = self._span_speed[keep]
        out.scales = (max(float(out._span_speed.max()), 1e-300), _median(out.h))
        return out

    def end_derivatives(self):
        """The point and its first three derivatives at the start of the domain (from the right)
        and at its end (from the left), each (4, dim): one evaluation for the frames' corners,
        the miters and the Frenet test, which all ask for them (made once, kept)."""
        ends = self.__dict__.get("_end_derivatives")
        if ends is None:
            d = self.evaluate(np.array(self.domain), 3, left=np.array([False, True]))
            ends = self.__dict__["_end_derivatives"] = (d[:, 0], d[:, 1])
        return ends

    def _set_coefficients(self, stacked):
        #: (order r, power k, span, dim): the k-th Taylor coefficient in tau of d^r/dtau^r
        self.stacked = stacked
        n_orders, n_powers, n_spans, dim = stacked.shape
        #: the same by span, (span, power, order * dim): one matrix product per span evaluates
        #: every order at all the span's points
        self._by_span = np.ascontiguousarray(stacked.transpose(2, 1, 0, 3)).reshape(n_spans, n_powers, -1)

    @property
    def dim(self):
        return self.curve.dim

    def _spans(self, t, left):
        """The span of each t: the one after a knot, or before it with ``left`` (True, False
        or one flag per t)."""
        if len(self.a) == 1:  # one span (each half of FreeCAD's helix): nothing to search
            return np.zeros(len(t), dtype=np.intp)
        if isinstance(left, np.ndarray):
            return np.where(left, self._spans(t, True), self._spans(t, False))
        if left:
            return clip(np.searchsorted(self.b, t, side="left"), 0, len(self.a) - 1)
        return clip(np.searchsorted(self.a, t, side="right") - 1, 0, len(self.a) - 1)

    def _sum(self, t, j, rows, columns):
        """sum_k c[j, k, columns] tau^k for k < rows: (m, len(columns)).

        Done as one matrix product (points, powers) @ (powers, columns) per span that holds
        points, which numpy does far faster than Horner's rule on (m, dim) arrays gathered
        coefficient by coefficient (3354 speeds on FreeCAD's degree-12 helix: 0.36 vs 1.0
        ms); when the points are spread over many spans (more than one span per 16 points and
        more than the degree), Horner's rule, whose cost does not grow with the spans, is used.
        """
        m = len(t)
        coef = self._by_span[:, :rows, columns]
        if len(self.a) == 1:  # one span: one product, no sorting by span
            tau = (t - self.mid[0]) / self.h[0]
            return _product(_powers(tau, rows).T, coef[0])
        tau = (t - self.mid[j]) / self.h[j]
        if m <= 24:  # a few points: the fewest numpy calls (powers by one np.power)
            powers = tau[:, None] ** _POWERS[:rows]
            if len(self.a) == 1:
                return powers @ coef[0]
            return np.einsum("mk,mkc->mc", powers, coef[j])
        ordered = m == 1 or bool(np.all(j[1:] >= j[:-1]))
        order = None if ordered else np.argsort(j, kind="stable")
        js = j if ordered else j[order]
        cuts = np.searchsorted(js, np.arange(len(self.a) + 1))
        used = np.nonzero(cuts[1:] > cuts[:-1])[0]
        if len(used) > max(self.degree, m // 16) or (not ordered and len(used) > _BATCH_SPANS):
            acc = coef[j, rows - 1]
            for k in range(rows - 2, -1, -1):
                acc = acc * tau[:, None] + coef[j, k]
            return acc
        powers = _powers(tau if ordered else tau[order], rows)
        counts = cuts[1:][used] - cuts[:-1][used]
        if ordered and len(used) > _BATCH_SPANS and np.all(counts == counts[0]):
            # many spans of as many points each, in order (an arc-length table over hundreds
            # of knot spans): one stacked product over the spans instead of one per span
            # (10 000 spans: 10 000 numpy calls)
            stacked = powers.reshape(rows, len(used), counts[0]).transpose(1, 2, 0)
            return np.matmul(stacked, coef[used]).reshape(m, -1)
        powers = powers.T
        out = np.empty((m, coef.shape[-1]))
        # OpenBLAS threads a product of more than 2^18 multiply-adds, and its sleeping second
        # thread then takes milliseconds to wake when the other core is busy: keep below that
        block = max(1, _GEMM_SINGLE // (rows * coef.shape[-1]))
        for s in used:
            for lo in range(cuts[s], cuts[s + 1], block):
                hi = min(lo + block, cuts[s + 1])
                np.matmul(powers[lo:hi], coef[s], out=out[lo:hi])
        if not ordered:
            out[order] = out.copy()
        return out

    def evaluate(self, t, nd=0, left=False):
        """Points and derivatives with respect to t: (nd + 1, m, dim), as Nurbs.evaluate.

        At a knot the span after it is used, or the one before it with ``left`` (the limit
        from the left, which differs where the curve is not C^nd there); ``left`` may also be
        one flag per parameter (both limits in one evaluation).
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        j = self._spans(t, left)
        p = self.degree
        r = min(nd, p) + 1
        dim = self.stacked.shape[-1]
        acc = self._sum(t, j, p + 1, slice(0, r * dim)).reshape(len(t), r, dim).transpose(1, 0, 2)
        acc = acc / (self.h[j][None, :, None] ** np.arange(r)[:, None, None])
        if r < nd + 1:
            acc = np.concatenate([acc, np.zeros((nd + 1 - r,) + acc.shape[1:])], axis=0)
        if self.rational:
            return rational_derivatives(acc[..., :-1], acc[..., -1])
        return acc

    def derivative(self, t, order):
        """The ``order``-th derivative alone (m, dim), at a fraction of the cost of evaluating
        all orders up to it (polynomial curves; arc-length quadrature needs only the speed)."""
        if self.rational or order > self.degree:
            return self.evaluate(t, order)[order]
        t = np.atleast_1d(np.asarray(t, dtype=float))
        j = self._spans(t, False)
        dim = self.stacked.shape[-1]
        acc = self._sum(t, j, self.degree - order + 1, slice(order * dim, (order + 1) * dim))
        return acc / (self.h[j] ** order)[:, None]

    def __call__(self, t):
        return self.evaluate(t)[0]


#: above this many spans holding points, :meth:`PolyCurve._sum` takes one stacked product
_BATCH_SPANS = 32


def _powers(tau, rows):
    """tau^0 .. tau^(rows - 1), (rows, m): one power a row, so each step writes contiguous
    memory (the (m, rows) layout strides every write: 2x slower on the arc-length table's 1677
    points a span; the transpose goes to the matrix product as it is)."""
    powers = np.empty((rows, len(tau)))
    powers[0] = 1.0
    for k in range(1, rows):
        np.multiply(powers[k - 1], tau, out=powers[k])
    return powers


def distinct_knots(knots):
    """(distinct knots, multiplicities) of a non-decreasing knot vector: ``np.unique(knots,
    return_counts=True)`` without its sort (the knots are sorted already)."""
    knots = np.asarray(knots, dtype=float)
    n = len(knots)
    if n == 0:
        return knots, np.zeros(0, dtype=np.intp)
    new = np.empty(n, dtype=bool)
    new[0] = True
    np.not_equal(knots[1:], knots[:-1], out=new[1:])
    first = np.flatnonzero(new)
    counts = np.empty(len(first), dtype=np.intp)
    np.subtract(first[1:], first[:-1], out=counts[:-1])
    counts[-1] = n - first[-1]
    return knots[first], counts


def _median(x):
    """``float(np.median(x))`` of a short 1-D array, without np.median's ~8 us of generality
    (the mean of the two middle values of an even count, as numpy takes it)."""
    x = np.sort(x)
    n = len(x)
    return float(x[n // 2]) if n % 2 else float((x[n // 2 - 1] + x[n // 2]) / 2)


@functools.lru_cache(maxsize=None)
def _derivative_alignment(p):
    """(index, ratio) that turn a span's Taylor coefficients c_0..c_p (in tau) into those of
    every derivative order r, aligned for one Horner pass: d^r/dtau^r sum_k c_k tau^k =
    sum_k c_{k+r} (k+r)!/k! tau^k, so entry (r, k) takes c[index[r, k]] times ratio[r, k]
    (0 past the degree). Made once per degree."""
    r, k = np.meshgrid(np.arange(p + 1), np.arange(p + 1), indexing="ij")
    index = np.minimum(r + k, p)
    ratio = np.where(r + k <= p, _FACTORIALS[index] / _FACTORIALS[k], 0.0)[:, :, None, None]
    index.setflags(write=False)
    ratio.setflags(write=False)
    return index, ratio


_FACTORIALS = np.array([float(factorial(k)) for k in range(171)])
_POWERS = np.arange(171, dtype=float)
#: Multiply-adds of a matrix product below which OpenBLAS stays on one thread (2^18), halved.
_GEMM_SINGLE = 1 << 17


def _derivatives_at(knots, degree, poles, u):
    """All derivatives 0..degree of a B-spline at ``u``: (degree + 1, m, dim).

    Uses the derivative curves' control points (P^(r)_i = (p-r+1)/(t_{i+p+1}-t_{i+r})
    (P^(r-1)_{i+1} - P^(r-1)_i), of degree p - r on knots[r:-r]). The r-th derivative curve's
    basis functions are the degree p - r functions of the full knot vector (N_{i+r,p-r}: they
    depend on the same knots), which the Cox-de Boor triangle of degree p passes through on its
    way, so one pass of it serves every order (one basis evaluation per order cost 4x more on
    FreeCAD's degree-12 helix).
    """
    t = np.asarray(knots, dtype=float)
    q = np.asarray(poles, dtype=float)
    u = np.asarray(u, dtype=float)
    m = u.shape[0]
    n = len(q)
    spans = find_span(t, degree, n, u)
    level = _basis_triangle(t, degree, spans, u)
    # every order's poles in one array (zero past the n - r poles of order r) and every
    # order's basis in another (zero past its degree + 1 functions): one product for all
    ders = np.zeros((degree + 1, n, q.shape[1]))
    bases = np.zeros((degree + 1, m, degree + 1))
    # the factors (degree - r) / (t_{i+degree+1} - t_{i+r+1}) of every order r at once (rows r,
    # first n - r - 1 entries used; 0 where the knots coincide)
    r_of = np.arange(degree)[:, None]
    i_of = np.arange(n - 1)[None, :]
    denom = t[np.minimum(i_of + degree + 1, len(t) - 1)] - t[np.minimum(i_of + r_of + 1, len(t) - 1)]
    with np.errstate(divide="ignore", invalid="ignore"):
        factors = np.where(denom > 0, (degree - r_of) / np.where(denom > 0, denom, 1.0), 0.0)
    for r in range(degree + 1):
        ders[r, :n - r] = q
        bases[r, :, :degree - r + 1] = level[degree - r]
        if r < degree:
            q = factors[r, :n - r - 1, None] * (q[1:] - q[:-1])
    index = spans[:, None] - degree + np.arange(degree + 1)  # P^(r)_i goes with N_{i+r, p-r}
    return np.einsum("rmj,rmjd->rmd", bases, ders[:, index])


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


def end_derivatives(params, values, orders):
    """Derivatives 1..orders at ``params[0]`` of the polynomial through the first points.

    The polynomial has degree 2 * orders + 1 when there are enough points (fewer otherwise), so
    an interpolant using these end conditions reproduces polynomials of that degree exactly and
    converges at its full order up to the ends.
    """
    k = min(2 * orders + 2, len(params))
    x = np.asarray(params[:k], dtype=float)
    y = np.asarray(values[:k], dtype=float)
    scale = x[-1] - x[0]
    xs = (x - x[0]) / scale
    coef = _taylor_coefficients(xs, y.reshape(k, -1))
    out = np.zeros((orders + 1, coef.shape[1]))
    for r in range(1, min(orders, k - 1) + 1):
        out[r] = coef[r] * factorial(r) / scale ** r
    return out[1:].reshape((orders,) + y.shape[1:])


def _taylor_coefficients(xs, y):
    """Coefficients (k, F) of x^0..x^(k-1) of the polynomials through (xs[i], y[i]), xs[0] = 0:
    Newton's divided differences, then the Newton basis (x - xs[0])...(x - xs[m-1]) expanded.
    The same as solving the Vandermonde system, in about 2k small numpy steps and without
    LAPACK, whose solve OpenBLAS threads over the right-hand sides (a call then waits now and
    then when the other core is busy)."""
    k = len(xs)
    dd = y.copy()
    newton = [dd[0]]
    for level in range(1, k):
        dd = (dd[1:] - dd[:-1]) / (xs[level:] - xs[:-level])[:, None]
        newton.append(dd[0])
    basis = np.zeros((k, k))  # column m: monomial coefficients of the m-th Newton basis polynomial
    basis[0, 0] = 1.0
    for m in range(1, k):
        basis[1:m + 1, m] = basis[:m, m - 1]
        basis[:m, m] -= xs[m - 1] * basis[:m, m - 1]
    return basis @ np.stack(newton)


def spline_interpolation(params, values, degree=3, periodic=False, slopes=None):
    """B-spline of odd ``degree`` through ``values[i]`` at ``params[i]``, knots at the sites.

    ``values`` has shape (n, ...): any trailing shape is interpolated component-wise, so one
    call interpolates many pole tracks. Open curves take the derivatives 1..(degree-1)/2 at each
    end from the polynomial through the end points (exact for polynomials of the degree), except
    the first derivatives given in ``slopes`` ((start, end), each None or shaped like a value:
    two curves that share one there join C1 when their ends meet); closed curves are periodic
    (``params`` then has n + 1 entries, the last closing the period, and ``values`` n). The
    collocation matrix is banded (half-width (degree-1)/2, cyclic when closed), the degree 3
    case being thesis Annexe 2's tridiagonal system; it is solved in O(n).
    Returns (knots, poles): a clamped curve, or an unwrapped periodic one.
    """
    if degree < 1 or degree % 2 == 0:
        raise ValueError("interpolation degree must be odd, got %r" % (degree,))
    x = np.asarray(params, dtype=float)
    d = np.asarray(values, dtype=float)
    if np.any(np.diff(x) <= 0):
        raise ValueError("interpolation parameters must increase strictly")
    p = degree
    k = (p - 1) // 2
    if periodic:
        n = len(d)
        if len(x) != n + 1:
            raise ValueError("periodic interpolation needs n values and n + 1 parameters (period end)")
        if n < p + 1:
            raise ValueError("periodic interpolation of degree %d needs at least %d points" % (p, p + 1))
        period = x[-1] - x[0]
        knots = np.concatenate([x[n - p:n] - period, x, x[1:p + 1] + period])
        ders = basis_derivatives(knots, p, np.arange(p, p + n), x[:n], 0)[:, 0, :]
        # row i touches poles c_i .. c_{i+p-1}; unknown u_j is c_{j+k}
        rows = ders[:, :p]
        u = solve_cyclic_banded(rows, k, d)
        poles = u[(np.arange(n + p) - k) % n]
        return knots, poles
    n = len(x)
    if n < 2 or len(d) != n:
        raise ValueError("interpolation needs at least 2 points and one value per parameter")
    knots = np.concatenate([[x[0]] * (p + 1), x[1:-1], [x[-1]] * (p + 1)])
    count = n + p - 1
    poles = np.empty((count,) + d.shape[1:])
    for side in (0, 1):
        xs, ds = (x, d) if side == 0 else (x[::-1], d[::-1])
        conditions = np.concatenate([ds[:1], end_derivatives(xs, ds, k)], axis=0) if k else ds[:1]
        if k and slopes is not None and slopes[side] is not None:
            conditions[1] = slopes[side]
        block = _clamped_end_blocks([knots], p, k, side)[0]
        # derivative r at the end involves the r + 1 end poles only: triangular (side 1 reversed)
        flat = conditions.reshape(k + 1, -1)
        if side == 0:
            sol = solve_lower_triangular(block, flat)
        else:
            sol = solve_lower_triangular(block[:, ::-1], flat)[::-1]
        sol = sol.reshape((k + 1,) + d.shape[1:])
        if side == 0:
            poles[: k + 1] = sol
        else:
            poles[count - k - 1:] = sol
    inner = n - 2
    if inner > 0:
        sites = x[1:-1]
        spans = np.arange(p + 1, p + 1 + inner)
        ders = basis_derivatives(knots, p, spans, sites, 0)[:, 0, :p]  # row i: poles c_i .. c_{i+p-1}
        first = k + 1
        r = np.arange(inner)[:, None]
        col = r + 1 + np.arange(p)[None, :]  # row r touches poles r + 1 .. r + p
        unknown = (col >= first) & (col < first + inner)
        rows = np.zeros((inner, 2 * k + 1))
        rows[np.broadcast_to(r, col.shape)[unknown], (k + col - first - r)[unknown]] = ders[unknown]
        # the end poles are known: their terms (in the first and last k rows) go to the
        # right-hand side
        rr, jj = np.nonzero(~unknown)
        rhs = d[1:-1].reshape(inner, -1).copy()
        np.subtract.at(rhs, rr, ders[rr, jj][:, None] * poles.reshape(count, -1)[col[rr, jj]])
        poles[first:first + inner] = solve_banded(rows, k, rhs).reshape((inner,) + d.shape[1:])
    return knots, poles


def _clamped_end_blocks(knots_list, p, k, side):
    """Derivatives 0..k of clamped B-splines at one end as combinations of their end poles, for
    several knot vectors at once: (sets, k + 1, k + 1).

    Row r gives C^(r) at the start (side 0) in terms of poles c_0..c_k, or at the end (side 1)
    in terms of the last k + 1 poles, from the recursion on derivative control points
    D^(r)_i = (p - r + 1) / (t_{i+p+1} - t_{i+r}) (D^(r-1)_{i+1} - D^(r-1)_i); at the end the
    curve is reversed, and its derivatives change sign by order.
    """
    if side == 0:
        t = np.stack([np.asarray(kn[:p + k + 1], dtype=float) for kn in knots_list])
    else:  # the reversed curves' first knots
        t = np.stack([kn[-1] + kn[0] - np.asarray(kn[::-1][:p + k + 1], dtype=float) for kn in knots_list])
    block = _start_blocks(t, p, k)
    if side == 1:
        signs = (-1.0) ** np.arange(k + 1)
        block = (block * signs[None, :, None])[:, :, ::-1]
    return block


def _start_blocks(t, p, k):
    """:func:`_clamped_end_blocks` at the start of curves whose first knots are the rows of t."""
    sets = len(t)
    rows = np.broadcast_to(np.eye(k + 1), (sets, k + 1, k + 1))  # rows[:, i] = D^(0)_i
    block = np.zeros((sets, k + 1, k + 1))
    block[:, 0] = rows[:, 0]
    for r in range(1, k + 1):
        count = rows.shape[1] - 1
        factor = (p - r + 1) / (t[:, p + 1:p + 1 + count] - t[:, r:r + count])
        rows = factor[:, :, None] * (rows[:, 1:] - rows[:, :-1])
        block[:, r] = rows[:, 0]
    return block


def cubic_interpolation(params, values, end="derivative", periodic=False):
    """Cubic B-spline through ``values[i]`` at ``params[i]``, knots at the data sites.

    End conditions for open curves:
    - ``"natural"``: zero second derivative at both ends (thesis Annexe 2, case 1);
    - ``"derivative"``: end slopes of the cubics through the four end points, which makes the
      interpolant exact for cubic data (better accuracy at the ends than the thesis' choice).
    Closed curves (``periodic``) solve thesis Annexe 2's cyclic system (case 2).
    See :func:`spline_interpolation` for shapes and the return value.
    """
    if periodic or end == "derivative":
        return spline_interpolation(params, values, 3, periodic)
    if end != "natural":
        raise ValueError("unknown end condition %r" % (end,))
    x = np.asarray(params, dtype=float)
    d = np.asarray(values, dtype=float)
    n = len(x)
    if n < 3 and len(d) == n:
        return spline_interpolation(x, d, 3)
    if np.any(np.diff(x) <= 0):
        raise ValueError("interpolation parameters must increase strictly")
    if len(d) != n:
        raise ValueError("interpolation needs one value per parameter (%d values, %d parameters)" % (len(d), n))
    knots = np.concatenate([[x[0]] * 4, x[1:-1], [x[-1]] * 4])
    poles = np.empty((n + 2,) + d.shape[1:])
    poles[0] = d[0]
    poles[-1] = d[-1]
    sites = x[1:-1]
    ders = basis_derivatives(knots, 3, np.arange(4, 4 + len(sites)), sites, 0)[:, 0, :]
    lo, di, up = ders[:, 0], ders[:, 1], ders[:, 2]
    h0, big0 = x[1] - x[0], x[2] - x[0]
    h1, big1 = x[-1] - x[-2], x[-1] - x[-3]
    # C''(x0) = 0 and C''(x_{n-1}) = 0 close the tridiagonal system of Annexe 2
    lower = np.concatenate([[0.0], lo, [1.0 / big1]])
    diag = np.concatenate([[-(1.0 / big0 + 1.0 / h0)], di, [-(1.0 / big1 + 1.0 / h1)]])
    upper = np.concatenate([[1.0 / big0], up, [0.0]])
    rhs = np.concatenate([[-d[0] / h0], d[1:-1], [-d[-1] / h1]])
    poles[1:-1] = solve_tridiagonal(lower, diag, upper, rhs)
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


def spline_interpolations(params_list, values_list, degree=3, slopes_list=None):
    """:func:`spline_interpolation` (open curves) of one or several independent data sets at once.

    The data sets (the faces of one cone, refined together) share the trailing shape of their
    values. Their end conditions are computed together, and their interior systems are solved
    as one block-diagonal banded system, so a round of refinement costs a handful of numpy
    steps instead of that many per face. ``slopes_list``: one ``slopes`` of
    :func:`spline_interpolation` per data set, or None. Returns one (knots, poles) per data set,
    the same as :func:`spline_interpolation` gives each (to rounding)."""
    if degree < 1 or degree % 2 == 0:
        raise ValueError("interpolation degree must be odd, got %r" % (degree,))
    p, k = degree, (degree - 1) // 2
    xs = [np.asarray(x, dtype=float) for x in params_list]
    ds = [np.asarray(d, dtype=float) for d in values_list]
    trailing = ds[0].shape[1:]
    width = int(np.prod(trailing)) if trailing else 1
    uniform = []  # equally spaced sites: their systems are known in advance (_uniform_system)
    for x, d in zip(xs, ds):
        if len(x) < 2 or len(d) != len(x) or d.shape[1:] != trailing:
            raise ValueError("interpolation needs at least 2 points and one value per parameter")
        steps = np.diff(x)
        if np.any(steps <= 0):
            raise ValueError("interpolation parameters must increase strictly")
        uniform.append(equally_spaced(x, steps))
    flat = [d.reshape(len(d), width) for d in ds]
    n = np.array([len(x) for x in xs])
    counts = n + p - 1
    knots_list = [np.concatenate([[x[0]] * (p + 1), x[1:-1], [x[-1]] * (p + 1)]) for x in xs]
    pole_off = np.concatenate([[0], np.cumsum(counts)])
    poles = np.zeros((int(pole_off[-1]), width))  # zero: the unknown ones add nothing below
    # the end conditions of every set at both ends at once: row g is set g's start, row
    # sets + g its end seen backwards (the reversed data), grouped by how many end points they use
    sets = len(xs)
    ends = [(x, f) for x, f in zip(xs, flat)] + [(x[::-1], f[::-1]) for x, f in zip(xs, flat)]
    conditions = np.zeros((2 * sets, k + 1, width))
    conditions[:, 0] = np.stack([f[0] for _, f in ends])
    if k:
        used = np.concatenate([np.minimum(2 * k + 2, n)] * 2)
        equal = np.array(uniform * 2)
        for kk, same in sorted({(int(a), bool(b)) for a, b in zip(used, equal)}):
            group = np.flatnonzero((used == kk) & (equal == same))
            x = np.stack([ends[g][0][:kk] for g in group])
            y = np.stack([ends[g][1][:kk] for g in group])
            scale = x[:, -1] - x[:, 0]
            top = min(k, kk - 1)  # the Taylor coefficients 1..top are the ones used
            if same:  # the end points of equally spaced sites: weights known in advance
                coef = np.einsum("ri,bif->brf", _uniform_end_weights(kk, top), y)
                for r in range(1, top + 1):
                    conditions[group, r] = coef[:, r - 1] * (factorial(r) / scale ** r)[:, None]
                continue
            xs_ = (x - x[:, :1]) / scale[:, None]
            dd = y
            newton = [dd[:, 0]]
            for level in range(1, kk):
                dd = (dd[:, 1:] - dd[:, :-1]) / (xs_[:, level:] - xs_[:, :-level])[:, :, None]
                newton.append(dd[:, 0])
            basis = np.zeros((len(group), kk, kk))
            basis[:, 0, 0] = 1.0
            for m in range(1, kk):
                basis[:, 1:m + 1, m] = basis[:, :m, m - 1]
                basis[:, :m, m] -= xs_[:, m - 1, None] * basis[:, :m, m - 1]
            coef = np.einsum("bij,bjf->bif", basis[:, 1:top + 1], np.stack(newton, axis=1))
            for r in range(1, top + 1):
                conditions[group, r] = coef[:, r - 1] * (factorial(r) / scale ** r)[:, None]
        for g, slopes in enumerate(slopes_list or ()):
            for side in (0, 1):
                if slopes is not None and slopes[side] is not None:
                    conditions[g + side * sets, 1] = np.reshape(slopes[side], width)
    starts = np.stack([np.asarray(kn[:p + k + 1]) for kn in knots_list]
                      + [kn[-1] + kn[0] - kn[::-1][:p + k + 1] for kn in knots_list])
    blocks = _start_blocks(starts, p, k)  # in the start poles; at the end: the last poles reversed
    blocks[sets:] *= ((-1.0) ** np.arange(k + 1))[None, :, None]
    sol = np.empty_like(conditions)
    for row in range(k + 1):  # forward substitution, all sets and ends at once
        sol[:, row] = (conditions[:, row] - np.einsum("bj,bjf->bf", blocks[:, row, :row], sol[:, :row])) \
            / blocks[:, row, row, None]
    for g in range(sets):
        poles[pole_off[g]:pole_off[g] + k + 1] = sol[g]
        poles[pole_off[g + 1] - k - 1:pole_off[g + 1]] = sol[sets + g, ::-1]
    inner = n - 2
    first = k + 1
    for size in sorted({int(n[g]) for g in range(sets) if uniform[g]}):
        # equally spaced sites: the system is that of linspace(0, 1, size), whose inverse is
        # known (one matrix product for all the sets of this size)
        group = [g for g in range(sets) if uniform[g] and n[g] == size]
        ders, col, inverse = _uniform_system(size, p)
        known = np.stack([poles[pole_off[g]:pole_off[g + 1]] for g in group], axis=1)  # (count, sets, width)
        rhs = np.stack([flat[g][1:-1] for g in group], axis=1)
        # the end poles' terms: only the first and last k rows touch an end pole (the other
        # poles are still zero), so only they are computed (the bench_tube B-spline's 7 faces:
        # 0.14 -> 0.03 ms)
        edge = _edge_rows(size, k)
        rhs[edge] -= np.einsum("rj,rjgw->rgw", ders[edge], known[col[edge]])
        sol = _product(inverse, rhs.reshape(size - 2, -1)).reshape(size - 2, len(group), width)
        for i, g in enumerate(group):
            poles[pole_off[g] + first:pole_off[g] + first + size - 2] = sol[:, i]
    rest = [g for g in range(sets) if inner[g] > 0 and not uniform[g]]
    if rest:
        knot_off = np.concatenate([[0], np.cumsum([len(kn) for kn in knots_list])])
        seg = np.repeat(np.array(rest), inner[rest])
        r = np.concatenate([np.arange(inner[g]) for g in rest])
        sites = np.concatenate([xs[g][1:-1] for g in rest])
        ders = basis_values(np.concatenate(knots_list), p, knot_off[seg] + p + 1 + r, sites)[:, :p]
        col = r[:, None] + 1 + np.arange(p)[None, :]  # row r touches poles r + 1 .. r + p
        unknown = (col >= first) & (col < first + inner[seg][:, None])
        # entry j of row r is on diagonal j - k (column col - first = r + j - k): the band is
        # the basis itself, less the end poles, which are known...
        rows = np.where(unknown, ders, 0.0)
        # ...and go to the right-hand side (the poles not known yet are still zero)
        rhs = np.concatenate([flat[g][1:-1] for g in rest])
        rhs -= np.einsum("rj,rjw->rw", ders, poles[pole_off[seg][:, None] + col])
        poles[pole_off[seg] + first + r] = solve_banded(rows, k, rhs)
    return [(kn, poles[pole_off[s]:pole_off[s + 1]].reshape((counts[s],) + trailing))
            for s, kn in enumerate(knots_list)]


#: Equally spaced data sets of this many sites have their interpolation systems cached (their
#: inverse is dense: size^2 numbers); 4 is the fewest with an interior system to speak of.
_UNIFORM_MIN, _UNIFORM_MAX = 4, 96


def equally_spaced(x, steps=None):
    """Whether the sites ``x`` are equally spaced (to 1e-12 of their range) and as many as the
    cached systems of :func:`_uniform_system` and the sampler's midpoint bases cover."""
    if not _UNIFORM_MIN <= len(x) <= _UNIFORM_MAX:
        return False
    steps = np.diff(x) if steps is None else steps
    return bool(steps.max() - steps.min() <= 1e-12 * (x[-1] - x[0]))


@functools.lru_cache(maxsize=128)
def _uniform_system(size, degree):
    """The interior system of :func:`spline_interpolations` for the sites linspace(0, 1, size):
    the basis at the interior sites (size - 2, degree), the pole each entry multiplies (same
    shape), and the inverse of the banded matrix of the unknown poles. It does not depend on
    where the sites are, only on how many (the basis is invariant under affine maps of the
    parameter), so every first round of sampling, whose sites are equally spaced, reuses it:
    one matrix product instead of a banded solve (0.7 ms for the 66 rows of FreeCAD's helix)."""
    p, k = degree, (degree - 1) // 2
    x = np.linspace(0.0, 1.0, size)
    knots = np.concatenate([[0.0] * (p + 1), x[1:-1], [1.0] * (p + 1)])
    inner = size - 2
    r = np.arange(inner)
    ders = basis_values(knots, p, p + 1 + r, x[1:-1])[:, :p]
    col = r[:, None] + 1 + np.arange(p)[None, :]
    unknown = (col >= k + 1) & (col < k + 1 + inner)
    inverse = solve_banded(np.where(unknown, ders, 0.0), k, np.eye(inner))
    for array in (ders, col, inverse):
        array.setflags(write=False)
    return ders, col, inverse


@functools.lru_cache(maxsize=None)
def _edge_rows(size, k):
    """The rows of the interior system of ``size`` sites that touch an end pole: the first k
    and the last k (np.r_ costs ~40 us a call)."""
    rows = np.concatenate([np.arange(min(k, size - 2)), np.arange(max(k, size - 2 - k), size - 2)])
    rows.setflags(write=False)
    return rows


@functools.lru_cache(maxsize=None)
def _uniform_end_weights(count, top):
    """Weights (top, count): row r - 1 gives the r-th Taylor coefficient at 0 of the polynomial
    through ``count`` equally spaced points of [0, 1] (as :func:`_taylor_coefficients`) from
    their values."""
    weights = _taylor_coefficients(np.linspace(0.0, 1.0, count), np.eye(count))[1:top + 1]
    weights.setflags(write=False)
    return weights


def _product(a, b):
    """a @ b in row blocks small enough for OpenBLAS to stay on one thread (see :meth:`PolyCurve._sum`)."""
    block = max(1, _GEMM_SINGLE // max(1, a.shape[1] * b.shape[1]))
    if block >= a.shape[0]:
        return a @ b
    return np.concatenate([a[i:i + block] @ b for i in range(0, a.shape[0], block)])
