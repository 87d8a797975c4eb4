"""Arc length and its inverse on a chain of B-spline curves (the trajectory, thesis III.1.2.3).

The thesis measures arc length by recursive bisection with a flatness test and inverts it by
bisection. GenCone keeps the recursive idea but integrates |C'(t)| with adaptive
Gauss-Legendre quadrature (the error falls like h^16 instead of h^2 for a chord), and inverts
it by a quintic Hermite interpolant of t(s) whose derivatives are exact (dt/ds = 1/|C'|),
refined until it is within 1e-11 L, so t = arclength^-1(x L) costs one polynomial evaluation
(a safeguarded Newton iteration takes over where the speed vanishes).
"""

import functools

import numpy as np

from .bspline import Nurbs, PolyCurve
from .errors import TrajectoryError, ZeroLengthError
from .linalg import clip, cross, norm, unit

_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)
_GL_X = 0.5 * (_GL_X + 1.0)
_GL_W = 0.5 * _GL_W


def _speed(curve, t):
    if isinstance(curve, PolyCurve):
        return norm(curve.derivative(t, 1))
    return norm(curve.evaluate(t, 1)[1])


def _gauss(curve, a, b):
    """8-point Gauss-Legendre integral of |C'| over each interval [a_i, b_i]."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    h = b - a
    nodes = a[:, None] + h[:, None] * _GL_X[None, :]
    speed = _speed(curve, nodes.ravel()).reshape(nodes.shape)
    return h * (speed @ _GL_W)


#: Coefficients of x^0 .. x^5 (columns) of the quintic Hermite basis (rows): the values at 0
#: and 1, the first and the second derivatives, in the order of :func:`_quintic` below.
_HERMITE = np.array([
    [1.0, 0.0, 0.0, -10.0, 15.0, -6.0],  # value at 0
    [0.0, 1.0, 0.0, -6.0, 8.0, -3.0],  # first derivative at 0
    [0.0, 0.0, 0.5, -1.5, 1.5, -0.5],  # second derivative at 0
    [0.0, 0.0, 0.0, 10.0, -15.0, 6.0],  # value at 1
    [0.0, 0.0, 0.0, -4.0, 7.0, -3.0],  # first derivative at 1
    [0.0, 0.0, 0.0, 0.5, -1.0, 0.5],  # second derivative at 1
])


def _quintic(piece):
    """Coefficients (n, 6) in x = ds / length of the quintic Hermite of t(s) on each interval
    of a table (its ends' t, dt/ds and d2t/ds2)."""
    a, b, ell, tp0, tpp0, tp1, tpp1 = piece[:7]
    ell2 = ell * ell
    return np.stack([a, ell * tp0, ell2 * tpp0, b, ell * tp1, ell2 * tpp1], axis=1) @ _HERMITE


def _hermite(coef, lengths, j, ds):
    """t at arc length ``ds`` past the start of interval j of a table (its :func:`_quintic`
    coefficients and lengths): Horner's rule in x = ds / length, clipped to [0, 1]."""
    ell = lengths[j]
    with np.errstate(divide="ignore", invalid="ignore"):
        x = np.where(ell > 0, clip(ds / np.where(ell > 0, ell, 1.0), 0.0, 1.0), 0.0)
    c = coef[j]
    t = c[:, 5] * x + c[:, 4]
    for k in (3, 2, 1, 0):
        t = t * x + c[:, k]
    return t


@functools.lru_cache(maxsize=None)
def _start_steps(degree):
    """np.linspace(0, 1, 3 (degree + 1) + 1): where :class:`ArcLength` cuts a knot span first."""
    steps = np.linspace(0.0, 1.0, 3 * (degree + 1) + 1)
    steps.setflags(write=False)
    return steps


#: Where :class:`ArcLength` evaluates the speed on an interval [a, a + h], as a + h x: the
#: Gauss nodes of its halves, of itself, of [a, q1] and of [mid, q3], then q1, q3 and mid; and
#: the widths of those five Gauss intervals in h
_TABLE_POINTS = np.concatenate([0.5 * _GL_X, 0.5 + 0.5 * _GL_X, _GL_X, 0.25 * _GL_X, 0.5 + 0.25 * _GL_X,
                                [0.25, 0.75, 0.5]])
_TABLE_WIDTHS = np.array([0.5, 0.5, 1.0, 0.25, 0.25])

#: 16 points a knot span for :meth:`Path.turning`
_TURNING_STEPS = np.linspace(0.0, 1.0, 17)[:-1]


class ArcLength:
    """Arc-length table of one curve: intervals on which 8-point Gauss-Legendre is converged."""

    def __init__(self, curve, rtol=1e-12, depth=40, inverse_tol=1e-11, _table=None):
        """Adaptive table: an interval is kept when 8-point Gauss-Legendre on it agrees with the
        sum over its halves to ``rtol`` and the quintic Hermite of t(s) built from its ends
        (dt/ds = 1/|C'|, d2t/ds2 = -(C'.C'')/|C'|^4, exact) is within ``inverse_tol`` L at its
        quarter points;
        otherwise it is halved. Inversion is then one polynomial evaluation; intervals that
        touch a point of zero speed (where dt/ds is infinite) are inverted by Newton's method.
        """
        curve = curve if isinstance(curve, PolyCurve) else PolyCurve(curve)
        self.curve = curve
        if _table is not None:
            self._set_table(_table)
            return
        # start from 3 (degree + 1) pieces per knot span: a polynomial span of degree p turns at
        # most ~p times, and three pieces a turn converge in one or two levels (degree + 1
        # pieces took three or four: 6.9 -> 4.4 ms on bench_tube's helix, measured under load)
        steps = _start_steps(curve.degree)
        a = (curve.a[:, None] + curve.h[:, None] * steps[None, :-1]).ravel()
        b = np.concatenate([a[1:], curve.b[-1:]])
        total = vmax = None  # from the first level's own evaluations (below)
        done = []
        for level in range(depth + 1):
            # one evaluation per level: Gauss nodes of [a, mid], [mid, b], [a, b], [a, q1] and
            # [mid, q3], the speeds at q1 and q3 and the derivatives at both ends
            n = len(a)
            h = b - a
            mid, q1, q3 = a + 0.5 * h, a + 0.25 * h, a + 0.75 * h
            # the points of each interval together, intervals in order (a is sorted): their
            # knot spans come in order, one stacked product over the spans (PolyCurve._sum)
            speeds = _speed(curve, (a[:, None] + h[:, None] * _TABLE_POINTS[None, :]).ravel()).reshape(n, -1)
            integrals = (speeds[:, :-3].reshape(n, 5, -1) @ _GL_W) * (h[:, None] * _TABLE_WIDTHS[None, :])
            left, right, whole, s1_part, s3_part = integrals.T
            speed_all = speeds.max(initial=0.0)
            speed_at = speeds[:, -3:].T  # at q1, q3 and mid
            lengths = left + right
            ends = curve.evaluate(np.concatenate([a, b]), 2, left=np.arange(2 * n) >= n)  # b from the left
            speed = norm(ends[1])
            if level == 0:
                total = float(np.sum(lengths))
                vmax = max(float(speed_all), float(speed.max(initial=0.0)), 1e-300)
            converged = np.abs(lengths - whole) <= rtol * np.maximum(lengths, total * 1e-3) + 1e-300
            ok = speed > 1e-9 * vmax
            safe = np.where(ok, speed, 1.0)
            tp = np.where(ok, 1.0 / safe, 0.0).reshape(2, -1)
            tpp = np.where(ok, -np.sum(ends[1] * ends[2], axis=-1) / safe ** 4, 0.0).reshape(2, -1)
            newton = ~(ok[:n] & ok[n:]) | (lengths <= 0)
            piece = (a, b, lengths, tp[0], tpp[0], tp[1], tpp[1], newton)
            # check at 1/4, 1/2 and 3/4: the leading error term, x^3 (1 - x)^3, peaks at the
            # midpoint (2.4x its value at the quarters), and the midpoint alone misses the odd part
            j = np.concatenate([np.arange(n)] * 3)  # (np.tile: 5x the cost)
            coef = _quintic(piece)
            t_at = _hermite(coef, lengths, j, np.concatenate([s1_part, left + s3_part, left])).reshape(3, n)
            err = np.abs(t_at - np.stack([q1, q3, mid])) * speed_at
            err = err.max(axis=0)
            bad = ~converged | ((err > inverse_tol * max(total, 1e-300)) & ~newton)
            if level == depth:
                bad[:] = False
            if not np.any(bad):
                if not done:  # all converged at the first level: the table as it is, in order
                    self._set_table(piece, coef)
                    return
                done.append(piece)
                break
            done.append(tuple(x[~bad] for x in piece))
            a, b = np.stack([a[bad], mid[bad]], axis=1).ravel(), np.stack([mid[bad], b[bad]], axis=1).ravel()
        table = [np.concatenate(column) for column in zip(*done)]
        order = np.argsort(table[0])
        self._set_table(tuple(column[order] for column in table))

    def _set_table(self, piece, coef=None):
        self._piece = piece
        self._coef = _quintic(piece) if coef is None else coef
        self.a, self.b, self.lengths = self._piece[0], self._piece[1], self._piece[2]
        self._newton = self._piece[7]
        self.cumulative = np.concatenate([[0.0], np.cumsum(self.lengths)])
        self.length = float(self.cumulative[-1])

    def restricted(self, piece):
        """The table of ``piece`` (a :class:`PolyCurve` of a part of this curve cut at knots,
        :meth:`PolyCurve.restricted`): its intervals are ours, since every interval lies in
        one knot span, so nothing is integrated again (the accuracy is the whole curve's,
        relative to its length)."""
        lo, hi = piece.domain
        tol = 1e-12 * max(1.0, abs(lo), abs(hi))
        keep = (self.a >= lo - tol) & (self.b <= hi + tol)
        out = ArcLength.__new__(ArcLength)
        out.curve = piece
        out._set_table(tuple(column[keep] for column in self._piece), self._coef[keep])
        return out

    def length_at(self, t):
        """Arc length from the start of the curve to parameter ``t``."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        j = clip(np.searchsorted(self.a, t, side="right") - 1, 0, len(self.a) - 1)
        return self.cumulative[j] + _gauss(self.curve, self.a[j], clip(t, self.a[j], self.b[j]))

    def parameter_at(self, s, iterations=30):
        """Parameter t where the arc length from the start equals ``s`` (vectorised)."""
        s = clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, self.length)
        j = clip(np.searchsorted(self.cumulative, s, side="right") - 1, 0, len(self.a) - 1)
        target = s - self.cumulative[j]
        t = _hermite(self._coef, self.lengths, j, target)
        hard = np.nonzero(self._newton[j])[0]
        if len(hard):
            t[hard] = self._newton_solve(j[hard], target[hard], t[hard], iterations)
        return t

    def _newton_solve(self, j, target, t, iterations):
        """Safeguarded Newton on the arc length, for intervals touching a zero of the speed."""
        lo, hi = self.a[j].copy(), self.b[j].copy()
        t = clip(t, lo, hi)
        scale = max(self.length, 1e-300)
        active = np.ones(len(t), dtype=bool)
        for _ in range(iterations):
            idx = np.nonzero(active)[0]
            if len(idx) == 0:
                break
            ti = t[idx]
            f = _gauss(self.curve, self.a[j[idx]], ti) - target[idx]
            # keep the bracket: the arc length increases with t
            hi[idx] = np.where(f > 0, ti, hi[idx])
            lo[idx] = np.where(f <= 0, ti, lo[idx])
            speed = _speed(self.curve, ti)
            with np.errstate(divide="ignore", invalid="ignore"):
                step = np.where(speed > 0, f / speed, np.inf)
            new = ti - step
            outside = ~np.isfinite(new) | (new <= lo[idx]) | (new >= hi[idx])
            new = np.where(outside, 0.5 * (lo[idx] + hi[idx]), new)
            converged = (np.abs(f) <= 1e-13 * scale) | (hi[idx] - lo[idx] <= 1e-15 * (1.0 + np.abs(ti)))
            t[idx] = np.where(converged, ti, new)
            active[idx[converged]] = False
        return t


def unit_tangent(d, left=False, scale=None):
    """Unit tangents from curve derivatives d = (C, C', C'', ...) (thesis VIII).

    Where C' vanishes (a tripled control point, an over-parametrised curve), the tangent is the
    direction of the first derivative C^(k) that does not, which is the limit of C'/|C'| there:
    C'(t) ~ C^(k)(t0) (t - t0)^(k-1), so seen from the left (``left``: True, or one flag per
    point) its sign is (-1)^(k-1).
    ``scale`` is (typical |C'|, typical knot span) of the curve (PolyCurve.scales): C^(k) counts
    as vanishing below 1e-9 |C'| span^(1-k). By default the largest |C'| in d and a span of 1.
    """
    speed = norm(d[1], keepdims=True)
    if scale is None:
        scale = (max(float(speed.max(initial=0.0)), 1e-300), 1.0)
    typical, span = scale
    tangent = d[1] / np.where(speed > 0, speed, 1.0)  # unit(d[1]), its norm taken once
    weak = speed[..., 0] <= 1e-9 * typical
    for k in range(2, len(d)):
        if not weak.any():
            break
        alt = norm(d[k]) > 1e-9 * typical * span ** (1 - k)
        fix = weak & alt
        if isinstance(left, np.ndarray):  # one flag per point
            sign = np.where(left[fix], (-1.0) ** (k - 1), 1.0)[:, None]
        else:
            sign = (-1.0) ** (k - 1) if left else 1.0
        tangent[fix] = sign * unit(d[k][fix])
        weak = weak & ~alt
    return tangent


def torsion(d):
    """Torsion (C' x C'') . C''' / |C' x C''|^2 from the derivatives d = (C, C', C'', C''')
    (NaN where C' and C'' are parallel)."""
    b = cross(d[1], d[2])
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.sum(b * d[3], axis=-1) / np.sum(b * b, axis=-1)


def _geometric_derivatives(d, order, left=False, scale=None):
    """Unit tangent T, curvature vector dT/ds and (order 3) its derivative d2T/ds2, from the
    parameter derivatives d = (C, C', C'', C''') (three primes: the third derivative)."""
    c1, c2, c3 = d[1], d[2], d[3]
    v = norm(c1, keepdims=True)
    t = unit_tangent(d, left, scale)
    along = np.sum(c2 * t, axis=-1, keepdims=True)  # dv/dt
    with np.errstate(divide="ignore", invalid="ignore"):  # undefined (NaN) where the curve stops
        k = (c2 - along * t) / v ** 2
        out = [t, k]
        if order >= 3:
            dt = v * k  # dT/dt
            dk_dt = (c3 - np.sum(c3 * t, axis=-1, keepdims=True) * t - np.sum(c2 * dt, axis=-1, keepdims=True) * t
                     - along * dt) / v ** 2 - 2 * (c2 - along * t) * along / v ** 3
            out.append(dk_dt / v)
    return out[: order + 1]


def _both_sides(fast, t, order):
    """(left, right): :func:`_geometric_derivatives` up to ``order`` of the PolyCurve ``fast``
    at ``t``, seen from the left and from the right (both limits in one evaluation)."""
    m = len(t)
    sides = np.arange(2 * m) < m
    both = _geometric_derivatives(fast.evaluate(np.concatenate([t, t]), 3, left=sides), order, sides, fast.scales)
    return [x[:m] for x in both], [x[m:] for x in both]


def split_at_weak_knots(curve, rtol=1e-7):
    """The curve cut at its interior knots where it is not G2: a corner (the tangent turns, as at
    a tripled control point, thesis III.2.4.3), or a jump of the curvature vector (a G1 join,
    as in FreeCAD's helix). Each piece is then smooth, and the path treats the cuts as vertices
    (miters at corners, continuous frames at the others). Rational circles, whose double knots
    are smooth, are left whole. Returns the pieces as :class:`PolyCurve` (``.curve`` is the
    :class:`Nurbs`), sharing the whole curve's span polynomials."""
    return _split_at_weak_knots(curve, rtol)[1]


def _split_at_weak_knots(curve, rtol=1e-7):
    """(PolyCurve of the whole curve, its pieces): :func:`split_at_weak_knots`."""
    fast = PolyCurve(curve)
    return fast, _weak_pieces(curve, fast, rtol)


def _weak_pieces(curve, fast, rtol):
    lo, hi = curve.domain
    knots, counts = curve.distinct_knots()
    inner = (knots > lo) & (knots < hi)
    if not np.any(inner):
        return [fast]
    # a knot of low continuity, or one where the curve stops (C' = 0: a tripled control point)
    speed = norm(fast.evaluate(knots[inner], 1)[1])
    stops = np.zeros(len(knots), dtype=bool)
    stops[inner] = speed <= 1e-9 * fast.scales[0]
    candidates = knots[inner & ((counts > curve.degree - 2) | stops)]
    if len(candidates) == 0:
        return [fast]
    left, right = _both_sides(fast, candidates, 2)
    size = max(float(np.ptp(curve.poles, axis=0).max()), 1e-300)
    weak = norm(left[0] - right[0]) > rtol
    kappa = np.maximum(norm(left[1]), 1.0 / size)
    weak |= norm(left[1] - right[1]) > rtol * kappa
    if not np.any(weak):
        return [fast]
    pieces = []
    rest = curve
    for u in candidates[weak]:
        head, rest = rest.split(float(u))
        pieces.append(head)
    pieces.append(rest)
    return [fast.restricted(piece) for piece in pieces]


class Path:
    """A trajectory: curves joined end to end, parametrised by arc length s in [0, L].

    ``curves`` are :class:`Nurbs` oriented along the path (the end of one is the start of the
    next). Works in any dimension, so 2D profile curves use it too.
    """

    def __init__(self, curves, join_tol=1e-7, accuracy=1e-11):
        """``accuracy``: how close (relative to L) s -> t must be to the true arc length. The
        trajectory needs it exact; a section edge only needs a smooth parametrisation near arc
        length (its interpolation is checked against exact points), so it takes less."""
        fast, tables = [], []
        for c in curves:
            whole, pieces = _split_at_weak_knots(c)
            table = ArcLength(whole, rtol=min(1e-12, accuracy * 0.1), inverse_tol=accuracy)
            # a curve cut at weak knots: one table for all its pieces (FreeCAD's helix: half the work)
            tables += [table] if len(pieces) == 1 else [table.restricted(piece) for piece in pieces]
            fast += pieces
        if not fast:
            raise TrajectoryError("the trajectory has no edge")
        curves = [f.curve for f in fast]
        keep = [i for i, tb in enumerate(tables) if tb.length > join_tol]
        if not keep:
            raise ZeroLengthError(
                "the trajectory has zero length: draw a line or curve that is longer than %g mm" % join_tol
            )
        self.curves = [curves[i] for i in keep]
        self.tables = [tables[i] for i in keep]
        self.fast = [tb.curve for tb in self.tables]
        lengths = np.array([tb.length for tb in self.tables])
        self.offsets = np.concatenate([[0.0], np.cumsum(lengths)])
        self.length = float(self.offsets[-1])
        self.join_tol = join_tol
        # the ends: end poles of clamped curves, else by the span polynomials
        ends = [f.curve.ends() if f.curve.clamped else
                (f.evaluate(np.array([f.domain[0]]))[0, 0], f.evaluate(np.array([f.domain[1]]), left=True)[0, 0])
                for f in self.fast]
        firsts, lasts = [e[0] for e in ends], [e[1] for e in ends]
        for i in range(len(self.curves) - 1):
            gap = np.linalg.norm(lasts[i] - firsts[i + 1])
            if gap > join_tol * max(1.0, self.length) * 10:
                raise TrajectoryError(
                    "the trajectory is not connected: a gap of %.3g mm follows edge %d (s=%.6g mm); "
                    "join the edges end to end" % (gap, i + 1, self.offsets[i + 1])
                )
        self.closed = bool(np.linalg.norm(lasts[-1] - firsts[0]) <= join_tol * max(1.0, self.length) * 10)

    @property
    def joints(self):
        """Arc lengths of the interior vertices between consecutive curves."""
        return self.offsets[1:-1].copy()

    @property
    def breaks(self):
        """Arc lengths where the path is less than C2 (see :meth:`breaks_below`)."""
        return self.breaks_below(2)

    def breaks_below(self, order):
        """Arc lengths of the joints between curves and of the interior knots where a curve is
        less than G^order (its tangent, curvature vector or, for order 3, the curvature
        vector's derivative along s differ on the two sides).

        Positions need G2 (FreeCAD's helix has C1 knots where the curvature jumps); the Frenet
        frame, which depends on the curvature, needs G3: at the knots of a cubic B-spline it is
        only C0. Knot multiplicities only tell where to look: a rational circle has double knots
        and is smooth at all of them.
        """
        out = list(self.joints)
        for i, knots in self.weak_knots(order):
            out += list(self.arc_length_of(i, knots))
        return np.array(sorted(out))

    def weak_knots(self, order):
        """[(curve index, knots)]: the interior knots of each curve where it is less than
        G^order (see :meth:`breaks_below`; the joints between curves are not included).
        Computed once per order (the path does not change)."""
        cache = self.__dict__.setdefault("_weak_knots", {})
        if order not in cache:
            cache[order] = self._find_weak_knots(order)
        return cache[order]

    def _find_weak_knots(self, order):
        out = []
        for i, curve in enumerate(self.curves):
            lo, hi = curve.domain
            knots, counts = curve.distinct_knots()
            candidates = knots[(knots > lo) & (knots < hi) & (counts > curve.degree - order)]
            if len(candidates) == 0:
                continue
            fast = self.fast[i]
            left, right = _both_sides(fast, candidates, order)
            scale = [1.0] + [self.length ** -k for k in range(1, order + 1)]
            weak = np.zeros(len(candidates), dtype=bool)
            for k, (l, r) in enumerate(zip(left, right)):
                size = np.maximum(norm(l), scale[k])
                weak |= norm(l - r) > 1e-7 * size
            if np.any(weak):
                out.append((i, candidates[weak]))
        return out

    def locate(self, s):
        """(curve index, curve parameter) of each arc length ``s``."""
        s = clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, self.length)
        if len(self.tables) == 1:  # one curve: no split by curve (the B-spline spines)
            return np.zeros(len(s), dtype=np.intp), self.tables[0].parameter_at(s)
        idx = clip(np.searchsorted(self.offsets, s, side="right") - 1, 0, len(self.curves) - 1)
        t = np.empty_like(s)
        for i in np.unique(idx):
            m = idx == i
            t[m] = self.tables[i].parameter_at(s[m] - self.offsets[i])
        return idx, t

    def evaluate(self, s, nd=0):
        """Point and derivatives with respect to each curve's own parameter at arc lengths ``s``.

        Returns (nd + 1, m, dim). Derivatives are those of the underlying curve (not of s),
        which is what the Frenet formulas need; the unit tangent is d[1] / |d[1]|.
        """
        return self.locate_evaluate(s, nd)[2]

    def locate_evaluate(self, s, nd=0):
        """(curve index, parameter, derivatives) at arc lengths ``s``: one inversion for all."""
        idx, t = self.locate(s)
        if len(self.fast) == 1:
            return idx, t, self.fast[0].evaluate(t, nd)
        out = np.empty((nd + 1, len(t), self.curves[0].dim))
        for i in np.unique(idx):
            m = idx == i
            out[:, m, :] = self.fast[i].evaluate(t[m], nd)
        return idx, t, out

    def point(self, s):
        return self.evaluate(s)[0]

    def arc_length_of(self, index, t):
        """Arc length s of parameter ``t`` on curve ``index``."""
        return self.offsets[index] + self.tables[index].length_at(t)

    def turning(self, s):
        """How far the Frenet frame has turned from s = 0 to arc length ``s``: the integral of
        sqrt(kappa^2 + tau^2) ds (the Darboux vector's length), in radians, by the trapezoid
        rule on 16 points per knot span (a guide for sampling, not a measure: straight stretches
        and inflections count what the curvature and torsion say there)."""
        if "_turning" not in self.__dict__:
            steps = _TURNING_STEPS
            ts, derivs, curve_of = [], [], []
            for i, curve in enumerate(self.fast):  # 16 points a span and the end, all curves at once below
                t = np.concatenate([(curve.a[:, None] + curve.h[:, None] * steps).ravel(), curve.b[-1:]])
                ts.append(t)
                derivs.append(curve.evaluate(t, 3))
                curve_of.append(np.full(len(t), i))
            t, d, curve_of = np.concatenate(ts), np.concatenate(derivs, axis=1), np.concatenate(curve_of)
            b = cross(d[1], d[2])
            speed = norm(d[1])
            with np.errstate(divide="ignore", invalid="ignore"):
                kappa = norm(b) / speed ** 3
                tau = torsion(d)
            kappa = np.where(np.isfinite(kappa), kappa, 0.0)
            # the torsion grows without bound near an inflection, where the curve is nearly
            # straight: it counts for at most ten times the curvature elsewhere (on its curve)
            top = 10.0 * np.maximum.reduceat(kappa, np.searchsorted(curve_of, np.arange(len(self.fast))))[curve_of]
            tau = clip(np.where(np.isfinite(tau), tau, 0.0), -top, top)
            rate = np.hypot(kappa, tau) * speed  # per unit t
            same = curve_of[1:] == curve_of[:-1]  # intervals within one curve
            dt = np.diff(t)
            steps_a = np.where(same, 0.5 * (rate[1:] + rate[:-1]) * dt, 0.0)
            steps_s = np.where(same, 0.5 * (speed[1:] + speed[:-1]) * dt, 0.0)
            # each curve's trapezoid lengths scaled to its table's length
            per_curve = np.bincount(curve_of[1:][same], steps_s[same], minlength=len(self.fast))
            lengths = np.array([tb.length for tb in self.tables])
            steps_s *= (lengths / np.maximum(per_curve, 1e-300))[curve_of[1:]]
            keep = np.concatenate([[True], same])  # a curve's first point is the last one's end
            table_s = np.concatenate([[0.0], np.cumsum(steps_s)])[keep]
            table_a = np.concatenate([[0.0], np.cumsum(steps_a)])[keep]
            self.__dict__["_turning"] = (table_s, table_a)
        table_s, table_a = self.__dict__["_turning"]
        return np.interp(s, table_s, table_a)


class CircularArc:
    """A curve that is exactly an arc of a circle, by arc length: ``point(s)``, ``length``.

    OCC hands circles and arcs over as rational quadratic B-splines, whose parameter is not
    proportional to the angle; their arc length is r times the angle, so nothing needs the
    numerical arc-length table of :class:`Path` (which costs ~5 ms on a circle).
    """

    def __init__(self, center, e1, e2, radius, angle):
        self.center, self.e1, self.e2 = center, e1, e2
        self.radius, self.angle = float(radius), float(angle)
        self.length = self.radius * self.angle

    @classmethod
    def of(cls, curve, rtol=1e-12):
        """The arc ``curve`` is, or None: a rational quadratic whose points at 16 parameters per
        knot span lie on one circle within ``rtol`` of its radius, turning one way. Found once
        per curve (0.7 ms on a circle): the answer is kept on it."""
        found = curve.__dict__.get("_circular_arc")
        if found is None or found[0] not in (rtol, "exact"):
            found = curve.__dict__["_circular_arc"] = (rtol, cls._find(curve, rtol))
        return found[1]

    @classmethod
    def known(cls, curve, center, normal, radius, angle, rtol=1e-9):
        """Record that ``curve`` is an arc of the circle of ``center``, axis ``normal`` and
        ``radius``, over ``angle`` radians, as the caller knows from elsewhere (OCC's own
        geometry: the OCC adapter tells circles by their type), so :meth:`of` need not test it.
        Checked cheaply: the curve must be a rational quadratic whose end poles lie on the
        circle and whose start tangent is perpendicular to the radius and to the axis; else
        nothing is recorded and :meth:`of` tests it as any curve. Returns the arc or None."""
        if not (curve.rational and curve.degree == 2 and curve.dim == 3 and radius > 0 and 0 < angle <= 2 * np.pi + 1e-12):
            return None
        center = np.asarray(center, dtype=float)
        normal = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
        a, b = curve.poles[0], curve.poles[-1]
        tangent = curve.poles[1] - a
        size = np.linalg.norm(tangent)
        e1 = (a - center) / radius
        slack = rtol * max(1.0, radius)
        if not (size > 0 and abs(np.linalg.norm(a - center) - radius) <= slack
                and abs(np.linalg.norm(b - center) - radius) <= slack
                and abs(tangent @ e1) <= rtol * size and abs(tangent @ normal) <= rtol * size
                and abs(e1 @ normal) <= rtol):
            return None
        e2 = tangent / size
        arc = cls(center, e1, e2, radius, min(float(angle), 2 * np.pi))
        curve.__dict__["_circular_arc"] = ("exact", arc)
        return arc

    @classmethod
    def _find(cls, curve, rtol):
        if not (curve.rational and curve.degree == 2 and curve.dim == 3):
            return None
        lo, hi = curve.domain
        knots = np.unique(curve.knots)
        knots = knots[(knots >= lo) & (knots <= hi)]
        t = np.unique(np.concatenate([np.linspace(a, b, 17) for a, b in zip(knots[:-1], knots[1:])]))
        d = curve.evaluate(t, 1)
        x = d[0]
        a, b, c = x[0], x[len(x) // 3], x[(2 * len(x)) // 3]
        normal = cross(b - a, c - a)
        if not np.linalg.norm(normal) > 0:
            return None
        normal = normal / np.linalg.norm(normal)
        # circumcentre of a, b, c
        ab, ac = b - a, c - a
        center = a + (np.dot(ac, ac) * cross(normal, ab) - np.dot(ab, ab) * cross(normal, ac)) / (
            2.0 * np.dot(cross(ab, ac), normal))
        rel = x - center
        radius = float(np.linalg.norm(rel[0]))
        if not radius > 0:
            return None
        if np.max(np.abs(np.linalg.norm(rel, axis=1) - radius)) > rtol * radius * 100 or \
                np.max(np.abs(rel @ normal)) > rtol * radius * 100:
            return None
        e1 = rel[0] / radius
        e2 = d[1][0] - np.dot(d[1][0], e1) * e1 - np.dot(d[1][0], normal) * normal
        if not np.linalg.norm(e2) > 0:
            return None
        e2 = e2 / np.linalg.norm(e2)
        steps = np.arctan2(cross(rel[:-1], rel[1:]) @ cross(e1, e2), np.sum(rel[:-1] * rel[1:], axis=1))
        if np.any(steps <= 0) or np.any(steps > np.pi / 2):
            return None
        return cls(center, e1, e2, radius, float(np.sum(steps)))

    def point(self, s):
        theta = np.atleast_1d(np.asarray(s, dtype=float)) / self.radius
        return self.center + self.radius * (np.cos(theta)[:, None] * self.e1 + np.sin(theta)[:, None] * self.e2)


def nurbs_line(a, b):
    """The straight segment from a to b as a degree-1 B-spline."""
    return Nurbs(1, [0.0, 0.0, 1.0, 1.0], np.array([a, b], dtype=float))
