"""Adaptive interpolation of a function known exactly: sample until a tolerance holds.

Used in both directions of the cone surface: along the section (v) and along the profile (u).
The function is sampled, interpolated by a B-spline of odd degree with knots at the samples
(thesis Annexe 2's systems, generalised; O(n)), and compared with its exact value at the
midpoint of every interval; intervals that miss the tolerance are split into as many pieces as
the h^(degree+1) error law of the interpolation asks for. Several segments (the faces of one
cone) are refined together, so the exact function is evaluated once per round for all of them.
"""

import functools

import numpy as np

from .bspline import basis_values, equally_spaced, evaluate_poles, spline_interpolation, spline_interpolations
from .errors import InputError
from .linalg import clip, cross, norm

MAX_SAMPLES = 20000

#: The interpolation error is measured at the midpoint of each interval; between midpoints it
#: can be a little larger (dense checks of rings and helices found up to 1.11 times the
#: midpoint value), so the estimate used against the tolerance is the midpoint error times this.
MIDPOINT_MARGIN = 1.25


def _norm_error(approx, exact):
    diff = approx - exact
    if diff.ndim == 2:
        return norm(diff)
    return norm(diff).reshape(len(diff), -1).max(axis=1)


def _too_hard(what, tol, err, where, reason):
    return InputError(
        "%s cannot reach Tolerance=%g mm: %s (still %.3g mm off near parameter %.6g); "
        "increase Tolerance or smooth the input there" % (what, tol, reason, err, where)
    )


def _too_hard_at(what, tol, angle, seg, err, mids, i, reason):
    """:func:`_too_hard` for interval ``i`` of ``seg``: about the distance where it misses
    Tolerance, else about the normals (the angle criterion's AngularTolerance)."""
    if err[i] > tol or angle is None:
        return _too_hard(what, tol, err[i], mids[i], reason)
    return InputError(
        "%s cannot reach AngularTolerance=%g rad: %s (its normals still %.3g rad off near parameter %.6g); "
        "increase AngularTolerance or smooth the input there" % (what, angle[0], reason, seg.held[i], mids[i])
    )


def central_difference(fn, x, lo, hi, periodic=False, step=1e-6):
    """Derivatives of ``fn`` (values (m, ...)) at ``x`` in [lo, hi] by differences of a step
    ``step`` (hi - lo): central inside, second-order one-sided within a step of an end (unless
    ``periodic``), from the three points one, two and three steps inside and not from ``x``
    itself: at an end that is a joint of the trajectory, p L lands on either curve by rounding,
    and the other curve's point, nanometres off, over a step of 1e-6 of the interval gave an end
    derivative 6e-5 off that no sampling could correct (FreeCAD's 64-turn helix). Truncation
    (step w)^2 / 6 relative (11/6 one-sided) for a function turning w radians per unit, rounding
    eps / step: both far below the 1e-4 rad the angles are judged against."""
    x = np.asarray(x, dtype=float)
    lo = np.broadcast_to(np.asarray(lo, dtype=float), x.shape)
    hi = np.broadcast_to(np.asarray(hi, dtype=float), x.shape)
    h = step * (hi - lo)
    back = np.zeros(len(x), dtype=bool) if periodic else x + h > hi
    ahead = np.zeros(len(x), dtype=bool) if periodic else x - h < lo
    ahead &= ~back
    side = back | ahead
    c, e, hc, he = x[~side], x[side], h[~side], h[side]
    direction = np.where(back[side], -1.0, 1.0)
    # central: f(x + h) - f(x - h) over 2h; one-sided: -5 f(x +- h) + 8 f(x +- 2h) - 3 f(x +- 3h)
    # over +-2h (exact for quadratics)
    points = np.concatenate([c + hc, c - hc, e + direction * he, e + 2 * direction * he, e + 3 * direction * he])
    if periodic:  # every difference is central then (k = 0): wrap both neighbours into the period
        base, width = np.tile(lo, 2), np.tile(hi - lo, 2)
        points = base + np.mod(points - base, width)
    v = fn(points)
    m, k = len(c), len(e)
    out = np.empty((len(x),) + v.shape[1:])
    shape = (-1,) + (1,) * (v.ndim - 1)
    out[~side] = (v[:m] - v[m:2 * m]) / (2.0 * hc.reshape(shape))
    if k:
        f1, f2, f3 = v[2 * m:2 * m + k], v[2 * m + k:2 * m + 2 * k], v[2 * m + 2 * k:]
        one = (-5.0 * f1 + 8.0 * f2 - 3.0 * f3) / (2.0 * he.reshape(shape))
        out[side] = one * direction.reshape(shape)
    return out


def tangent_angles(fn, lo, hi, periodic, degree=5):
    """The estimate of :func:`adaptive_segments`' angle criterion for a curve (or several at
    once: ``fn(u)`` (m, ..., dim)) on [lo, hi], interpolated with ``degree``: how far the
    interpolant's tangents can be off the exact curve's at the nearest exact point, per
    interval, the largest over the trailing points.

    At the sites the interpolant meets the exact curve and its tangent errs most: the angle
    between the two (the exact one by differences of ``fn``). Between them the interpolant is
    off by the midpoint's error e, which slides the nearest exact point along a curve turning
    kappa radians a unit of length: kappa e more (kappa of the interpolant at the sites, a
    close estimate of the curve's). Per interval: the larger of its sites' angle, plus kappa e
    at its midpoint, times the midpoint margin."""
    def estimate(ready):
        return [one(*args) for args in ready]

    def one(params, knots, poles, values, mid_values, mid_approx):
        sites = params[:-1] if periodic else params
        exact = central_difference(fn, sites, lo, hi, periodic)
        _, spline, second = evaluate_poles(knots, degree, poles, sites, 2)
        c = np.sum(exact * spline, axis=-1)
        s = norm(cross(exact, spline))
        at = np.arctan2(s, c).reshape(len(sites), -1).max(axis=1)
        speed = norm(spline)
        curving = np.divide(norm(cross(spline, second)), speed ** 3, out=np.zeros_like(speed), where=speed > 0)
        curving = curving.reshape(len(sites), -1).max(axis=1)
        if periodic:
            at = np.append(at, at[0])
            curving = np.append(curving, curving[0])
        off = norm(mid_approx - mid_values).reshape(len(params) - 1, -1).max(axis=1)
        return MIDPOINT_MARGIN * (np.maximum(at[:-1], at[1:]) + np.maximum(curving[:-1], curving[1:]) * off)
    return estimate


class _Segment:
    def __init__(self, a, b, count, periodic):
        self.a, self.b, self.periodic = a, b, periodic
        self.params = np.linspace(a, b, count)
        self.values = None  # exact values at the sites
        self.mid_values = None  # exact values at the midpoints of the intervals
        self.result = None

    @property
    def sites(self):
        return self.params[:-1] if self.periodic else self.params

    @property
    def mids(self):
        return 0.5 * (self.params[:-1] + self.params[1:])


def adaptive_segments(fn, segments, tol, degree=5, periodic=False, counts=None, what="the cone", slopes=None,
                      probes=None, angle=None):
    """Interpolants of ``fn`` on each segment (a, b), within ``tol`` at every check point.

    ``fn(params)`` returns an array (m, ..., 3) of points; the error of a sample is the largest
    distance over its trailing points. ``periodic`` (one segment only) interpolates a closed
    function whose value at b equals the one at a.

    Returns one (params, knots, poles, error) per segment, ``error`` being the largest midpoint
    error times :data:`MIDPOINT_MARGIN` (an estimate of the maximum): ``params`` are the sample sites
    (for a periodic function including the period end b), ``knots`` and ``poles`` the B-spline
    (clamped, or unwrapped periodic). ``slopes``: per segment, None or the first derivatives
    (start, end) its interpolant takes at its ends (see :func:`spline_interpolation`); or, with
    ``probes`` (parameters), a function of ``fn`` at the probes that returns them: the probes
    are evaluated along with the first samples.

    ``angle``: (tolerance, estimate, found) to hold a second criterion, once a segment's
    positions hold: ``estimate([(params, knots, poles, values, mid_values, mid_approx), ...])``
    (the segments ready in a round, at once) returns per segment one error per interval (an
    angle: how far the interpolant's normals can be off), or a pair (held, reported) of such
    arrays when the bound it reports has a part the sampling does not hold; intervals over the
    tolerance are split
    as the h^degree law of a derivative's error asks, and ``found`` (a list) receives each
    segment's largest estimate when it is done.

    ``fn`` is called once per round, for every segment: the first time at the sites and the
    midpoints of their intervals, then at the new sites and the midpoints of the new intervals
    (an interval that was not split keeps its midpoint's value). Evaluating the cone costs
    about a millisecond per call whatever the number of points, so one call instead of one
    for the sites and one for the midpoints saves that much per round.
    """
    least = degree + 2 if periodic else 4
    counts = counts or [least] * len(segments)
    segs = [_Segment(a, b, max(int(n), least), periodic) for (a, b), n in zip(segments, counts)]
    extra = [] if probes is None else [np.asarray(probes, dtype=float)]
    values = fn(np.concatenate([s.sites for s in segs] + [s.mids for s in segs] + extra))
    if probes is not None:
        slopes = slopes(values[len(values) - len(extra[0]):])
    for seg, given in zip(segs, slopes or [None] * len(segs)):
        seg.slopes = given
    start = 0
    for seg in segs:
        seg.values = values[start:start + len(seg.sites)]
        start += len(seg.sites)
    for seg in segs:
        seg.mid_values = values[start:start + len(seg.params) - 1]
        start += len(seg.params) - 1
    active = list(segs)
    total = sum(len(s.params) for s in segs)
    while active:
        mids = [seg.mids for seg in active]
        if periodic:
            fits = [spline_interpolation(seg.params, seg.values, degree, True) for seg in active]
            approx = [evaluate_poles(kn, degree, po, m)[0] for (kn, po), m in zip(fits, mids)]
        else:  # all faces of the round at once (one banded solve, one evaluation)
            fits = spline_interpolations([seg.params for seg in active], [seg.values for seg in active], degree,
                                         [seg.slopes for seg in active] if slopes else None)
            approx = _at_midpoints(fits, degree)
        errors = [MIDPOINT_MARGIN * _norm_error(value, seg.mid_values) for seg, value in zip(active, approx)]
        overs = [err / tol for err in errors]
        if angle is not None:  # estimated once a segment's positions hold, all such segments at once
            ready = [k for k, over in enumerate(overs) if not np.any(over > 1.0)]
            if ready:
                found = angle[1]([(active[k].params, fits[k][0], fits[k][1], active[k].values, active[k].mid_values,
                                   approx[k]) for k in ready])
                for k, est in zip(ready, found):
                    # (held, reported): the part the sampling holds, and the bound it reports
                    held, reported = est if isinstance(est, tuple) else (est, est)
                    active[k].angle, active[k].held = reported, held
                    # in the position law's terms, so that the split counts below hold for both
                    overs[k] = np.maximum(overs[k], (held / angle[0]) ** ((degree + 1) / degree))
        still, plans = [], []
        for seg, (knots, poles), m, value, err, over in zip(active, fits, mids, approx, errors, overs):
            exact = seg.mid_values
            bad = np.nonzero(over > 1.0)[0]
            if len(bad) == 0:
                seg.result = (seg.params, knots, poles, float(err.max(initial=0.0)))
                continue
            worst = bad[np.argmax(over[bad])]
            if total > MAX_SAMPLES:
                raise _too_hard_at(what, tol, angle, seg, err, m, worst, "more than %d samples needed" % MAX_SAMPLES)
            widths = np.diff(seg.params)[bad]
            if widths.min() < 1e-9 * (segs[-1].b - segs[0].a):
                narrow = bad[np.argmin(widths)]
                raise _too_hard_at(what, tol, angle, seg, err, m, narrow, "the input is not smooth enough there")
            pieces = clip(np.ceil(1.25 * over[bad] ** (1.0 / (degree + 1))), 2, 16).astype(int)
            halves = pieces == 2  # a split in two reuses the midpoint already evaluated
            fresh = [seg.params[i] + (seg.params[i + 1] - seg.params[i]) * np.arange(1, k) / k
                     for i, k in zip(bad[~halves], pieces[~halves])]
            fresh = np.concatenate(fresh) if fresh else np.zeros(0)
            kept = np.ones(len(m), dtype=bool)
            kept[bad] = False
            new_mids = _merge(seg, m[bad[halves]], exact[bad[halves]], fresh, kept)
            still.append(seg)
            plans.append((fresh, new_mids, len(fresh) + int(np.count_nonzero(halves))))
        total += sum(added for _, _, added in plans)
        if still:
            values = fn(np.concatenate([f for f, _, _ in plans] + [nm for _, nm, _ in plans]))
            start = 0
            for seg, (fresh, _, _) in zip(still, plans):
                seg.values[seg.fresh_at] = values[start:start + len(fresh)]
                start += len(fresh)
            for seg, (_, new_mids, _) in zip(still, plans):
                seg.mid_values[seg.new_mid_at] = values[start:start + len(new_mids)]
                start += len(new_mids)
        active = still
    if angle is not None:
        angle[2][:] = [float(np.max(s.angle, initial=0.0)) for s in segs]
    return [s.result for s in segs]


def _at_midpoints(fits, degree):
    """Values of clamped interpolants (:func:`spline_interpolations`, knots at their sites) at
    the midpoints between their sites, all in one evaluation: the midpoint after site i lies in
    knot span degree + i, whose poles are i .. i + degree."""
    knots = np.concatenate([kn for kn, _ in fits])
    knot_off = np.concatenate([[0], np.cumsum([len(kn) for kn, _ in fits])])
    pole_off = np.concatenate([[0], np.cumsum([len(po) for _, po in fits])])
    trailing = fits[0][1].shape[1:]
    poles = np.concatenate([po.reshape(len(po), -1) for _, po in fits])
    sites = [kn[degree:len(kn) - degree] for kn, _ in fits]  # x_0 .. x_{n-1}
    seg = np.repeat(np.arange(len(fits)), [len(x) - 1 for x in sites])
    i = np.concatenate([np.arange(len(x) - 1) for x in sites])
    # equally spaced sites (a first round): the basis at their midpoints is known in advance
    known = [_uniform_midpoint_basis(len(x), degree) if equally_spaced(x) else None for x in sites]
    basis = np.empty((len(i), degree + 1))
    rest = np.concatenate([np.full(len(x) - 1, b is None) for x, b in zip(sites, known)])
    if np.any(rest):
        u = np.concatenate([0.5 * (x[:-1] + x[1:]) for x, b in zip(sites, known) if b is None])
        basis[rest] = basis_values(knots, degree, (knot_off[seg] + degree + i)[rest], u)
    for s, b in enumerate(known):
        if b is not None:
            basis[seg == s] = b
    idx = (pole_off[seg] + i)[:, None] + np.arange(degree + 1)[None, :]
    values = np.einsum("mj,mjf->mf", basis, poles[idx])
    counts = np.cumsum([0] + [len(x) - 1 for x in sites])
    return [values[a:b].reshape((b - a,) + trailing) for a, b in zip(counts[:-1], counts[1:])]


@functools.lru_cache(maxsize=128)
def _uniform_midpoint_basis(size, degree):
    """The non-zero basis functions at the midpoints between the sites linspace(0, 1, size) of
    a clamped interpolant with knots at its sites (size - 1, degree + 1): the same for any
    equally spaced sites (the basis is invariant under affine maps of the parameter)."""
    x = np.linspace(0.0, 1.0, size)
    knots = np.concatenate([[0.0] * (degree + 1), x[1:-1], [1.0] * (degree + 1)])
    basis = basis_values(knots, degree, degree + np.arange(size - 1), 0.5 * (x[:-1] + x[1:]))
    basis.setflags(write=False)
    return basis


def _merge(seg, reused_params, reused_values, fresh, kept):
    """Insert the new sites into ``seg``: ``reused`` ones (old midpoints, value known) and
    ``fresh`` ones (value still to come, placed at ``seg.fresh_at``). ``kept`` marks the old
    intervals that were not split: their midpoint values carry over; the midpoints of the new
    intervals are returned, their values to be placed at ``seg.new_mid_at``."""
    old_params, old_mid_values = seg.params, seg.mid_values
    sites = seg.sites
    merged = np.concatenate([sites, reused_params, fresh])
    order = np.argsort(merged, kind="stable")
    filler = np.zeros((len(fresh),) + seg.values.shape[1:])
    seg.values = np.concatenate([seg.values, reused_values, filler], axis=0)[order]
    seg.fresh_at = np.nonzero(order >= len(sites) + len(reused_params))[0]
    inner = merged[order]
    seg.params = np.concatenate([inner, [seg.b]]) if seg.periodic else inner
    # an interval is old when it starts at the start of a kept old interval (its end is then
    # the old end too: nothing was inserted into a kept interval)
    left = seg.params[:-1]
    old_left = old_params[:-1]
    at = clip(np.searchsorted(old_left, left), 0, len(old_left) - 1)
    old = (old_left[at] == left) & kept[at]
    mid_values = np.zeros((len(left),) + old_mid_values.shape[1:])
    mid_values[old] = old_mid_values[at[old]]
    seg.mid_values = mid_values
    seg.new_mid_at = np.nonzero(~old)[0]
    return seg.mids[seg.new_mid_at]


def adaptive_interpolation(fn, a, b, tol, degree=5, periodic=False, n0=8, what="the cone"):
    """:func:`adaptive_segments` on one segment [a, b]; returns its (params, knots, poles, error)."""
    return adaptive_segments(fn, [(a, b)], tol, degree, periodic, [n0], what)[0]


@functools.lru_cache(maxsize=None)
def _cardinal(degree):
    """Values of the uniform B-spline of ``degree`` (unit knot spacing) at the knots and at the
    midpoints of the spans it covers: (b, beta), b[m] on the knot m, beta[j] mid-span j."""
    knots = np.arange(-degree, 2 * degree + 2, dtype=float)
    b = basis_values(knots, degree, np.array([2 * degree]), np.array([degree], dtype=float))[0, :degree]
    beta = basis_values(knots, degree, np.array([2 * degree]), np.array([degree + 0.5]))[0]
    return b, beta


def circle_interpolation(arc, tol, degree=5, least=None, angle_tol=None):
    """A whole circle (a :class:`CircularArc` of 2 pi) as a periodic B-spline of ``degree`` by
    arc length, in closed form: the interpolant at n equally spaced samples, scaled about the
    centre so that its radius errs as much outwards as inwards, n the least whose error (times
    MIDPOINT_MARGIN) is within ``tol``.

    With equal spacing the collocation matrix is circulant (row i: b_m on pole i + m - k, b the
    B-spline's values at the knots, k = (degree - 1) / 2), and the samples c + r e^(i theta_j)
    are its eigenvector with eigenvalue lambda = sum_m b_m cos(2 pi (m - k) / n) (real: b is
    symmetric): the poles are the samples pushed out from the centre by 1 / lambda, with no
    system to solve. At the midpoint after sample j the interpolant is c + r e^(i theta_j)
    mu / lambda, mu = sum_j beta_j e^(i pi (2 j - 2 k - 1) / n) (beta: the values mid-span, real
    by symmetry), on the ray of the exact point. The radius is extreme at the samples (r) and
    at the midpoints (r mu / lambda); scaling by 2 lambda / (lambda + mu) puts them at equal
    distances on either side of r: the error is r |lambda - mu| / (lambda + mu), half the
    interpolant's, and the section's area and the cone's volume keep no bias from it.
    With ``angle_tol``, n is also the least whose tangents are within that angle of the
    circle's (:func:`circle_tangent_error`). Returns (params, knots, poles, error) as
    :func:`adaptive_interpolation` does for a periodic curve.
    """
    p, k = degree, (degree - 1) // 2
    b, beta = _cardinal(p)
    m_at, j_at = np.arange(p) - k, 2 * np.arange(p + 1) - 2 * k - 1

    def error(n):
        lam = float(b @ np.cos(2.0 * np.pi * m_at / n))
        mu = float(beta @ np.cos(np.pi * j_at / n))
        return MIDPOINT_MARGIN * arc.radius * abs(lam - mu) / (lam + mu), lam + mu

    least = least or degree + 2
    n = least
    err, scale = error(n)
    while err > tol:
        if n > MAX_SAMPLES:
            raise _too_hard("the section's circle", tol, err, 0.0, "more than %d samples needed" % MAX_SAMPLES)
        # the error falls like n^-(degree + 1)
        n = max(n + 1, int(np.ceil(n * (err / tol) ** (1.0 / (p + 1)))))
        err, scale = error(n)
    while n > least and error(n - 1)[0] <= tol:  # the jump may overshoot
        n -= 1
        err, scale = error(n)
    def build(n, scale, err):
        period = arc.length
        x = np.linspace(0.0, period, n + 1)
        knots = np.concatenate([x[n - p:n] - period, x, x[1:p + 1] + period])
        u = arc.center + (arc.point(x[:n]) - arc.center) * (2.0 / scale)
        return x, knots, u[(np.arange(n + p) - k) % n], err

    out = build(n, scale, err)
    if angle_tol is not None:
        floor = n  # the position's least n
        turned = circle_tangent_error(arc, out[1], out[2], p)
        while turned > angle_tol:
            if n > MAX_SAMPLES:
                raise _too_hard("the section's circle", tol, err, 0.0, "more than %d samples needed" % MAX_SAMPLES)
            # a derivative's error falls like n^-degree
            n = max(n + 1, int(np.ceil(n * (turned / angle_tol) ** (1.0 / p))))
            err, scale = error(n)
            out = build(n, scale, err)
            turned = circle_tangent_error(arc, out[1], out[2], p)
        while n > floor:  # the jump may overshoot
            err_less, scale_less = error(n - 1)
            fewer = build(n - 1, scale_less, err_less)
            if circle_tangent_error(arc, fewer[1], fewer[2], p) > angle_tol:
                break
            n, out = n - 1, fewer
    return out


def circle_tangent_error(arc, knots, poles, degree=5, points=256):
    """The largest angle between the tangents of a periodic interpolant of a whole circle
    (:func:`circle_interpolation`: equally spaced samples, poles on their rays) and the circle's
    own tangent at the same point's angle. The interpolant repeats itself, turned, from one
    sample to the next, so one interval's ``points`` tell the whole curve; and it is the same
    curve for every circle of n samples, scaled and turned, so the angle depends on n alone
    (kept once measured)."""
    n = len(knots) - 2 * degree - 1
    key = (n, degree, points)
    if key not in _TANGENT_ERRORS:
        _TANGENT_ERRORS[key] = _tangent_error(arc, knots, poles, degree, points)
    return _TANGENT_ERRORS[key]


_TANGENT_ERRORS = {}


def _tangent_error(arc, knots, poles, degree, points):
    x = knots[degree:len(knots) - degree]
    u = np.linspace(x[0], x[1], points + 1)
    d = evaluate_poles(knots, degree, poles, u, 1)
    normal = np.cross(arc.e1, arc.e2)
    exact = np.cross(normal, d[0] - arc.center)
    c = np.sum(d[1] * exact, axis=1)
    s = np.linalg.norm(np.cross(d[1], exact), axis=1)
    return float(np.max(np.arctan2(s, c)))
