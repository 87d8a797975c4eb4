"""Adaptive interpolation of a function known exactly: sample until a tolerance holds.

Used in both directions of the cone surface: along the section (v) and along the profile (u).
The function is sampled, interpolated by a B-spline of odd degree with knots at the samples
(thesis Annexe 2's systems, generalised; O(n)), and compared with its exact value at the
midpoint of every interval; intervals that miss the tolerance are split into as many pieces as
the h^(degree+1) error law of the interpolation asks for. Several segments (the faces of one
cone) are refined together, so the exact function is evaluated once per round for all of them.
"""

import numpy as np

from .bspline import basis_values, evaluate_poles, spline_interpolation, spline_interpolations
from .errors import InputError
from .linalg import clip

MAX_SAMPLES = 20000

#: The interpolation error is measured at the midpoint of each interval; between midpoints it
#: can be a little larger (dense checks of rings and helices found up to 1.11 times the
#: midpoint value), so the estimate used against the tolerance is the midpoint error times this.
MIDPOINT_MARGIN = 1.25


def _norm_error(approx, exact):
    diff = approx - exact
    if diff.ndim == 2:
        return np.linalg.norm(diff, axis=-1)
    return np.linalg.norm(diff, axis=-1).reshape(len(diff), -1).max(axis=1)


def _too_hard(what, tol, err, where, reason):
    return InputError(
        "%s cannot reach Tolerance=%g mm: %s (still %.3g mm off near parameter %.6g); "
        "increase Tolerance or smooth the input there" % (what, tol, reason, err, where)
    )


class _Segment:
    def __init__(self, a, b, count, periodic):
        self.a, self.b, self.periodic = a, b, periodic
        self.params = np.linspace(a, b, count)
        self.values = None
        self.result = None

    @property
    def sites(self):
        return self.params[:-1] if self.periodic else self.params


def adaptive_segments(fn, segments, tol, degree=5, periodic=False, counts=None, what="the cone"):
    """Interpolants of ``fn`` on each segment (a, b), within ``tol`` at every check point.

    ``fn(params)`` returns an array (m, ..., 3) of points; the error of a sample is the largest
    distance over its trailing points. ``periodic`` (one segment only) interpolates a closed
    function whose value at b equals the one at a.

    Returns one (params, knots, poles, error) per segment, ``error`` being the largest midpoint
    error times :data:`MIDPOINT_MARGIN` (an estimate of the maximum): ``params`` are the sample sites
    (for a periodic function including the period end b), ``knots`` and ``poles`` the B-spline
    (clamped, or unwrapped periodic).
    """
    least = degree + 2 if periodic else 4
    counts = counts or [least] * len(segments)
    segs = [_Segment(a, b, max(int(n), least), periodic) for (a, b), n in zip(segments, counts)]
    _fill(fn, segs, [s.sites for s in segs])
    active = list(segs)
    total = sum(len(s.params) for s in segs)
    while active:
        mids = [0.5 * (seg.params[:-1] + seg.params[1:]) for seg in active]
        if periodic:
            fits = [spline_interpolation(seg.params, seg.values, degree, True) for seg in active]
            approx = [evaluate_poles(kn, degree, po, m)[0] for (kn, po), m in zip(fits, mids)]
        else:  # all faces of the round at once (one banded solve, one evaluation)
            fits = spline_interpolations([seg.params for seg in active], [seg.values for seg in active], degree)
            approx = _at_midpoints(fits, degree)
        exact_all = fn(np.concatenate(mids))
        offsets = np.cumsum([0] + [len(m) for m in mids])
        still, additions = [], []
        for seg, (knots, poles), m, lo, hi, value in zip(active, fits, mids, offsets[:-1], offsets[1:], approx):
            exact = exact_all[lo:hi]
            err = MIDPOINT_MARGIN * _norm_error(value, exact)
            bad = np.nonzero(err > tol)[0]
            if len(bad) == 0:
                seg.result = (seg.params, knots, poles, float(err.max(initial=0.0)))
                continue
            worst = bad[np.argmax(err[bad])]
            if total > MAX_SAMPLES:
                raise _too_hard(what, tol, err[worst], m[worst], "more than %d samples needed" % MAX_SAMPLES)
            widths = np.diff(seg.params)[bad]
            if widths.min() < 1e-9 * (segs[-1].b - segs[0].a):
                narrow = bad[np.argmin(widths)]
                raise _too_hard(what, tol, err[narrow], m[narrow], "the input is not smooth enough there")
            pieces = clip(np.ceil(1.25 * (err[bad] / tol) ** (1.0 / (degree + 1))), 2, 16).astype(int)
            halves = pieces == 2  # a split in two reuses the midpoint just evaluated
            fresh = [seg.params[i] + (seg.params[i + 1] - seg.params[i]) * np.arange(1, k) / k
                     for i, k in zip(bad[~halves], pieces[~halves])]
            fresh = np.concatenate(fresh) if fresh else np.zeros(0)
            still.append(seg)
            additions.append((m[bad[halves]], exact[bad[halves]], fresh))
        fresh_values = fn(np.concatenate([f for _, _, f in additions])) if any(len(f) for _, _, f in additions) else None
        start = 0
        for seg, (reused_p, reused_v, fresh) in zip(still, additions):
            new_p = np.concatenate([reused_p, fresh])
            parts = [reused_v]
            if len(fresh):
                parts.append(fresh_values[start:start + len(fresh)])
                start += len(fresh)
            _merge(seg, new_p, np.concatenate(parts, axis=0))
            total += len(new_p)
        active = still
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
    u = np.concatenate([0.5 * (x[:-1] + x[1:]) for x in sites])
    basis = basis_values(knots, degree, knot_off[seg] + degree + i, u)
    idx = (pole_off[seg] + i)[:, None] + np.arange(degree + 1)[None, :]
    values = np.einsum("mj,mjf->mf", basis, poles[idx])
    counts = np.cumsum([0] + [len(x) - 1 for x in sites])
    return [values[a:b].reshape((b - a,) + trailing) for a, b in zip(counts[:-1], counts[1:])]


def _fill(fn, segs, sites):
    values = fn(np.concatenate(sites))
    start = 0
    for seg, s in zip(segs, sites):
        seg.values = values[start:start + len(s)]
        start += len(s)


def _merge(seg, new_params, new_values):
    merged = np.concatenate([seg.sites, new_params])
    order = np.argsort(merged)
    seg.values = np.concatenate([seg.values, new_values], axis=0)[order]
    inner = merged[order]
    seg.params = np.concatenate([inner, [seg.b]]) if seg.periodic else inner


def adaptive_interpolation(fn, a, b, tol, degree=5, periodic=False, n0=8, what="the cone"):
    """:func:`adaptive_segments` on one segment [a, b]; returns its (params, knots, poles, error)."""
    return adaptive_segments(fn, [(a, b)], tol, degree, periodic, [n0], what)[0]
