"""A patch between two boundary curves with its cross derivatives set on both (thesis VII.3.2.1.3:
"a B-spline surface with control of the tangents at two opposite boundaries"): the rectangular
patches of a junction, from a half-section of one cone to a half-section of another.

The patch R(s, t), t in [0, 1], is cubic in t (Hermite): R(s, 0) = A(s), R(s, 1) = B(s),

    R_t(s, 0) = la (A_x(s) + ma(s) A'(s)),     R_t(s, 1) = lb (B_x(s) + mb(s) B'(s)),

where A_x, B_x are the neighbouring surfaces' derivatives across the boundaries in the
direction from A to B (a cone's derivative along its trajectory at its limit section), A', B'
the boundaries' own derivatives, la, lb > 0 scales and ma, mb polynomials in s (Bernstein
coefficients over the boundary's domain). Across A the patch's cross derivative is then a
positive multiple of A_x plus a multiple of A': G1 with the neighbour by construction (the same
tangent plane, the neighbour on the other side), for any ma, which tilts the patch's side
curves within that plane, as the hole fills need at their corners. With ma = 0 the join is
even C1 up to the scale la.
"""

import numpy as np

from ..bspline import Nurbs
from . import splines


def tangent_field(boundary, cross, tilt=None):
    """A_x + m A' as a B-spline (``tilt``: m's Bernstein coefficients, None for 0)."""
    if tilt is None or not np.any(np.asarray(tilt)):
        return cross
    slide = splines.times_polynomial(splines.derivative(boundary), tilt)
    cross, slide = splines.common_space([cross, slide])
    return Nurbs(cross.degree, cross.knots, cross.poles + slide.poles)


def default_scale(a, b, cross):
    """la (or lb): the cross derivative scaled to the chord between the boundaries (the median
    |B - A| over |A_x|), the natural Hermite length."""
    lo, hi = a.domain
    t = np.linspace(lo, hi, 33)
    chord = np.linalg.norm(b(t) - a(t), axis=1)
    speed = np.linalg.norm(cross(t), axis=1)
    return float(np.median(chord) / max(np.median(speed), 1e-300))


def bridge(a, a_cross, b, b_cross, la=None, lb=None, ma=None, mb=None, second=None):
    """The bridge patch as (degree_s, knots_s, poles (n_s, 4, 3)): s along the boundaries (their
    common space), t from A (row 0) to B (row 3), cubic Bezier in t. ``a``, ``b``: the boundary
    curves (clamped B-splines on one domain, in corresponding directions); ``a_cross``,
    ``b_cross``: the neighbours' cross derivatives there, from A towards B.

    ``second``: ((wa0, wa1), (wb0, wb1)), the second derivatives across R_tt the patch must have
    at its four corners (at A for s = 0 and 1, then at B; None keeps the cubic's): the patch is
    then quintic in t (poles (n_s, 6, 3)), its R_tt along A and B the cubic's plus a linear
    correction in s. The first derivatives, so the G1 joins, are unchanged: this sets the
    patch's normal curvature across its boundaries at the corners, which the hole fills' corners
    need (the curvature of both patches meeting at a hole corner must agree there)."""
    la = default_scale(a, b, a_cross) if la is None else float(la)
    lb = default_scale(a, b, b_cross) if lb is None else float(lb)
    if la <= 0 or lb <= 0:
        raise ValueError("the bridge's scales must be positive (the neighbours on the far sides)")
    ta = tangent_field(a, a_cross, ma)
    tb = tangent_field(b, b_cross, mb)
    rows = splines.common_space([a, ta, tb, b])
    a_, ta_, tb_, b_ = (r.poles for r in rows)
    if second is None:
        poles = np.stack([a_, a_ + la * ta_ / 3.0, b_ - lb * tb_ / 3.0, b_], axis=1)
        return rows[0].degree, rows[0].knots, poles
    degree, knots = rows[0].degree, rows[0].knots
    lo, hi = knots[0], knots[-1]
    greville = (np.array([knots[i + 1:i + degree + 1].mean() for i in range(len(a_))]) - lo) / (hi - lo)
    ta_, tb_ = la * ta_, lb * tb_
    # the cubic Hermite's second derivatives at t = 0 and 1, as poles in s
    wa = 6.0 * (b_ - a_) - 4.0 * ta_ - 2.0 * tb_
    wb = 6.0 * (a_ - b_) + 2.0 * ta_ + 4.0 * tb_
    fields = []
    for w, targets in ((wa, second[0]), (wb, second[1])):
        w = w.copy()
        for end, target in enumerate(targets):
            if target is None:
                continue
            # a linear polynomial in s has the values at the Greville points as its B-spline poles
            weight = greville if end == 1 else 1.0 - greville
            w += weight[:, None] * (np.asarray(target, dtype=float) - w[-1 if end else 0])[None, :]
        fields.append(w)
    wa, wb = fields
    poles = np.stack([a_, a_ + ta_ / 5.0, a_ + 2.0 * ta_ / 5.0 + wa / 20.0,
                      b_ - 2.0 * tb_ / 5.0 + wb / 20.0, b_ - tb_ / 5.0, b_], axis=1)
    return degree, knots, poles


def patch_end(patch, end, second=False):
    """(boundary, cross) of one cone face (:class:`~GenCone.core.cone.SurfacePatch`) at its
    first (``end`` 0) or last (1) section row: the section curve there and the face's derivative
    along the cone (its u), both B-splines in the section's parameter v on the face's v knots
    (a closed section stays stored unwrapped: cut it with :func:`splines.piece`); ``second``
    adds the face's second derivative along the cone there."""
    from ..bspline import evaluate_poles

    knots, p = patch.u_knots, patch.u_degree
    u = knots[p] if end == 0 else knots[len(knots) - p - 1]
    rows = evaluate_poles(knots, p, patch.poles, np.array([u]), nd=2 if second else 1)
    out = tuple(Nurbs(patch.v_degree, patch.v_knots, r[0]) for r in rows)
    return out if second else out[:2]
