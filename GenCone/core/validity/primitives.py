"""Geometric primitives of the validity check: crossings and distances of segments and
triangles, all on arrays of pairs at once."""

import numpy as np

from ..linalg import cross


def segments_cross_2d(p0, p1, q0, q1, eps):
    """Proper crossings of 2D segments p0p1 and q0q1 (arrays (m, 2)); returns (mask, t on p)."""

    def orient(a, b, c):
        return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])

    d1, d2 = orient(q0, q1, p0), orient(q0, q1, p1)
    d3, d4 = orient(p0, p1, q0), orient(p0, p1, q1)
    scale = np.maximum(np.linalg.norm(p1 - p0, axis=1) * np.linalg.norm(q1 - q0, axis=1), 1e-300)
    crossed = (d1 * d2 < -(eps * scale) ** 2) & (d3 * d4 < -(eps * scale) ** 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(crossed, d1 / (d1 - d2), 0.0)
    return crossed, t


def segment_distance(p0, p1, q0, q1):
    """Closest distance between 3D segments, and the parameters (s on p, t on q) there."""
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a = np.sum(d1 * d1, axis=1)
    e = np.sum(d2 * d2, axis=1)
    f = np.sum(d2 * r, axis=1)
    c = np.sum(d1 * r, axis=1)
    b = np.sum(d1 * d2, axis=1)
    denom = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(denom > 1e-30 * np.maximum(a * e, 1e-300), np.clip((b * f - c * e) / denom, 0, 1), 0.0)
        t = np.where(e > 0, (b * s + f) / e, 0.0)
        s = np.where(t < 0, np.where(a > 0, np.clip(-c / a, 0, 1), 0.0), np.where(t > 1, np.where(a > 0, np.clip((b - c) / a, 0, 1), 0.0), s))
    t = np.clip(t, 0, 1)
    gap = (p0 + d1 * s[:, None]) - (q0 + d2 * t[:, None])
    return np.linalg.norm(gap, axis=1), s, t


def _triangle_normals(tris):
    """(ok, unit normal) of triangles (m, 3, 3): ok where the triangle has an area."""
    normal = cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    area2 = np.linalg.norm(normal, axis=1)
    ok = area2 > 1e-300
    return ok, normal / np.where(ok, area2, 1.0)[:, None]


def triangle_distances(ta, tb, below=None):
    """Distances between triangles ta[i] and tb[i] (arrays (m, 3, 3)) that do not cross: the
    least of their nine edge-edge distances and of each vertex's distance to the other's plane
    where it falls inside the other (a vertex's distance to an edge is an edge-edge distance
    already). Triangles that cross (:func:`triangles_cross`) get a distance above 0.

    ``below`` (a number or one per pair): only distances below it are wanted; pairs that are
    surely farther (one triangle on one side of the other's plane, farther than that) get a
    lower bound of their distance instead, at or above ``below``, without the full test."""
    if below is not None and len(ta):
        bound = np.zeros(len(ta))
        for one, other in ((ta, tb), (tb, ta)):
            ok, unit = _triangle_normals(one)
            d = np.einsum("mkj,mj->mk", other - one[:, :1], unit)
            side = np.where((d.min(axis=1) > 0) | (d.max(axis=1) < 0), np.abs(d).min(axis=1), 0.0)
            bound = np.maximum(bound, np.where(ok, side, 0.0))
        far = bound >= below
        if np.any(far):
            out = bound.copy()
            near = ~far
            out[near] = triangle_distances(ta[near], tb[near])
            return out
    best = np.full(len(ta), np.inf)
    if not len(ta):
        return best
    sides = ((0, 1), (1, 2), (2, 0))
    for i, j in sides:
        for k, l in sides:
            best = np.minimum(best, segment_distance(ta[:, i], ta[:, j], tb[:, k], tb[:, l])[0])
    for tri, other in ((ta, tb), (tb, ta)):
        a, b, c = other[:, 0], other[:, 1], other[:, 2]
        ok, unit = _triangle_normals(other)
        for v in range(3):
            x = tri[:, v]
            d = np.sum((x - a) * unit, axis=1)
            inside = ok.copy()
            for u, w in ((a, b), (b, c), (c, a)):
                inside &= np.sum(cross(w - u, x - u) * unit, axis=1) >= 0
            best = np.where(inside, np.minimum(best, np.abs(d)), best)
    return best


def triangles_cross(ta, tb, eps):
    """Whether triangles ta[i] and tb[i] (arrays (m, 3, 3)) cross: an edge of one passes
    strictly through the other (by more than ``eps`` on both sides and inside)."""
    hit = np.zeros(len(ta), dtype=bool)
    for tri, other in ((ta, tb), (tb, ta)):
        a, b, c = other[:, 0], other[:, 1], other[:, 2]
        ok, unit = _triangle_normals(other)
        for i, j in ((0, 1), (1, 2), (2, 0)):
            p, q = tri[:, i], tri[:, j]
            dp = np.sum((p - a) * unit, axis=1)
            dq = np.sum((q - a) * unit, axis=1)
            crossing = ok & (dp * dq < 0) & (np.abs(dp) > eps) & (np.abs(dq) > eps)
            if not np.any(crossing):
                continue
            with np.errstate(divide="ignore", invalid="ignore"):
                w = np.where(crossing, dp / (dp - dq), 0.0)
            x = p + (q - p) * w[:, None]
            # inside the triangle: the three edge functions share the normal's sign, with margin
            inside = crossing.copy()
            for u, v in ((a, b), (b, c), (c, a)):
                edge = cross(v - u, x - u)
                side = np.sum(edge * unit, axis=1) / np.maximum(np.linalg.norm(v - u, axis=1), 1e-300)
                inside &= side > eps
            hit |= inside
    return hit


def crossing_pairs(tris, a, b, eps):
    """Mask of the candidate pairs (a[i], b[i]) of triangles ``tris`` (n, 3, 3) that cross
    (:func:`triangles_cross`). A pair can only cross where one triangle has vertices more than
    ``eps`` on both sides of the other's plane; that is tested first with each triangle's unit
    normal computed once, and only the pairs left go through the full test. (Neighbours on a
    smooth surface, most candidates of a fine grid, lie on one side of each other's plane.)"""
    hit = np.zeros(len(a), dtype=bool)
    if not len(a):
        return hit
    origin = tris[:, 0]
    normal = cross(tris[:, 1] - origin, tris[:, 2] - origin)
    area2 = np.linalg.norm(normal, axis=1)
    unit = normal / np.where(area2 > 1e-300, area2, 1.0)[:, None]
    step = 400000
    for k in range(0, len(a), step):
        ia, ib = a[k:k + step], b[k:k + step]
        maybe = np.zeros(len(ia), dtype=bool)
        for one, other in ((ia, ib), (ib, ia)):
            d = np.einsum("mkj,mj->mk", tris[one] - origin[other][:, None, :], unit[other])
            maybe |= (d.max(axis=1) > eps) & (d.min(axis=1) < -eps)
        idx = np.nonzero(maybe)[0]
        if len(idx):
            hit[k + idx] = triangles_cross(tris[ia[idx]], tris[ib[idx]], eps)
    return hit
