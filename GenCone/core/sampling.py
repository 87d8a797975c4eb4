"""Adaptive interpolation of a function known exactly: sample until a tolerance holds.

Used in both directions of the cone surface: along the section (v) and along the profile (u).
The function is sampled, interpolated by a B-spline of odd degree with knots at the samples
(thesis Annexe 2's systems, generalised; O(n)), and compared with its exact value at the
midpoint of every interval; intervals that miss the tolerance are split into as many pieces as
the h^(degree+1) error law of the interpolation asks for.
"""

import numpy as np

from .bspline import evaluate_poles, spline_interpolation
from .errors import InputError

MAX_SAMPLES = 20000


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


def adaptive_interpolation(fn, a, b, tol, degree=5, periodic=False, n0=8, what="the cone"):
    """Interpolant of ``fn`` on [a, b] within ``tol`` at every check point.

    ``fn(params)`` returns an array (m, ..., 3) of points; the error of a sample is the largest
    distance over its trailing points. ``periodic`` interpolates a closed function whose value
    at b equals the one at a (b is then the period end and is not evaluated).

    Returns (params, knots, poles, max_error): ``params`` are the sample sites (for a periodic
    function including the period end b), ``knots`` and ``poles`` the B-spline (clamped, or
    unwrapped periodic).
    """
    n0 = max(int(n0), degree + 2 if periodic else 4)
    ps = np.linspace(a, b, n0)
    values = fn(ps[:-1] if periodic else ps)
    min_width = 1e-9 * (b - a)
    while True:
        knots, poles = spline_interpolation(ps, values, degree, periodic)
        mids = 0.5 * (ps[:-1] + ps[1:])
        exact = fn(mids)
        err = _norm_error(evaluate_poles(knots, degree, poles, mids)[0], exact)
        bad = np.nonzero(err > tol)[0]
        if len(bad) == 0:
            return ps, knots, poles, float(err.max(initial=0.0))
        worst = bad[np.argmax(err[bad])]
        if len(ps) > MAX_SAMPLES:
            raise _too_hard(what, tol, err[worst], mids[worst], "more than %d samples needed" % MAX_SAMPLES)
        if np.min(np.diff(ps)[bad]) < min_width:
            narrow = bad[np.argmin(np.diff(ps)[bad])]
            raise _too_hard(what, tol, err[narrow], mids[narrow], "the input is not smooth enough there")
        pieces = np.clip(np.ceil(1.25 * (err[bad] / tol) ** (1.0 / (degree + 1))), 2, 16).astype(int)
        # new sites; a split in two reuses the midpoint just evaluated
        halves = pieces == 2
        fresh = np.concatenate([np.zeros(0)] + [ps[i] + (ps[i + 1] - ps[i]) * np.arange(1, k) / k
                                                for i, k in zip(bad[~halves], pieces[~halves])])
        new = np.concatenate([mids[bad[halves]], fresh])
        new_values = np.concatenate([exact[bad[halves]], fn(fresh)], axis=0) if len(fresh) else exact[bad[halves]]
        inner = ps[:-1] if periodic else ps
        merged = np.concatenate([inner, new])
        order = np.argsort(merged)
        values = np.concatenate([values, new_values], axis=0)[order]
        inner = merged[order]
        ps = np.concatenate([inner, [b]]) if periodic else inner
