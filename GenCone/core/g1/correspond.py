"""Correspondence by arc length between two arcs of section (thesis VII.3.2.2: the junction
without parametric correspondence joins "the points of the same unit curvilinear abscissa" of
two half-sections). A bridge joins its two arcs at equal shares of their *parameters*; where the
sections differ in shape those are not equal shares of their *lengths*.

* :func:`length_table` and :func:`shares`: an arc's share of its length at any parameter
  (Gauss-Legendre per knot span, exact enough for any polynomial arc);
* :func:`mismatch`: how far equal parameters are from equal shares of length (the largest
  difference of shares);
* :func:`pace`: a pace phi, a monotone clamped cubic B-spline from the first arc's domain onto
  the second's, such that b(phi(s)) lies at a's share of length at s (interpolated where b's
  knots and steps between them fall, more steps until the shares agree to ``target``);
* :func:`compose`: b o phi exactly, a polynomial B-spline of degree p q on the knots that keep
  the continuity of both (collocation in that space, as the junction algebra of
  :mod:`GenCone.core.g1.splines` does): the same arc, walked at the first one's pace. Its cross
  fields composed alike keep the G1 join with its cone.

The arc walked at the pace keeps its point set but not its parameter: a face sharing the arc
with the bridge then holds the edge by the pcurve (phi(s), v), which is phi itself, a
polynomial, so the edge is exact on both faces.
"""

import numpy as np

from ..bspline import Nurbs, distinct_knots, evaluate_poles
from . import splines

#: Gauss-Legendre points per knot span for arc lengths (a cubic's speed is the square root of a
#: quartic: 12 points give a span's length to 1e-14 on a squircle's cubic spans and the tests'
#: arcs, 4e-3 on random control polygons that nearly fold, far finer than a pace needs)
LENGTH_POINTS = 12
#: points per span of the pace where the shares are compared
SHARE_SAMPLES = 24
#: breakpoints of a composite closer than this share of its domain are one (see :func:`compose`)
MERGE = 1e-6
#: a pace's knot within this share of the first arc's shortest span from one of its knots is
#: moved onto it (see :func:`pace`)
SNAP = 0.02


def _spans(curve):
    knots, _ = distinct_knots(curve.knots)
    lo, hi = curve.domain
    knots = np.asarray(knots, dtype=float)
    return knots[(knots >= lo) & (knots <= hi)]


def length_table(curve):
    """(breaks, cumulative lengths): the curve's length from its start to each distinct knot."""
    breaks = _spans(curve)
    x, w = np.polynomial.legendre.leggauss(LENGTH_POINTS)
    a, b = breaks[:-1, None], breaks[1:, None]
    t = 0.5 * (a + b) + 0.5 * (b - a) * x
    speed = np.linalg.norm(curve.evaluate(t.ravel(), 1)[1], axis=-1).reshape(t.shape)
    lengths = 0.5 * (b - a)[:, 0] * (speed @ w)
    return breaks, np.concatenate([[0.0], np.cumsum(lengths)])


def shares(curve, t, table=None):
    """The share of the curve's length from its start to each parameter of ``t`` (0 to 1)."""
    breaks, cumulative = length_table(curve) if table is None else table
    t = np.clip(np.asarray(t, dtype=float), breaks[0], breaks[-1])
    span = np.clip(np.searchsorted(breaks, t, side="right") - 1, 0, len(breaks) - 2)
    a, b = breaks[span], breaks[span + 1]
    x, w = np.polynomial.legendre.leggauss(LENGTH_POINTS)
    u = a[:, None] + 0.5 * (t - a)[:, None] * (x + 1.0)
    speed = np.linalg.norm(curve.evaluate(u.ravel(), 1)[1], axis=-1).reshape(u.shape)
    partial = 0.5 * (t - a) * (speed @ w)
    return (cumulative[span] + partial) / cumulative[-1]


def _at_shares(curve, targets, table):
    """The parameters of ``curve`` where its share of length is ``targets`` (monotone: bisection
    on the knot spans' table, then Newton steps on the speed)."""
    breaks, cumulative = table
    total = cumulative[-1]
    span = np.clip(np.searchsorted(cumulative / total, targets, side="right") - 1, 0, len(breaks) - 2)
    lo, hi = breaks[span].copy(), breaks[span + 1].copy()
    t = 0.5 * (lo + hi)
    for _ in range(60):  # safeguarded Newton: halves the bracket when a step leaves it
        f = shares(curve, t, table) - targets
        lo = np.where(f < 0, t, lo)
        hi = np.where(f > 0, t, hi)
        speed = np.linalg.norm(curve.evaluate(t, 1)[1], axis=-1) / total
        step = np.divide(f, speed, out=np.zeros_like(f), where=speed > 0)
        new = t - step
        outside = (new <= lo) | (new >= hi) | (speed <= 0)
        new = np.where(outside, 0.5 * (lo + hi), new)
        if np.max(np.abs(new - t), initial=0.0) <= 1e-15 * max(1.0, float(np.max(np.abs(breaks)))):
            return new
        t = new
    return t


def mismatch(a, b):
    """The largest difference between the shares of length of ``a`` and ``b`` at equal shares of
    their parameters (0: they correspond by length as they are)."""
    a0, a1 = a.domain
    b0, b1 = b.domain
    u = np.linspace(0.0, 1.0, SHARE_SAMPLES * 8 + 1)
    return float(np.max(np.abs(shares(a, a0 + u * (a1 - a0)) - shares(b, b0 + u * (b1 - b0)))))


def _check_arc(curve, name):
    if curve.rational or curve.periodic or not curve.clamped:
        raise ValueError("the %s arc must be a clamped polynomial B-spline (split closed sections first)" % name)


def pace(a, b, target=1e-3, most=8):
    """(phi, before, after): the pace phi (a scalar clamped cubic B-spline on a's domain, from
    b's start to its end, increasing) at which ``b`` is walked so that b(phi(s)) lies at the same
    share of its length as a(s) of a's; ``before`` and ``after`` the largest difference of shares
    at equal parameters and at the pace.

    phi interpolates the correspondence at the parameters s_i whose share of a's length is the
    share of b's at its knots and at ``sub`` equal steps inside each of b's knot spans (1, 2, 4
    ... up to ``most``, until ``after`` <= ``target``), with its own knots at those s_i: b o phi
    then breaks only where phi does (:func:`compose`), in spans as long as b's own, and no
    knot of phi falls next to one of b's (a tiny span there makes the composite's collocation
    ill-conditioned). At the ends phi takes the correspondence's slope (a bridge's corners then
    keep their geometry: its tangent plane and second fundamental form there do not depend on
    how fast its side is walked, and the hole fills, which read them, close; a pace held to the
    linear map at the ends instead had to catch up within one span, and a bridge of the Y then
    ran through itself by OCC's check and FreeCAD's mesh, its S_u and S_v 2 degrees apart).
    A pace that does not increase is refused (ValueError)."""
    _check_arc(a, "first")
    _check_arc(b, "second")
    a0, a1 = a.domain
    b0, b1 = b.domain
    table_a, table_b = length_table(a), length_table(b)
    before = mismatch(a, b)
    knots_b = _spans(b)
    best = None
    sub = 1
    while True:
        beta = np.concatenate([np.linspace(x, y, sub + 1)[:-1] for x, y in zip(knots_b[:-1], knots_b[1:])] + [[b1]])
        at = _at_shares(a, shares(b, beta, table_b), table_a)
        at[0], at[-1] = a0, a1
        # onto a's own knots where they fall next to them: the bridge's space unites both arcs'
        # knots, and two 1e-9 apart (the Y of three shapes' middle) leave a span of 1e-9
        knots_a = _spans(a)
        near = np.argmin(np.abs(at[:, None] - knots_a[None, :]), axis=1)
        gap = np.abs(at - knots_a[near])
        span = np.min(np.diff(knots_a))
        at = np.where(gap <= SNAP * span, knots_a[near], at)
        if np.any(np.diff(at) <= 1e-9 * (a1 - a0)):
            raise ValueError("no increasing pace walks the second arc at the first one's shares of length")
        knots = np.concatenate([[a0] * 4, at[1:-1], [a1] * 4])
        n = len(knots) - 4
        basis = evaluate_poles(knots, 3, np.eye(n), at)[0]
        ends = evaluate_poles(knots, 3, np.eye(n), np.array([a0, a1]), 1)  # (2, 2, n)
        # the correspondence's slope at the ends: b's share grows as fast as a's
        speeds = [np.linalg.norm(c.evaluate(np.array(c.domain), 1)[1], axis=-1) / t[1][-1]
                  for c, t in ((a, table_a), (b, table_b))]
        rows = [ends[1, 0], ends[1, 1]]
        values = list(speeds[0] / speeds[1])
        system = np.vstack([basis, np.array(rows)])
        poles = np.linalg.solve(system, np.concatenate([beta, values]))
        phi = Nurbs(3, knots, poles[:, None])
        check = np.linspace(a0, a1, SHARE_SAMPLES * (len(at) - 1) + 1)
        slope = phi.evaluate(check, 1)[1][:, 0]
        if np.all(slope > 0):
            after = float(np.max(np.abs(shares(b, phi(check)[:, 0], table_b) - shares(a, check, table_a))))
            if best is None or after < best[2]:
                best = (phi, before, after)
            if after <= target:
                return best
        if sub * 2 > most:
            break
        sub *= 2
    if best is None:
        raise ValueError("no increasing cubic pace walks the second arc at the first one's shares of length "
                         "(their shares differ by up to %.3g)" % before)
    return best


def inverse(phi, x):
    """The parameters s with phi(s) = x (phi increasing: bisection, then Newton)."""
    lo_s, hi_s = phi.domain
    x = np.atleast_1d(np.asarray(x, dtype=float))
    lo, hi = np.full(len(x), lo_s), np.full(len(x), hi_s)
    s = 0.5 * (lo + hi)
    for _ in range(200):
        value, slope = phi.evaluate(s, 1)[:, :, 0]
        f = value - x
        lo = np.where(f < 0, s, lo)
        hi = np.where(f > 0, s, hi)
        new = s - np.divide(f, slope, out=np.zeros_like(f), where=slope > 0)
        new = np.where((new <= lo) | (new >= hi), 0.5 * (lo + hi), new)
        if np.max(np.abs(new - s), initial=0.0) <= 1e-15 * max(1.0, abs(lo_s), abs(hi_s)):
            return new
        s = new
    return s


def compose(curve, phi):
    """curve(phi(s)) exactly: a clamped polynomial B-spline of degree p q on phi's domain (p, q the
    degrees of ``curve`` and ``phi``). Its knots are phi's and the parameters phi takes curve's
    knots at; at each, the composite is as smooth as both are there (C^k, k the smaller of the
    two continuities), so a knot of multiplicity p q - k; found by collocation in that space."""
    _check_arc(curve, "composed")
    p, q = curve.degree, phi.degree
    degree = p * q
    lo, hi = phi.domain
    found = {}

    def note(s, continuity):
        # a breakpoint within MERGE of one noted already is that one (phi's knots come first: a
        # pace puts them where b's knots fall, and a second knot next to the first would leave
        # a tiny span, whose collocation loses digits; the composite then misses the true break
        # by b's third derivative's jump times (1e-6)^3 at most)
        key = round(float(s), 12)
        for k in found:
            if abs(k - key) <= MERGE * (hi - lo):
                found[k] = min(found[k], continuity)
                return
        found[key] = continuity

    knots, mults = distinct_knots(phi.knots)
    for knot, m in zip(knots[1:-1], mults[1:-1]):
        note(knot, q - m)
    knots, mults = distinct_knots(curve.knots)
    c0, c1 = curve.domain
    inner = [(k, m) for k, m in zip(knots, mults) if c0 < k < c1]
    if inner:
        at = inverse(phi, [k for k, _ in inner])
        for s, (_, m) in zip(at, inner):
            if lo < s < hi:
                note(s, p - m)
    keys = sorted(found)
    vector = np.concatenate([[lo] * (degree + 1), np.repeat(keys, [max(1, degree - found[k]) for k in keys]),
                             [hi] * (degree + 1)])
    poles = splines.collocate(lambda s: curve(phi(s)[:, 0]), degree, vector)
    return Nurbs(degree, vector, poles)
