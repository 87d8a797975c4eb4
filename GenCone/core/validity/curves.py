"""Curve rules (thesis IV.2): a profile crossing itself in its (x, y) plane, a trajectory
passing through itself in space."""

import numpy as np

from ..linalg import unit
from .broadphase import aabb_pairs, near_pairs
from .findings import finding
from .primitives import segment_distance, segments_cross_2d


def profile_crossings(spec):
    """Findings of the profiles (main, second, third) that cross themselves in their (x, y)
    plane: a dense polyline of each (and its C0 points), candidate segment pairs from a grid,
    one finding per profile at its first crossing."""
    out = []
    for law, name in ((spec.profile, "profile"), (spec.profile2, "profile 2"), (spec.profile3, "profile 3")):
        if law is None or not hasattr(law, "evaluate") or law.is_constant:
            continue
        p = np.linspace(0.0, 1.0, 1025)
        if law.breaks:
            p = np.union1d(p, np.asarray(law.breaks, dtype=float))
        x, y = law.evaluate(p)
        pts = np.stack([x, y], axis=1)
        seg0, seg1 = pts[:-1], pts[1:]
        keep = np.linalg.norm(seg1 - seg0, axis=1) > 1e-15
        idx = np.nonzero(keep)[0]
        if len(idx) < 3:
            continue
        lo = np.minimum(seg0[idx], seg1[idx])
        hi = np.maximum(seg0[idx], seg1[idx])
        a, b = aabb_pairs(lo, hi)
        far = b - a > 1
        closed = np.linalg.norm(pts[0] - pts[-1]) <= 1e-12
        if closed:
            far &= ~((a == 0) & (b == len(idx) - 1))
        a, b = idx[a[far]], idx[b[far]]
        crossed, t = segments_cross_2d(seg0[a], seg1[a], seg0[b], seg1[b], 1e-9)
        if np.any(crossed):
            k = int(np.nonzero(crossed)[0][0])
            pa = p[a[k]] + t[k] * (p[a[k] + 1] - p[a[k]])
            pb = 0.5 * (p[b[k]] + p[b[k] + 1])
            xa, ya = seg0[a[k]] + t[k] * (seg1[a[k]] - seg0[a[k]])
            out.append(finding(
                "profile-self-intersection",
                "the %s crosses itself at (x=%.4g, y=%.4g), between p=%.4g and p=%.4g: the cone's surface "
                "would pass through itself there; redraw the %s so that it does not cross itself"
                % (name, xa, ya, pa, pb, name), p=pa, x=xa))
    return out


def trajectory_crossings(spec, tol):
    """Findings of the used part of the trajectory passing through itself (within ``tol``):
    a dense polyline, candidate segment pairs from a grid, then the exact closest points by
    Gauss-Newton; one finding, at the closest passage."""
    path = spec.trajectory
    L = path.length
    grid = np.linspace(0.0, 1.0, 1025)
    xs = spec.profile.evaluate(grid)[0]
    s0, s1 = float(np.clip(xs.min(), 0, 1)) * L, float(np.clip(xs.max(), 0, 1)) * L
    if s1 - s0 <= 0:
        return []
    n = 1024
    s = np.linspace(s0, s1, n + 1)
    pts = path.point(s)
    h = (s1 - s0) / n
    lo = np.minimum(pts[:-1], pts[1:]) - 1e-9 * L
    hi = np.maximum(pts[:-1], pts[1:]) + 1e-9 * L
    # the segments whose boxes overlap: their middles are then within h + 2e-9 L of each other
    # along every axis (a chord is no longer than its arc, h), so in neighbouring cells of that
    # size (a hash join linear in the segments; the boxes' sort and sweep paired every segment
    # of a rectangle's side with every one of the opposite side)
    a, b = near_pairs(0.5 * (pts[:-1] + pts[1:]), (h + 2e-9 * L) * (1.0 + 1e-9))
    keep = (a < b) & np.all((lo[a] <= hi[b]) & (lo[b] <= hi[a]), axis=1)
    a, b = a[keep], b[keep]
    closed_loop = path.closed and s0 <= 1e-12 * L and s1 >= L * (1 - 1e-12)
    gap_s = np.abs(s[b] - s[a])
    if closed_loop:
        gap_s = np.minimum(gap_s, L - gap_s)
    far = gap_s > 3.5 * h
    a, b = a[far], b[far]
    if len(a) == 0:
        return []
    dist, ta, tb = segment_distance(pts[a], pts[a + 1], pts[b], pts[b + 1])
    close = dist <= 2 * h
    if not np.any(close):
        return []
    sa = s[a[close]] + ta[close] * h
    sb = s[b[close]] + tb[close] * h
    for _ in range(12):  # Gauss-Newton on |C(sa) - C(sb)|^2, unit tangents as d/ds
        da, db = path.evaluate(sa, 1), path.evaluate(sb, 1)
        ua, ub = unit(da[1]), unit(db[1])
        r = da[0] - db[0]
        g1, g2 = np.sum(r * ua, axis=1), -np.sum(r * ub, axis=1)
        c = -np.sum(ua * ub, axis=1)
        det = 1.0 - c * c
        ok = det > 1e-12
        step_a = np.where(ok, -(g1 - c * g2) / np.where(ok, det, 1.0), -g1)
        step_b = np.where(ok, -(g2 - c * g1) / np.where(ok, det, 1.0), -g2)
        sa = np.clip(sa + step_a, s0, s1)
        sb = np.clip(sb + step_b, s0, s1)
    gap = np.linalg.norm(path.point(sa) - path.point(sb), axis=1)
    sep = np.abs(sa - sb)
    if closed_loop:
        sep = np.minimum(sep, L - sep)
    hits = np.nonzero((gap <= max(tol, 1e-9 * L)) & (sep > 3.5 * h))[0]
    if not len(hits):
        return []
    k = hits[np.argmin(gap[hits])]
    lo_s, hi_s = sorted((float(sa[k]), float(sb[k])))
    where = path.point(np.array([lo_s]))[0]
    return [finding("trajectory-self-intersection",
                    "the trajectory passes through itself at (%.4g, %.4g, %.4g), at s=%.6g mm and again at s=%.6g "
                    "mm (x=%.4g and x=%.4g): a cone along it overlaps itself there; move one of the two passages"
                    % (where[0], where[1], where[2], lo_s, hi_s, lo_s / L, hi_s / L), x=lo_s / L, s=lo_s)]
