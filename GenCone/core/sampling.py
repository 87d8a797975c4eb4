"""Adaptive cubic interpolation of a function known exactly: sample until a tolerance holds.

Used in both directions of the cone surface: along the section (v) and along the profile (u).
The function is sampled, interpolated (thesis Annexe 2 systems, O(n)), and compared with its
exact value at the midpoint of every interval; intervals that miss the tolerance are split,
into as many pieces as the h^4 error law of cubic interpolation asks for.
"""

import numpy as np

from .bspline import cubic_interpolation, evaluate_poles
from .errors import InputError

MAX_SAMPLES = 20000


def _norm_error(approx, exact):
    diff = approx - exact
    if diff.ndim == 2:
        return np.linalg.norm(diff, axis=-1)
    return np.linalg.norm(diff, axis=-1).reshape(len(diff), -1).max(axis=1)


def adaptive_cubic(fn, a, b, tol, periodic=False, n0=8, what="the cone"):
    """Cubic interpolant of ``fn`` on [a, b] within ``tol`` at every check point.

    ``fn(params)`` returns an array (m, ..., 3) of points; the error of a sample is the largest
    distance over its trailing points. ``periodic`` interpolates a closed function whose value
    at b equals the one at a (b is then the period end and is not evaluated).

    Returns (params, knots, poles, max_error): ``params`` are the sample sites (for a periodic
    function including the period end b), ``knots`` and ``poles`` the cubic B-spline (clamped,
    or unwrapped periodic).
    """
    n0 = max(int(n0), 5 if periodic else 4)
    ps = np.linspace(a, b, n0)
    values = fn(ps[:-1] if periodic else ps)
    while True:
        if periodic:
            knots, poles = cubic_interpolation(ps, values, periodic=True)
        else:
            knots, poles = cubic_interpolation(ps, values, end="derivative")
        mids = 0.5 * (ps[:-1] + ps[1:])
        err = _norm_error(evaluate_poles(knots, 3, poles, mids)[0], fn(mids))
        bad = np.nonzero(err > tol)[0]
        if len(bad) == 0:
            return ps, knots, poles, float(err.max(initial=0.0))
        if len(ps) > MAX_SAMPLES:
            worst = bad[np.argmax(err[bad])]
            raise InputError(
                "%s needs more than %d samples to reach Tolerance=%g mm (still %.3g mm off near parameter %.6g): "
                "increase Tolerance" % (what, MAX_SAMPLES, tol, err[worst], mids[worst])
            )
        # cubic interpolation error falls like h^4: split each bad interval accordingly
        pieces = np.clip(np.ceil(1.25 * (err[bad] / tol) ** 0.25), 2, 16).astype(int)
        new = np.concatenate([ps[i] + (ps[i + 1] - ps[i]) * np.arange(1, k) / k for i, k in zip(bad, pieces)])
        inner = ps[:-1] if periodic else ps
        merged = np.concatenate([inner, new])
        order = np.argsort(merged)
        values = np.concatenate([values, fn(new)], axis=0)[order]
        inner = merged[order]
        ps = np.concatenate([inner, [b]]) if periodic else inner
