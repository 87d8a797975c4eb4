"""Correspondence by arc length between two arcs of section (thesis VII.3.2.2: the junction
without parametric correspondence joins "the points of the same unit curvilinear abscissa" of
two half-sections). A bridge joins its two arcs at equal shares of their *parameters*; where the
sections differ in shape those are not equal shares of their *lengths*.

* :func:`length_table` and :func:`shares`: an arc's share of its length at any parameter
  (Gauss-Legendre per knot span, exact enough for any polynomial arc);
* :func:`mismatch`: how far equal parameters are from equal shares of length (the largest
  difference of shares);
* :func:`pace`: a pace phi, a monotone clamped cubic B-spline from the first arc's domain onto
  the second's, such that b(phi(s)) lies at a's share of length at s (least squares on a few
  spans, more until the shares agree to ``target``);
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

#: Gauss-Legendre points per knot span for arc lengths (a quintic's speed is a square root of a
#: polynomial of degree 8: 12 points give 1e-12 of a span's length on the sections here)
LENGTH_POINTS = 12
#: points per span of the pace where the shares are compared
SHARE_SAMPLES = 24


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


def pace(a, b, target=1e-3, most=32):
    """(phi, before, after): the pace phi (a scalar clamped cubic B-spline on a's domain, from
    b's start to its end, increasing) at which ``b`` is walked so that b(phi(s)) lies at the same
    share of its length as a(s) of a's; ``before`` and ``after`` the largest difference of shares
    at equal parameters and at the pace. Spans are doubled from 2 until ``after`` <= ``target``
    or ``most`` spans; a pace whose poles would not increase is refused (ValueError): the arcs
    then differ too much along their lengths for one cubic pace."""
    _check_arc(a, "first")
    _check_arc(b, "second")
    a0, a1 = a.domain
    b0, b1 = b.domain
    table_a, table_b = length_table(a), length_table(b)
    before = mismatch(a, b)
    best = None
    spans = 2
    while True:
        knots = np.concatenate([[a0] * 4, np.linspace(a0, a1, spans + 1)[1:-1], [a1] * 4])
        s = np.linspace(a0, a1, SHARE_SAMPLES * spans + 1)
        goal = _at_shares(b, shares(a, s, table_a), table_b)
        goal[0], goal[-1] = b0, b1
        basis = evaluate_poles(knots, 3, np.eye(spans + 3), s)[0]
        inner = basis[:, 1:-1]
        rhs = goal - basis[:, 0] * b0 - basis[:, -1] * b1
        solved = np.linalg.lstsq(inner, rhs, rcond=None)[0]
        poles = np.concatenate([[b0], solved, [b1]])
        if np.all(np.diff(poles) > 0):
            phi = Nurbs(3, knots, poles[:, None])
            check = np.linspace(a0, a1, SHARE_SAMPLES * spans * 2 + 1)
            after = float(np.max(np.abs(shares(b, phi(check)[:, 0], table_b) - shares(a, check, table_a))))
            best = (phi, before, after)
            if after <= target:
                return best
        if spans * 2 > most:
            break
        spans *= 2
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
        key = round(float(s), 12)
        for k in found:
            if abs(k - key) <= 1e-10 * max(1.0, abs(key)):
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
