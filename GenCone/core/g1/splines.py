"""Exact algebra on clamped B-spline curves for the junction patches: derivative, degree
elevation and products with polynomials, each the same function written in a spline space
that contains it.

The space is chosen from the rule that a product keeps the factors' continuity: a spline of
degree p whose knot of multiplicity m is C^(p - m) there, times a polynomial of degree k, is a
spline of degree p + k, C^(p - m) at that knot: multiplicity m + k. The coefficients are found
by collocation at the space's Greville points (a square system, nonsingular by the
Schoenberg-Whitney condition), which reproduces anything in the space exactly up to rounding.
"""

import functools

import numpy as np

from ..bspline import Nurbs, distinct_knots, evaluate_poles
from . import bezier


def _check(curve):
    if curve.rational or curve.periodic or not curve.clamped:
        raise ValueError("the junction algebra takes clamped polynomial B-splines (split closed sections first)")


def raised_knots(curve, r):
    """The knot vector of ``curve``'s space raised by r degrees: every distinct knot r more times."""
    knots, mults = distinct_knots(curve.knots)
    return np.repeat(knots, np.asarray(mults) + r)


@functools.lru_cache(maxsize=512)
def _collocation(degree, key):
    """(Greville points, the inverse of the basis matrix there) of a spline space: the bridges
    and fills of a junction collocate many curves in a few spaces (a solve each cost 2 of the
    9 s of a 100-branch tree)."""
    knots = np.frombuffer(key, dtype=float)
    n = len(knots) - degree - 1
    greville = np.array([knots[i + 1:i + degree + 1].mean() for i in range(n)]) if degree > 0 else \
        0.5 * (knots[:-1] + knots[1:])[:n]
    basis = evaluate_poles(knots, degree, np.eye(n), greville)[0]
    inverse = np.linalg.inv(basis)
    greville.setflags(write=False)
    inverse.setflags(write=False)
    return greville, inverse


def collocate(values, degree, knots):
    """The poles of the spline of ``degree`` on ``knots`` that takes ``values(t)`` at the Greville
    points (the function is assumed to lie in that space)."""
    knots = np.ascontiguousarray(knots, dtype=float)
    greville, inverse = _collocation(int(degree), knots.tobytes())
    return inverse @ values(greville)


def derivative(curve):
    """The derivative of a clamped B-spline: degree p - 1, the same knots without the end ones
    (Piegl & Tiller (3.10))."""
    _check(curve)
    p, k, c = curve.degree, curve.knots, curve.poles
    if p == 0:
        return Nurbs(0, k, np.zeros_like(c))
    q = p / (k[p + 1:len(c) + p] - k[1:len(c)])[:, None] * (c[1:] - c[:-1])
    return Nurbs(p - 1, k[1:-1], q)


def elevate(curve, r=1):
    """The same curve of degree p + r (every knot r more times)."""
    _check(curve)
    if r == 0:
        return curve
    knots = raised_knots(curve, r)
    return Nurbs(curve.degree + r, knots, collocate(lambda t: curve(t), curve.degree + r, knots))


def times_polynomial(curve, coefficients):
    """curve(t) * f(t), f the scalar polynomial with these Bernstein coefficients over the
    curve's domain: degree p + deg f, every knot deg f more times."""
    _check(curve)
    f = np.asarray(coefficients, dtype=float)
    k = len(f) - 1
    a, b = curve.domain
    knots = raised_knots(curve, k)
    scalar = lambda t: bezier.evaluate(f, (np.asarray(t) - a) / (b - a))[:, None]
    return Nurbs(curve.degree + k, knots, collocate(lambda t: curve(t) * scalar(t), curve.degree + k, knots))


def common_space(curves):
    """The curves written on one space (the largest degree, the union of their knots at the
    largest multiplicity each needs): they must share their domain."""
    for c in curves:
        _check(c)
    lo, hi = curves[0].domain
    for c in curves[1:]:
        if abs(c.domain[0] - lo) > 1e-12 * max(1.0, abs(lo)) or abs(c.domain[1] - hi) > 1e-12 * max(1.0, abs(hi)):
            raise ValueError("the curves of one patch must share their parameter domain")
    degree = max(c.degree for c in curves)
    need = {}
    for c in curves:
        knots, mults = distinct_knots(c.knots)
        for knot, m in zip(knots[1:-1], mults[1:-1]):
            key = round(float(knot), 12)
            need[key] = max(need.get(key, 0), m + degree - c.degree)
    inner = sorted(need)
    knots = np.concatenate([[lo] * (degree + 1), np.repeat(inner, [need[k] for k in inner]), [hi] * (degree + 1)])
    return [Nurbs(degree, knots, collocate(lambda t, c=c: c(t), degree, knots)) for c in curves]


def piece(curve, lo, hi):
    """The clamped B-spline (rational ones too) of ``curve`` over [lo, hi] inside its domain (a
    closed section, stored unwrapped, cut into halves; a trajectory trimmed at its limit
    sections): knots inserted to full multiplicity at both ends."""
    p = curve.degree
    c = curve
    for u in (lo, hi):
        present = int(np.sum(np.abs(c.knots - u) <= 1e-13 * max(1.0, abs(u))))
        if present < p:
            c = c.insert_knot(u, p - present)
    knots = c.knots
    tol_lo, tol_hi = 1e-13 * max(1.0, abs(lo)), 1e-13 * max(1.0, abs(hi))
    k = int(np.searchsorted(knots, lo - tol_lo, side="left"))  # the first copy of lo
    inner = knots[(knots > lo + tol_lo) & (knots < hi - tol_hi)]
    count = len(inner) + p + 1
    m = int(np.sum(np.abs(knots - lo) <= tol_lo))  # lo's multiplicity (p, or p + 1 at a clamped start)
    start = k + m - 1 - p  # the pole at lo
    new_knots = np.concatenate([[lo] * (p + 1), inner, [hi] * (p + 1)])
    weights = None if c.weights is None else c.weights[start:start + count].copy()
    return Nurbs(p, new_knots, c.poles[start:start + count].copy(), weights)
