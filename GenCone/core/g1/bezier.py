"""Bernstein polynomials and tensor-product Bezier patches, as arrays of control points.

A polynomial of degree n on [0, 1] is its n + 1 Bernstein coefficients (any trailing shape: a
scalar function, points in 3D); a patch of degree (n, m) is an (n + 1, m + 1, d) array. The
products, elevations and derivatives here are exact linear maps of the coefficients (matrices),
which is what the G1 conditions need: they are identities between polynomials, imposed
coefficient by coefficient.
"""

from math import comb

import numpy as np


def bernstein(n, t):
    """The Bernstein basis of degree n at the parameters t: (len(t), n + 1)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))[:, None]
    i = np.arange(n + 1)
    binomial = np.array([comb(n, k) for k in range(n + 1)], dtype=float)
    return binomial * t ** i * (1.0 - t) ** (n - i)


def evaluate(coefficients, t):
    """The polynomial (Bernstein coefficients along axis 0) at the parameters t."""
    c = np.asarray(coefficients, dtype=float)
    return np.tensordot(bernstein(len(c) - 1, t), c, axes=(1, 0))


def derivative_matrix(n):
    """(n, n + 1): the Bernstein coefficients of the derivative of a degree-n polynomial,
    n (c[i + 1] - c[i]), degree n - 1."""
    d = np.zeros((max(n, 0), n + 1))
    for i in range(n):
        d[i, i], d[i, i + 1] = -n, n
    return d


def derivative(coefficients):
    c = np.asarray(coefficients, dtype=float)
    return np.tensordot(derivative_matrix(len(c) - 1), c, axes=(1, 0))


def elevation_matrix(n, r=1):
    """(n + r + 1, n + 1): the same polynomial written with degree n + r,
    c'[k] = sum_i C(n, i) C(r, k - i) / C(n + r, k) c[i]."""
    e = np.zeros((n + r + 1, n + 1))
    for k in range(n + r + 1):
        for i in range(max(0, k - r), min(n, k) + 1):
            e[k, i] = comb(n, i) * comb(r, k - i) / comb(n + r, k)
    return e


def elevate(coefficients, r=1):
    c = np.asarray(coefficients, dtype=float)
    return np.tensordot(elevation_matrix(len(c) - 1, r), c, axes=(1, 0))


def product_matrix(a, n):
    """(len(a) + n, n + 1): the Bernstein coefficients of a(t) b(t) for a polynomial b of degree
    n, a (scalar Bernstein coefficients, degree m) fixed: (a b)[k] = sum_(i + j = k)
    C(m, i) C(n, j) / C(m + n, k) a[i] b[j]."""
    a = np.asarray(a, dtype=float)
    m = len(a) - 1
    p = np.zeros((m + n + 1, n + 1))
    for i in range(m + 1):
        for j in range(n + 1):
            p[i + j, j] += comb(m, i) * comb(n, j) / comb(m + n, i + j) * a[i]
    return p


def product(a, b):
    """The Bernstein coefficients of a(t) b(t) (a scalar, b of any trailing shape)."""
    b = np.asarray(b, dtype=float)
    return np.tensordot(product_matrix(a, len(b) - 1), b, axes=(1, 0))


def to_degree(coefficients, n):
    """The polynomial elevated to degree n (at least its own)."""
    c = np.asarray(coefficients, dtype=float)
    if len(c) - 1 > n:
        raise ValueError("a polynomial of degree %d cannot be written with degree %d" % (len(c) - 1, n))
    return elevate(c, n - (len(c) - 1)) if len(c) - 1 < n else c


def patch_evaluate(poles, u, v, du=0, dv=0):
    """Points (or partial derivatives d^(du + dv) / du^du dv^dv) of the tensor-product Bezier
    patch ``poles`` (n + 1, m + 1, d) at the parameter pairs (u[k], v[k]): (len(u), d)."""
    p = np.asarray(poles, dtype=float)
    for _ in range(du):
        p = np.tensordot(derivative_matrix(p.shape[0] - 1), p, axes=(1, 0))
    for _ in range(dv):
        p = np.swapaxes(np.tensordot(derivative_matrix(p.shape[1] - 1), np.swapaxes(p, 0, 1), axes=(1, 0)), 0, 1)
    bu = bernstein(p.shape[0] - 1, u)
    bv = bernstein(p.shape[1] - 1, v)
    return np.einsum("ki,kj,ijd->kd", bu, bv, p)


def boundary(poles, side):
    """The boundary curve of a patch and its cross-boundary derivative there, both as Bernstein
    coefficients along the boundary: ``side`` is "v0", "v1" (curves in u) or "u0", "u1" (curves
    in v). The derivative is d/dv (or d/du) pointing the parameter's way, not into the patch."""
    p = np.asarray(poles, dtype=float)
    if side in ("u0", "u1"):
        p = np.swapaxes(p, 0, 1)
        side = "v" + side[1]
    m = p.shape[1] - 1
    if side == "v0":
        return p[:, 0], m * (p[:, 1] - p[:, 0])
    return p[:, m], m * (p[:, m] - p[:, m - 1])
