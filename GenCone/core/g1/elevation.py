"""Chapter X.3.3's elevation matrices for uniform B-splines: the derivative of a uniform B-spline
segment of degree n (degree n - 1) written again as a segment of degree n on the same uniform
basis, without converting to Bezier form, so that the G1 conditions between uniform B-spline
patches are linear in their control points.

A segment of degree n with control points V_0..V_n is C(u) = [U] M V, u in [0, 1], with
[U] = [u^n, u^(n-1), ..., u, 1] and M = :func:`uniform_bspline_matrix` (n). Its derivative is
[U'] M V = [U] K M V, where [U] K = d[U]/du (K has n, n - 1, ..., 1 below its diagonal: the
thesis prints "n - 1" first, an indexing slip). So C'(u) = [U] M (M_elev V) with
M_elev = M^-1 K M (thesis (10.4)-(10.5)). For a linear connection function gamma(u) = u or
1 - u, u C'(u) and (1 - u) C'(u) have degree n too: K_u = diag(n, n - 1, ..., 1, 0) (u d[U]/du)
and K_(1-u) = K - K_u give M_elev^u and M_elev^(1-u), whose sum is M_elev.

The matrices are computed exactly, in rational arithmetic (the printed ones, Annexe 4 and
X.3.3, are damaged), then returned as floats.
"""

from fractions import Fraction
from functools import lru_cache

import numpy as np


def _poly_mul(a, b):
    """Product of two polynomials, coefficients in ascending powers (Fractions)."""
    out = [Fraction(0)] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] += x * y
    return out


def _poly_add(a, b):
    n = max(len(a), len(b))
    return [(a[i] if i < len(a) else 0) + (b[i] if i < len(b) else 0) for i in range(n)]


def _shift(poly, c):
    """p(x + c) in ascending powers."""
    out = [Fraction(0)]
    power = [Fraction(1)]
    for coefficient in poly:
        out = _poly_add(out, [coefficient * t for t in power])
        power = _poly_mul(power, [Fraction(c), Fraction(1)])
    return out


@lru_cache(maxsize=None)
def _exact_matrix(n):
    """M (rows: u^n .. u^0, columns: V_0 .. V_n) in Fractions, from the Cox-de Boor recursion
    on the integer knots 0 .. 2n + 1, restricted to the span [n, n + 1]."""
    # pieces[i][s]: the polynomial (in x, ascending) of N_(i, d) on [s, s + 1]
    pieces = {i: {i: [Fraction(1)]} for i in range(2 * n + 1)}
    for d in range(1, n + 1):
        new = {}
        for i in range(2 * n + 1 - d):
            out = {}
            for s in range(i, i + d + 1):
                left = pieces[i].get(s, [Fraction(0)])
                right = pieces[i + 1].get(s, [Fraction(0)])
                # N_(i,d) = (x - i)/d N_(i,d-1) + (i + d + 1 - x)/d N_(i+1,d-1)
                term = _poly_add(_poly_mul([Fraction(-i, d), Fraction(1, d)], left),
                                 _poly_mul([Fraction(i + d + 1, d), Fraction(-1, d)], right))
                out[s] = term
            new[i] = out
        pieces = new
    matrix = [[Fraction(0)] * (n + 1) for _ in range(n + 1)]
    for j in range(n + 1):  # N_(j, n) on [n, n + 1], x = n + u
        local = _shift(pieces[j][n], n) + [Fraction(0)] * (n + 1)
        for power in range(n + 1):
            matrix[n - power][j] = local[power]
    return tuple(tuple(row) for row in matrix)


def _exact_inverse(m):
    n = len(m)
    a = [list(row) + [Fraction(int(i == j)) for j in range(n)] for i, row in enumerate(m)]
    for col in range(n):
        pivot = next(r for r in range(col, n) if a[r][col] != 0)
        a[col], a[pivot] = a[pivot], a[col]
        scale = a[col][col]
        a[col] = [x / scale for x in a[col]]
        for r in range(n):
            if r != col and a[r][col] != 0:
                f = a[r][col]
                a[r] = [x - f * y for x, y in zip(a[r], a[col])]
    return [row[n:] for row in a]


def _exact_product(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(len(b))) for j in range(len(b[0]))] for i in range(len(a))]


def _k(n, which):
    """K (d/du), K_u (u d/du) or K_(1-u) ((1 - u) d/du) acting on the row [u^n .. 1] from the right."""
    k = [[Fraction(0)] * (n + 1) for _ in range(n + 1)]
    for i in range(n + 1):  # [U]_i = u^(n - i)
        power = n - i
        if which in ("d", "1-u") and i + 1 <= n:
            k[i + 1][i] += power  # d/du u^power = power u^(power - 1) = power [U]_(i + 1)
        if which in ("u", "1-u"):
            k[i][i] += power if which == "u" else -power
    return k


def uniform_bspline_matrix(n):
    """M of degree n: a uniform B-spline segment is [u^n .. 1] M [V_0 .. V_n] (for n = 3,
    (1/6) [[-1, 3, -3, 1], [3, -6, 3, 0], [-3, 0, 3, 0], [1, 4, 1, 0]])."""
    return np.array(_exact_matrix(n), dtype=float)


@lru_cache(maxsize=None)
def _exact_elevation(n, gamma):
    m = [list(row) for row in _exact_matrix(n)]
    return tuple(tuple(row) for row in _exact_product(_exact_inverse(m), _exact_product(_k(n, gamma), m)))


def elevation_matrix(n, gamma="1"):
    """M_elev of degree n: gamma(u) C'(u) = [U] M (M_elev V) for gamma "1" (constant), "u" or
    "1-u" (M_elev^u and M_elev^(1-u), the thesis' M_elev^(n,v) and M_elev^(n,1-v))."""
    which = {"1": "d", "u": "u", "1-u": "1-u"}[gamma]
    return np.array(_exact_elevation(n, which), dtype=float)
