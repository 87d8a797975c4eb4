"""Validity of a generalized cone, checked before it is built (thesis chapter IV).

The thesis guards the construction with curve rules (IV.2), a local test comparing the
curvature radius with the section's circumscribed size (IV.3-IV.4) and a global test of each
section against the others by plane-plane lines and polygon intervals (IV.5). GenCone runs the
same families of tests on the exact placed sections, before building, and sharpens them:

* **Local overlap.** Neighbouring sections cross each other exactly where the sweep map
  F(p, y) = T(p) + A(p) y stops being locally one-to-one: where the velocity of a section
  point across its plane, dF/dp . n, changes sign relative to the spine's. For a section in
  the normal plane this is 1 - kappa (w . N) <= 0, "the section reaches the centre of
  curvature on the normal side"; the same test covers mitred corners (the sheared sections),
  twist, orientation keys and morphing, and is linear in y, so the section's boundary points
  decide. A fat section on the convex side passes; the thesis' circumscribed-radius test
  would refuse it.
* **Global overlap.** Each placed section against the others (plane-plane line and the
  intervals the two polygons cut on it, IV.5), only for pairs whose bounding spheres meet and
  that are farther apart along the cone than their own size (closer pairs are the local
  test's business), found with a spatial grid instead of all n^2 pairs.
* **Band overlap.** The case the thesis admits it misses: a section slipping between two
  others. The bands between consecutive sections are triangulated and tested against each
  other (triangle pairs from a spatial grid, segment-triangle crossings).
* **Curve rules.** Self-intersecting profiles (in the (x, y) plane) and trajectories (3D,
  refined to the exact curves), besides the range, orientation and compatibility rules that
  :func:`GenCone.core.cone.validate` raises.

:func:`check_spec` returns every finding instead of raising; :func:`require_valid` raises one
:class:`ValidityError` listing all of them. The rules in ``warn`` are reported as warnings and
do not stop the build (the final guard on the built solid, in the OCC adapter, always holds).
"""

from dataclasses import dataclass
from typing import List, Optional

import numpy as np

from .errors import GenConeError, ValidityError
from .linalg import cross

#: Rules an expert may downgrade to warnings (the input rules and the final guard cannot be).
RULES = ("profile-self-intersection", "trajectory-self-intersection", "local-overlap", "global-overlap",
         "band-overlap")
INPUT_RULE = "input"

#: A section point whose across-plane speed falls below this fraction of the spine's counts as
#: reaching the centre of curvature (0 is the exact fold; the margin covers the sampling).
LOCAL_MARGIN = 0.02


@dataclass
class Finding:
    """One violated rule: where (profile parameter p, trajectory fraction x, arc length s) and why."""

    rule: str
    message: str
    severity: str = "error"
    p: Optional[float] = None
    x: Optional[float] = None
    s: Optional[float] = None

    def __str__(self):
        return "%s%s: %s" % (self.rule, " (warning)" if self.severity == "warning" else "", self.message)

    def as_dict(self):
        return {"rule": self.rule, "severity": self.severity, "message": self.message, "p": self.p, "x": self.x,
                "s": self.s}


def check_spec(spec, warn=()):
    """All findings for the cone ``spec`` (a :class:`ConeSpec`), without building anything."""
    return _Checker(spec, warn).run()


def require_valid(spec, warn=()):
    """Raise :class:`ValidityError` (listing every error found) unless ``spec`` passes; returns
    the findings (warnings only, then)."""
    findings = check_spec(spec, warn)
    errors = [f for f in findings if f.severity == "error"]
    if errors:
        raise ValidityError(format_findings(errors), findings)
    return findings


def format_findings(findings):
    if len(findings) == 1:
        return str(findings[0])
    return "%d problems: " % len(findings) + "; ".join("(%d) %s" % (i + 1, f) for i, f in enumerate(findings))


# --------------------------------------------------------------------------- geometry helpers


def aabb_pairs(lo, hi, cell=None):
    """Index pairs (a, b), a < b, of boxes [lo, hi] (n, d) that overlap, from uniform grids.

    One grid suits boxes of about one size. Many boxes far smaller than the cells crowd into a
    few of them and make every pair there a candidate (the 1,600 tiny triangles of a cone
    closing to a point: 1.3 million candidates for 0.1 million pairs). So boxes smaller than an
    eighth of the median (when there are at least 64) get their own grid, and the pairs between
    the two sizes are joined on the large boxes' cells without pairing small with small."""
    n, d = lo.shape
    if n < 2:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    split = _size_split(lo, hi)
    if split is None:
        return _grid_pairs(lo, hi, cell)
    si, li = split
    a1, b1 = aabb_pairs(lo[si], hi[si])
    a2, b2 = aabb_pairs(lo[li], hi[li], cell)
    a3, b3 = _cross_pairs(lo[si], hi[si], lo[li], hi[li])
    a = np.concatenate([si[a1], li[a2], si[a3]])
    b = np.concatenate([si[b1], li[b2], li[b3]])
    return np.minimum(a, b), np.maximum(a, b)


def aabb_pair_runs(lo, hi, cell=None):
    """The pairs of :func:`aabb_pairs` in runs (a, b), in no particular order, with never more
    than about _PAIR_RUN candidates in memory: for a caller that can stop early. The triangles
    of a cone folding through itself crowd into a few cells: fuzz case 5323 (a section reaching
    the centre of curvature of a tight bend) has 135 million overlapping pairs, which took 9 GB
    at once."""
    if len(lo) < 2:
        return
    split = _size_split(lo, hi)
    if split is None:
        yield from _grid_pair_runs(lo, hi, cell)
        return
    si, li = split
    for a, b in aabb_pair_runs(lo[si], hi[si]):
        yield si[a], si[b]
    for a, b in aabb_pair_runs(lo[li], hi[li], cell):
        yield li[a], li[b]
    for i, j in _cross_pair_runs(lo[si], hi[si], lo[li], hi[li]):
        a, b = si[i], li[j]
        yield np.minimum(a, b), np.maximum(a, b)


def _size_split(lo, hi):
    """(small, large) box indices when the small boxes get a grid of their own (see
    :func:`aabb_pairs`), else None."""
    extent = np.max(hi - lo, axis=1)
    small = extent < 0.125 * float(np.median(extent))
    if small.sum() < 64 or small.all():
        return None
    return np.flatnonzero(small), np.flatnonzero(~small)


def _sorted_pairs(runs, n):
    """The pairs of ``runs`` (each pair once) in one pair of arrays, ordered by a * n + b."""
    runs = list(runs)
    if not runs:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    a = np.concatenate([r[0] for r in runs]).astype(np.int64)
    b = np.concatenate([r[1] for r in runs]).astype(np.int64)
    order = np.argsort(a * n + b)
    return a[order], b[order]


def _cells(lo, hi, cell):
    """(owner, cells): the integer cell (m, d) of each grid cell of size ``cell`` that a box
    [lo, hi] touches, and the index of its box (m,)."""
    c0 = np.floor(lo / cell).astype(np.int64)
    span = np.floor(hi / cell).astype(np.int64) - c0 + 1
    count = np.prod(span, axis=1)
    owner = np.repeat(np.arange(len(lo)), count)
    local = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
    cells = np.empty((len(owner), lo.shape[1]), dtype=np.int64)
    for axis in range(lo.shape[1]):
        size = span[owner, axis]
        cells[:, axis] = c0[owner, axis] + local % size
        local //= size
    return owner, cells


def _cell_keys(*cell_sets):
    """One int64 key per cell, comparable across the given arrays of cells (m_i, d)."""
    both = np.concatenate(cell_sets)
    base = both.min(axis=0)
    dims = both.max(axis=0) - base + 1
    out = []
    for cells in cell_sets:
        key = np.zeros(len(cells), dtype=np.int64)
        for axis in range(cells.shape[1]):
            key = key * dims[axis] + (cells[:, axis] - base[axis])
        out.append(key)
    return out


_PAIR_RUN = 2000000  # candidate pairs of a grid in memory at once (~0.2 GB)


def _runs(more):
    """Slices [e0, e1) of entries whose ``more`` (candidates each) sum to at most _PAIR_RUN
    (or one entry, when it alone has more)."""
    total = np.cumsum(more)
    e0 = 0
    while e0 < len(more):
        done = int(total[e0 - 1]) if e0 else 0
        e1 = max(e0 + 1, int(np.searchsorted(total, done + _PAIR_RUN, side="right")))
        yield e0, e1
        e0 = e1


def _in_own_cell(lo_a, lo_b, cell, cells):
    """Whether ``cells`` (m, d) is the cell of the low corner of boxes a and b's overlap: the
    one cell, of all those both boxes touch, where the pair is kept, so it comes once without
    a unique over all candidates."""
    return np.all(np.floor(np.maximum(lo_a, lo_b) / cell).astype(np.int64) == cells, axis=1)


def _cross_pairs(slo, shi, llo, lhi):
    """Overlapping pairs (i small, j large) of two box sets, on a grid of the large boxes'
    median size: each small box meets the large boxes of its few cells, never the other small
    ones."""
    return _sorted_pairs(_cross_pair_runs(slo, shi, llo, lhi), len(llo))


def _cross_pair_runs(slo, shi, llo, lhi):
    """:func:`_cross_pairs` in runs of at most ~_PAIR_RUN candidates: boxes crowding into a few
    cells (a cone closing to a point) give many more, which must not all be in memory at once."""
    cell = max(float(np.median(np.max(lhi - llo, axis=1))), 1e-300)
    while True:  # coarser cells until the boxes touch at most ~16 cells each on average (see _grid_pairs)
        touched = sum(int(np.prod(np.floor(h / cell).astype(np.int64) - np.floor(l / cell).astype(np.int64) + 1,
                                  axis=1).sum()) for l, h in ((slo, shi), (llo, lhi)))
        if touched <= 16 * (len(slo) + len(llo)) + 64:
            break
        cell *= 2.0
    so, sc = _cells(slo, shi, cell)
    lo_, lc = _cells(llo, lhi, cell)
    sk, lk = _cell_keys(sc, lc)
    order = np.argsort(lk, kind="stable")
    lk, lo_ = lk[order], lo_[order]
    first = np.searchsorted(lk, sk, side="left")
    count = np.searchsorted(lk, sk, side="right") - first
    for start, stop in _runs(count):
        c, f = count[start:stop], first[start:stop]
        i = np.repeat(so[start:stop], c)
        j = lo_[np.repeat(f, c) + (np.arange(int(c.sum())) - np.repeat(np.cumsum(c) - c, c))]
        ok = np.all((slo[i] <= lhi[j]) & (llo[j] <= shi[i]), axis=1)
        ok &= _in_own_cell(slo[i], llo[j], cell, np.repeat(sc[start:stop], c, axis=0))
        yield i[ok], j[ok]


def _grid_pairs(lo, hi, cell=None):
    """:func:`aabb_pairs` on one uniform grid (cells of ``cell``, by default the 90th percentile
    of the box sizes)."""
    return _sorted_pairs(_grid_pair_runs(lo, hi, cell), len(lo))


def _grid_pair_runs(lo, hi, cell=None):
    """:func:`_grid_pairs` in runs of at most ~_PAIR_RUN candidates (pairs of boxes in one cell)."""
    n, d = lo.shape
    if n < 2:
        return
    extent = np.max(hi - lo, axis=1)
    if cell is None:
        cell = float(np.percentile(extent, 90))
    whole = float(np.max(np.max(hi, axis=0) - np.min(lo, axis=0)))
    cell = max(cell, whole / 256.0, 1e-300)
    while True:  # coarser cells until the boxes touch at most ~16 cells each on average
        span = np.floor(hi / cell).astype(np.int64) - np.floor(lo / cell).astype(np.int64) + 1
        if np.prod(span, axis=1).sum() <= 16 * n + 64:
            break
        cell *= 2.0
    owner, cells = _cells(lo, hi, cell)
    key = _cell_keys(cells)[0]
    order = np.argsort(key, kind="stable")
    key, owner, cells = key[order], owner[order], cells[order]
    starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
    sizes = np.diff(np.r_[starts, len(key)])
    group = np.repeat(np.arange(len(starts)), sizes)
    more = sizes[group] - 1 - (np.arange(len(key)) - starts[group])  # later entries of the same cell
    for e0, e1 in _runs(more):
        m = more[e0:e1]
        first = np.repeat(np.arange(e0, e1), m)
        second = first + 1 + (np.arange(int(m.sum())) - np.repeat(np.cumsum(m) - m, m))
        a, b = owner[first], owner[second]
        ok = np.all((lo[a] <= hi[b]) & (lo[b] <= hi[a]), axis=1) & (a != b)
        ok &= _in_own_cell(lo[a], lo[b], cell, cells[first])
        a, b = a[ok], b[ok]
        yield np.minimum(a, b), np.maximum(a, b)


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


#: :func:`surface_crossings` stops counting here: so many crossings are a fold, not the chords
#: of flat triangles, and need no finer look
CROSSINGS_ENOUGH = 200


def surface_crossings(patches, per_span=4, min_cols=48):
    """The number of crossing triangle pairs of a fine grid on B-spline patches, confirmed: a
    few crossings (fewer than :data:`CROSSINGS_ENOUGH`) are looked for again on a grid twice as
    fine, whose count is returned. Flat triangles on curved faces that pass close to each other
    can cross where the faces do not; a true crossing stays at every resolution (fuzz case 1944:
    18, 9, then 0 crossings at 2, 4 and 8 cuts per span, and OCC's check passes). A true fold
    gives many crossings: counting stops once there are that many (:func:`crossings_text` says
    "at least"), and they are not refined (the finer grid would take much memory). See
    :func:`_grid_crossings`."""
    count = _grid_crossings(patches, per_span, min_cols, CROSSINGS_ENOUGH)
    if 0 < count < CROSSINGS_ENOUGH:
        count = _grid_crossings(patches, 2 * per_span, 2 * min_cols, CROSSINGS_ENOUGH)
    return count


def crossings_text(count):
    """'N crossing facets' for a count of :func:`surface_crossings` ('at least N' where it
    stopped counting)."""
    return "%s%d crossing facets" % ("at least " if count >= CROSSINGS_ENOUGH else "", count)


def _grid_crossings(patches, per_span=4, min_cols=48, enough=None):
    """The number of crossing triangle pairs of a fine grid on B-spline patches (each knot span
    cut in ``per_span``, at least ``min_cols`` columns around), pairs sharing a vertex excepted
    (vertices are identified by position, so neighbours across patch boundaries are known).

    Unlike the check, which looks at the exact placed sections within a window along the cone,
    this looks at the surface actually built, everywhere, so it is the guard's first stage when
    a rule has been downgraded to a warning: OCC's boolean check can take minutes on a surface
    that folds through itself, this takes about a second. (OCC's boolean check does not look
    for a face folding through itself, and its tessellation of strongly stretched faces crosses
    itself where the faces do not, so neither could serve here.)"""
    from .bspline import evaluate_poles

    tris = []
    for patch in patches:
        ku = np.unique(patch.u_knots[patch.u_degree:len(patch.u_knots) - patch.u_degree])
        kv = np.unique(patch.v_knots[patch.v_degree:len(patch.v_knots) - patch.v_degree])
        us = np.unique(np.concatenate([np.linspace(a, b, per_span + 1) for a, b in zip(ku[:-1], ku[1:])]))
        rows = evaluate_poles(patch.u_knots, patch.u_degree, patch.poles, us)[0].transpose(1, 0, 2)
        spans = max(len(kv) - 1, 1)
        nv = max(min_cols // spans, per_span)
        if nv > per_span:
            # no finer across than along: long thin triangles have boxes that overlap many others,
            # which made the pairs, not the triangles, the cost (a star swept along an arc: 36
            # candidate pairs per triangle, 10 s). The step along is measured on a coarse grid.
            vs = np.unique(np.concatenate([np.linspace(a, b, per_span + 1) for a, b in zip(kv[:-1], kv[1:])]))
            coarse = evaluate_poles(patch.v_knots, patch.v_degree, rows, vs)[0]
            along = float(np.median(np.linalg.norm(np.diff(coarse, axis=1), axis=2)))
            across = float(np.median(np.linalg.norm(np.diff(coarse, axis=0), axis=2).sum(axis=0))) / spans
            if along > 0:
                nv = int(np.clip(np.ceil(across / along), per_span, nv))
        vs = np.unique(np.concatenate([np.linspace(a, b, nv + 1) for a, b in zip(kv[:-1], kv[1:])]))
        grid = evaluate_poles(patch.v_knots, patch.v_degree, rows, vs)[0].transpose(1, 0, 2)
        a, b, c, d = grid[:-1, :-1], grid[1:, :-1], grid[1:, 1:], grid[:-1, 1:]
        tris.append(np.stack([a, b, c], axis=2).reshape(-1, 3, 3))
        tris.append(np.stack([a, c, d], axis=2).reshape(-1, 3, 3))
    tris = np.concatenate(tris)
    size = float(np.ptp(tris.reshape(-1, 3), axis=0).max())
    area = np.linalg.norm(cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1)
    tris = tris[area > 1e-16 * size ** 2]
    flat = np.round(tris.reshape(-1, 3) / (1e-7 * size)).astype(np.int64)
    ids = np.unique(flat, axis=0, return_inverse=True)[1].reshape(-1, 3)
    lo, hi = tris.min(axis=1), tris.max(axis=1)
    # cells of the median box: the default (90th percentile) crowds a folded grid's cells (2 s
    # instead of 6 s on fuzz case 2011)
    count = 0
    keys = None
    for a, b in aabb_pair_runs(lo, hi, cell=float(np.median(np.max(hi - lo, axis=1)))):
        shared = np.zeros(len(a), dtype=bool)
        for i in range(3):
            for j in range(3):
                shared |= ids[a, i] == ids[b, j]
        a, b = a[~shared], b[~shared]
        hit = crossing_pairs(tris, a, b, 1e-9 * size)
        a, b = a[hit], b[hit]
        # neighbours once removed (a vertex of one joined by a grid edge to a vertex of the
        # other) are not counted: where two faces meet at a concave crease, their flat triangles
        # next to the common edge cut through each other by their chord error at any resolution,
        # while the faces meet only on the edge (fuzz case 2559, a twisted star: 31 then 30
        # crossings, all along two shared edges; OCC's sections of those faces are exactly the
        # shared edges). A real crossing goes on past one ring of triangles.
        if len(a):
            if keys is None:
                edges = np.concatenate([ids[:, [0, 1]], ids[:, [1, 2]], ids[:, [2, 0]]])
                n_ids = int(ids.max()) + 1
                keys = np.unique(np.minimum(edges[:, 0], edges[:, 1]) * n_ids + np.maximum(edges[:, 0], edges[:, 1]))
            near = np.zeros(len(a), dtype=bool)
            for i in range(3):
                for j in range(3):
                    u, v = ids[a, i], ids[b, j]
                    near |= np.isin(np.minimum(u, v) * n_ids + np.maximum(u, v), keys)
            count += int(np.count_nonzero(~near))
        if enough is not None and count >= enough:
            break  # a fold: its pairs need not all be looked at (nor be in memory at once)
    return count


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0, n, 1.0)


# --------------------------------------------------------------------------- the checker


def _face_crossings(face, first, second, eps, margin):
    """Which bands between rows ``first[i]`` and ``second[i]`` (each (K, 3), closed polygons)
    cross a planar polygonal face, and which come within ``margin`` of crossing it.

    ``face`` is (centre, unit normal, e1, e2, polygon (K, 3)). A band's triangles that have
    vertices on both sides of the plane meet it in a segment; the band crosses the face when
    a segment has an end inside the polygon (even-odd) or crosses one of its sides. "Near":
    the same with the plane moved ``margin`` to either side and the polygon grown by
    ``margin``."""
    c, n, e1, e2, poly = face
    m, k = first.shape[:2]
    j = np.arange(k)
    j1 = (j + 1) % k
    tris = np.concatenate([np.stack([first[:, j], second[:, j], second[:, j1]], axis=2),
                           np.stack([first[:, j], second[:, j1], first[:, j1]], axis=2)], axis=1)  # (m, 2k, 3, 3)
    tri_band = np.repeat(np.arange(m), 2 * k)
    tris = tris.reshape(-1, 3, 3)
    d = (tris - c) @ n
    d = np.where(np.abs(d) <= eps, eps, d)  # a vertex on the plane counts on its + side
    p2 = np.stack([(poly - c) @ e1, (poly - c) @ e2], axis=1)
    q0, q1 = p2, np.roll(p2, -1, axis=0)
    kp = len(p2)
    results = []
    for shift in ((0.0,) if margin <= 0 else (0.0, margin)):
        hit = np.zeros(m, dtype=bool)
        # near: the plane moved either way, and left where it is (a band crossing it just
        # outside the polygon, thinner than the margin, crosses neither moved plane)
        for sign in ((0.0,) if shift == 0 else (1.0, 0.0, -1.0)):
            dd = d - sign * shift
            crossing = (dd.max(axis=1) > 0) & (dd.min(axis=1) < 0)
            if not np.any(crossing):
                continue
            t, dc, bands = tris[crossing], dd[crossing], tri_band[crossing]
            cuts, has = [], []
            for a, b in ((0, 1), (1, 2), (2, 0)):
                flip = dc[:, a] * dc[:, b] < 0
                w = dc[:, a] / np.where(flip, dc[:, a] - dc[:, b], 1.0)
                cuts.append(t[:, a] + (t[:, b] - t[:, a]) * w[:, None])
                has.append(flip)
            cuts, has = np.stack(cuts, axis=1), np.stack(has, axis=1)
            order = np.argsort(~has, axis=1, kind="stable")[:, :2]
            seg = np.take_along_axis(cuts, order[:, :, None], axis=1) - c  # (r, 2, 3)
            s2 = np.stack([seg @ e1, seg @ e2], axis=2)  # (r, 2, 2)
            inside_any = np.zeros(len(s2), dtype=bool)
            step = max(1, 200000 // kp)
            for lo in range(0, len(s2), step):
                part = s2[lo:lo + step]
                r = len(part)
                inside = np.zeros(r, dtype=bool)
                for v in range(2):
                    x, y = part[:, v, 0:1], part[:, v, 1:2]
                    straddle = (q0[None, :, 1] > y) != (q1[None, :, 1] > y)
                    with np.errstate(divide="ignore", invalid="ignore"):
                        xint = q0[None, :, 0] + (y - q0[None, :, 1]) * (q1[None, :, 0] - q0[None, :, 0]) / (q1[None, :, 1] - q0[None, :, 1])
                    inside |= (np.sum(straddle & (x < xint), axis=1) % 2) == 1
                a0, a1 = np.repeat(part[:, 0], kp, axis=0), np.repeat(part[:, 1], kp, axis=0)
                b0, b1 = np.tile(q0, (r, 1)), np.tile(q1, (r, 1))
                if shift == 0:
                    crosses = segments_cross_2d(a0, a1, b0, b1, 1e-9)[0]
                else:  # within the margin of a side of the polygon counts too
                    z = np.zeros((len(a0), 1))
                    crosses = segment_distance(np.c_[a0, z], np.c_[a1, z], np.c_[b0, z], np.c_[b1, z])[0] < shift
                inside_any[lo:lo + r] = inside | crosses.reshape(r, kp).any(axis=1)
            hit[np.unique(bands[inside_any])] = True
        results.append(hit)
    return results[0], (results[1] if len(results) > 1 else results[0])


class _Checker:
    MAX_ROWS = 720

    def __init__(self, spec, warn=()):
        self.spec = spec
        self.warn = set(warn)
        self.findings: List[Finding] = []

    def add(self, rule, message, p=None, x=None, s=None):
        severity = "warning" if rule in self.warn else "error"
        self.findings.append(Finding(rule, message, severity, None if p is None else float(p),
                                     None if x is None else float(x), None if s is None else float(s)))

    def run(self):
        from . import cone

        spec = self.spec
        try:
            self.tol = cone.validate(spec)
        except GenConeError as err:
            self.findings.append(Finding(INPUT_RULE, str(err)))
            return self.findings
        self.length = spec.trajectory.length
        self._profiles()
        self._trajectory()
        try:
            self._rows()
        except GenConeError as err:
            self.findings.append(Finding(INPUT_RULE, str(err)))
            return self.findings
        self._local()
        self._global()
        self._turnbacks()
        return self.findings

    # ------------------------------------------------------------------- curve rules
    def _profiles(self):
        spec = self.spec
        for law, name in ((spec.profile, "profile"), (spec.profile2, "profile 2"), (spec.profile3, "profile 3")):
            if law is None or not hasattr(law, "evaluate") or type(law).__name__ == "ConstantProfile":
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
                self.add("profile-self-intersection",
                         "the %s crosses itself at (x=%.4g, y=%.4g), between p=%.4g and p=%.4g: the cone's surface "
                         "would pass through itself there; redraw the %s so that it does not cross itself"
                         % (name, xa, ya, pa, pb, name), p=pa, x=xa)

    def _trajectory(self):
        """Self-intersection of the used part of the trajectory: a dense polyline, candidate
        segment pairs from a grid, then the exact closest points by Gauss-Newton."""
        spec = self.spec
        path = spec.trajectory
        L = self.length
        grid = np.linspace(0.0, 1.0, 1025)
        xs = spec.profile.evaluate(grid)[0]
        s0, s1 = float(np.clip(xs.min(), 0, 1)) * L, float(np.clip(xs.max(), 0, 1)) * L
        if s1 - s0 <= 0:
            return
        n = 1024
        s = np.linspace(s0, s1, n + 1)
        pts = path.point(s)
        h = (s1 - s0) / n
        lo = np.minimum(pts[:-1], pts[1:]) - 1e-9 * L
        hi = np.maximum(pts[:-1], pts[1:]) + 1e-9 * L
        a, b = aabb_pairs(lo, hi)
        closed_loop = path.closed and s0 <= 1e-12 * L and s1 >= L * (1 - 1e-12)
        gap_s = np.abs(s[b] - s[a])
        if closed_loop:
            gap_s = np.minimum(gap_s, L - gap_s)
        far = gap_s > 3.5 * h
        a, b = a[far], b[far]
        if len(a) == 0:
            return
        dist, ta, tb = segment_distance(pts[a], pts[a + 1], pts[b], pts[b + 1])
        close = dist <= 2 * h
        if not np.any(close):
            return
        sa = s[a[close]] + ta[close] * h
        sb = s[b[close]] + tb[close] * h
        for _ in range(12):  # Gauss-Newton on |C(sa) - C(sb)|^2, unit tangents as d/ds
            da, db = path.evaluate(sa, 1), path.evaluate(sb, 1)
            ua, ub = _unit(da[1]), _unit(db[1])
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
        hits = np.nonzero((gap <= max(self.tol, 1e-9 * L)) & (sep > 3.5 * h))[0]
        if len(hits):
            k = hits[np.argmin(gap[hits])]
            lo_s, hi_s = sorted((float(sa[k]), float(sb[k])))
            where = path.point(np.array([lo_s]))[0]
            self.add("trajectory-self-intersection",
                     "the trajectory passes through itself at (%.4g, %.4g, %.4g), at s=%.6g mm and again at s=%.6g mm "
                     "(x=%.4g and x=%.4g): a cone along it overlaps itself there; move one of the two passages"
                     % (where[0], where[1], where[2], lo_s, hi_s, lo_s / L, hi_s / L), x=lo_s / L, s=lo_s)

    # ------------------------------------------------------------------- placed sections
    def _section_points(self, factor=1):
        """Boundary points of the section in its own coordinates, or the morph's basis;
        ``factor`` times denser than the check's own (for the second looks), computed once."""
        memo = self.__dict__.setdefault("_section_memo", {})
        if factor not in memo:
            memo[factor] = self._sample_section(factor)
        return memo[factor]

    @staticmethod
    def _curve_params(curve, factor=1):
        """Where the check samples a section curve: 4 sides on a straight one, else 8 per knot
        span (24 to 96); ``factor`` times as many."""
        lo, hi = curve.domain
        if curve.is_straight():
            return np.linspace(lo, hi, 4 * factor + 1)
        spans = max(1, len(np.unique(curve.knots[(curve.knots >= lo) & (curve.knots <= hi)])) - 1)
        return np.linspace(lo, hi, factor * int(np.clip(8 * spans, 24, 96)) + 1)

    def _sample_section(self, factor):
        from .cone import SectionPiece
        from .morph import plan_morph

        spec = self.spec
        if spec.sections:
            size = max(float(np.ptp(np.concatenate([c.poles for c in sec.curves]), axis=0).max())
                       for _, sec in [(0.0, spec.section)] + list(spec.sections))
            plan = plan_morph([(0.0, spec.section)] + list(spec.sections), max(1e-3 * size, self.tol), 3)
            pieces = [SectionPiece(d, k, pl[0], per, plan.error) for d, k, pl, per in
                      zip(plan.degrees, plan.knots, plan.poles, plan.periodic)]
            basis = []
            for pc in pieces:
                lo, hi = pc.knots[pc.degree], pc.knots[len(pc.knots) - pc.degree - 1]
                spans = max(1, len(np.unique(pc.knots[pc.degree:len(pc.knots) - pc.degree])) - 1)
                u = np.linspace(lo, hi, factor * min(8 * spans, 64) + 1)
                eye = np.eye(len(pc.poles))
                from .bspline import evaluate_poles
                basis.append(evaluate_poles(pc.knots, pc.degree, eye, u)[0])  # (n_u, K_piece)
            return pieces, plan, basis
        pts = np.concatenate([curve(self._curve_params(curve, factor)) for curve in spec.section.curves])
        keep = np.r_[True, np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-12 * max(1.0, float(np.abs(pts).max()))]
        pts = pts[keep]
        if spec.section.closed and len(pts) > 2 and np.linalg.norm(pts[-1] - pts[0]) <= 1e-9 * max(1.0, float(np.abs(pts).max())):
            pts = pts[:-1]
        piece = SectionPiece(1, np.r_[0.0, np.arange(len(pts)), len(pts) - 1.0], pts, False, 0.0)
        return [piece], None, None

    def _section_midpoints(self):
        """A section (as :meth:`_section_points` gives) of the points halfway along each side of
        the check's section polygon, in its order (side j joins points j and j + 1; closed: the
        last joins the first); None where they do not line up with the polygon's sides."""
        spec = self.spec
        pieces, plan, basis = self.pieces, self.plan, self.basis
        k = sum(len(b) for b in basis) if plan is not None else len(pieces[0].poles)
        sides = k if spec.section.closed else k - 1
        if plan is not None:
            from .bspline import evaluate_poles

            mids = []
            for n, (pc, b) in enumerate(zip(pieces, basis)):
                lo, hi = pc.knots[pc.degree], pc.knots[len(pc.knots) - pc.degree - 1]
                u = np.linspace(lo, hi, len(b))
                eye = np.eye(len(pc.poles))
                rows = [evaluate_poles(pc.knots, pc.degree, eye, 0.5 * (u[:-1] + u[1:]))[0]]
                if spec.section.closed or n + 1 < len(pieces):
                    rows.append(b[-1:])  # the side from this piece's end to the next one's start
                mids.append(np.concatenate(rows))
            if sum(len(m) for m in mids) != sides:
                return None
            return pieces, plan, mids
        pts = []
        for curve in spec.section.curves:
            u = self._curve_params(curve)
            pts.append(curve(0.5 * (u[:-1] + u[1:])))
        pts = np.concatenate(pts)
        if len(pts) != sides:
            return None  # a side dropped as too short: the sides no longer line up
        from .cone import SectionPiece

        return [SectionPiece(1, np.r_[0.0, np.arange(len(pts)), len(pts) - 1.0], pts, False, 0.0)], None, None

    def _band_slack(self, pts, rows_p, ring):
        """How far the check's bands between consecutive rows ``pts`` (n, K, 3) can be off the
        cone, per band: 1.25 times the sum of the middle row's distance from the average of the
        two rows, the sections' sides' distance from their chords at their middle, and the
        quads' twist (a quad's two triangles against its bilinear patch, a quarter of
        P00 - P10 - P01 + P11). Each is the largest deviation of its kind for smooth surfaces
        (which are close to quadratic at this spacing); at most 4 times BAND_SLACK of the size
        and BAND_SLACK of the size where the sections' sides cannot be lined up."""
        ends = np.r_[rows_p[1:], 1.0] if ring else rows_p[1:]
        mid_rows = self._positions(0.5 * (rows_p[:len(ends)] + ends))[0]
        nxt = np.roll(pts, -1, axis=0)[:len(ends)]
        row_dev = np.linalg.norm(mid_rows - 0.5 * (pts[:len(ends)] + nxt), axis=2).max(axis=1)
        quad = pts[:len(ends)] - np.roll(pts[:len(ends)], -1, axis=1) - nxt + np.roll(nxt, -1, axis=1)
        closed_section = self.spec.section.closed
        if not closed_section:
            quad = quad[:, :-1]
        twist = 0.25 * np.linalg.norm(quad, axis=2).max(axis=1)
        mids = self._section_midpoints()
        if mids is None:
            return np.full(len(ends), self.BAND_SLACK * self.size)
        side_mid = self._positions(rows_p, mids)[0]
        chord = 0.5 * (pts + np.roll(pts, -1, axis=1))
        sag = np.linalg.norm(side_mid - chord[:, :side_mid.shape[1]], axis=2).max(axis=1)
        sag = np.maximum(sag, np.roll(sag, -1))[:len(ends)] if ring else np.maximum(sag[:-1], sag[1:])
        slack = 1.25 * (row_dev + sag + twist) + 1e-6 * self.size
        return np.minimum(slack, 4.0 * self.BAND_SLACK * self.size)

    def _positions(self, p, section=None):
        """Placed boundary points (m, K, 3), spine points (m, 3), section-plane normals (m, 3).
        ``section``: other (pieces, plan, basis) of :meth:`_section_points` than the check's."""
        pieces, plan, basis = section if section is not None else (self.pieces, self.plan, self.basis)
        origin, maps = self.sampler.placement(p)
        if plan is None:
            pts = origin[:, None, :] + np.einsum("mij,kj->mki", maps, pieces[0].poles)
        else:
            tracks = self.sampler.tracks(p)
            pts = np.concatenate([np.einsum("uk,mkd->mud", B, tracks[:, sl]) for B, sl in
                                  zip(basis, self.sampler.slices)], axis=1)
        normal = _unit(cross(maps[:, :, 0], maps[:, :, 1]))
        return pts, origin, normal

    def _rows(self):
        """Placed sections at profile parameters dense enough that consecutive ones are joined
        by nearly straight, nearly parallel moves: a midpoint is added wherever the placed
        midpoint section is off the average of its neighbours by 2 % of the section's size or
        the section plane turns by more than 0.2 rad (repeatedly, at most MAX_ROWS rows)."""
        from .cone import ConeSampler, _break_parameters

        spec = self.spec
        self.pieces, self.plan, self.basis = self._section_points()
        self.sampler = ConeSampler(spec, self.pieces, self.plan)
        bounds = [0.0] + _break_parameters(spec, self.length, self.sampler.frames.breaks) + [1.0]
        self.segments = list(zip(bounds[:-1], bounds[1:]))
        per = max(4, int(np.ceil(32 / max(len(self.segments), 1))))
        ps = [np.linspace(a, b, per + 1) for a, b in self.segments]
        flat = np.concatenate(ps)
        pts, origin, normal = self._positions(flat)
        cut = np.cumsum([len(p) for p in ps])[:-1]
        rows = [list(zip(*x)) for x in zip(np.split(pts, cut), np.split(origin, cut), np.split(normal, cut))]
        size = max(float(np.linalg.norm(pts - origin[:, None, :], axis=2).max()), 1e-9 * self.length, 1e-300)
        total = len(flat)
        pending = [np.ones(len(p) - 1, dtype=bool) for p in ps]
        for _ in range(12):
            mids = [0.5 * (p[:-1] + p[1:])[todo] for p, todo in zip(ps, pending)]
            count = sum(len(m) for m in mids)
            if count == 0 or total >= self.MAX_ROWS:
                break
            mp, mo, mn = self._positions(np.concatenate(mids))
            offset = 0
            for k, (p, todo, m) in enumerate(zip(ps, pending, mids)):
                at = np.nonzero(todo)[0]
                r = rows[k]
                pts_k = np.array([q[0] for q in r])
                nor_k = np.array([q[2] for q in r])
                new_pts, new_o, new_n = mp[offset:offset + len(m)], mo[offset:offset + len(m)], mn[offset:offset + len(m)]
                offset += len(m)
                chord = 0.5 * (pts_k[at] + pts_k[at + 1])
                off = np.linalg.norm(new_pts - chord, axis=2).max(axis=1)
                turn = np.arccos(np.clip(np.sum(nor_k[at] * nor_k[at + 1], axis=1), -1, 1))
                need = (off > 0.02 * size) | (turn > 0.2)
                # keep every evaluated midpoint (it is exact), refine further only where needed
                merged_p = np.concatenate([p, m])
                order = np.argsort(merged_p, kind="stable")
                merged_rows = r + list(zip(new_pts, new_o, new_n))
                rows[k] = [merged_rows[o] for o in order]
                flags = np.zeros(len(merged_p), dtype=bool)  # flags of intervals starting at each row
                flags[at] = need
                flags[len(p):] = need
                ps[k] = merged_p[order]
                pending[k] = flags[order][:-1]
                total += len(m)
        self.row_p = ps
        self.row_data = [tuple(np.array([q[c] for q in r]) for c in range(3)) for r in rows]
        self.size = size

    # ------------------------------------------------------------------- local overlap
    def _local(self):
        """Consecutive placed sections (i, i+1) of one segment: the move of each boundary point
        across the plane of section i, against the spine's; exact for circular motion."""
        spec = self.spec
        path = spec.trajectory
        bad_runs = []
        for (a, b), p, (pts, origin, normal) in zip(self.segments, self.row_p, self.row_data):
            if len(p) < 2:
                continue
            g0 = np.sum((origin[1:] - origin[:-1]) * normal[:-1], axis=1)
            g = np.einsum("mkd,md->mk", pts[1:] - pts[:-1], normal[:-1])
            g0b = np.sum((origin[1:] - origin[:-1]) * normal[1:], axis=1)
            gb = np.einsum("mkd,md->mk", pts[1:] - pts[:-1], normal[1:])
            ref = np.abs(g0)
            moving = ref > 1e-3 * max(float(ref.max()), 1e-300)
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = np.where(moving[:, None], g / np.where(moving, g0, 1.0)[:, None], 1.0)
                ratio_b = np.where(moving[:, None], gb / np.where(moving, g0b, 1.0)[:, None], 1.0)
            ratio = np.minimum(ratio, np.nan_to_num(ratio_b, nan=1.0))
            worst = ratio.min(axis=1)
            bad = worst < LOCAL_MARGIN
            if not np.any(bad):
                continue
            edges = np.flatnonzero(np.diff(np.r_[0, bad.astype(int), 0]))
            for start, stop in zip(edges[::2], edges[1::2]):
                i = start + int(np.argmin(worst[start:stop]))
                bad_runs.append((float(0.5 * (p[i] + p[i + 1])), float(worst[i]), pts[i], origin[i], int(np.argmin(ratio[i]))))
        for p, worst, pts, origin, j in bad_runs[:4]:
            x = float(np.clip(spec.profile.evaluate(np.array([p]))[0][0], 0, 1))
            s = x * self.length
            d = path.evaluate(np.array([s]), 2)
            v = np.linalg.norm(d[1][0])
            tangent = d[1][0] / max(v, 1e-300)
            kvec = (d[2][0] - np.dot(d[2][0], tangent) * tangent) / max(v * v, 1e-300)
            kappa = float(np.linalg.norm(kvec))
            corner = self._near_corner(s)
            if corner is not None:
                message = ("the sections sheared onto the miter plane of the corner at s=%.6g mm cross each other near "
                           "p=%.4g (x=%.4g, s=%.6g mm): the section is too large for that corner and the edges next to "
                           "it; shrink the profile there, lengthen the edges or round the corner" % (corner, p, x, s))
            elif kappa * self.size > 1e-6:
                reach = float(np.dot(pts[j] - origin, kvec / kappa))
                message = ("the section reaches the centre of curvature at p=%.4g (x=%.4g, s=%.6g mm): the trajectory "
                           "bends with radius %.4g mm there but the section extends %.4g mm towards the inside of the "
                           "bend, so the cone folds through itself; reduce the profile there or smooth the trajectory"
                           % (p, x, s, 1 / kappa, reach))
            else:
                message = ("neighbouring sections cross each other at p=%.4g (x=%.4g, s=%.6g mm): the section turns "
                           "(twist, orientation or frame) too fast for its size there, so the cone folds through "
                           "itself; slow the turn down or shrink the profile there" % (p, x, s))
            self.add("local-overlap", message, p=p, x=x, s=s)

    def _near_corner(self, s):
        corners = getattr(self.sampler.frames, "corners", None)
        if not corners:
            return None
        offsets = self.spec.trajectory.offsets
        best = None
        for i, j, _ in corners:
            at = float(offsets[j])
            lo, hi = float(offsets[i]), float(offsets[j + 1]) if j + 1 < len(offsets) else float(offsets[-1])
            if lo - 1e-9 <= s <= hi + 1e-9 and (best is None or abs(at - s) < abs(best - s)):
                best = at
        return best

    # ------------------------------------------------------------------- global and band overlap
    def _turnbacks(self):
        """Where the profile turns back (x(p) not monotone), the section passes the same place
        on the trajectory twice, at two profile parameters: there the two sections lie in one
        plane, and they must not cross. (A section around the trajectory point, like a vase's
        circle, only grows or shrinks inside itself; one beside it, or one twisted along p,
        crosses its other pass.) The window of the global check skips these pairs, which are
        close along the cone; here every pair of monotone pieces of x(p) that overlap in x is
        compared at equal x, in 2D, edge against edge."""
        from .laws import turning_points

        spec = self.spec
        if type(spec.profile).__name__ == "ConstantProfile":
            return
        if "profile-turns" not in spec.cache:
            spec.cache["profile-turns"] = [t for t, _ in turning_points(spec.profile)]
        turns = spec.cache["profile-turns"]
        if not turns:
            return
        cuts = np.array([0.0] + turns + [1.0])
        ends = spec.profile.evaluate(cuts)[0]
        closed = self.spec.section.closed
        u = np.unique(np.concatenate([np.linspace(0.0, 1.0, 49)[1:-1], 2.0 ** -np.arange(4, 21),
                                      1.0 - 2.0 ** -np.arange(4, 21)]))
        for i in range(len(cuts) - 1):
            for j in range(i + 1, len(cuts) - 1):
                lo = max(min(ends[i], ends[i + 1]), min(ends[j], ends[j + 1]))
                hi = min(max(ends[i], ends[i + 1]), max(ends[j], ends[j + 1]))
                if hi - lo <= 1e-9:
                    continue
                xs = lo + (hi - lo) * u
                pa = self._invert_piece(cuts[i], cuts[i + 1], xs)
                pb = self._invert_piece(cuts[j], cuts[j + 1], xs)
                k = self._first_crossing(pa, pb, closed)
                if k is None:
                    continue
                self.add("global-overlap",
                         "the profile turns back, so the section passes x=%.4g (s=%.6g mm) twice, and there the "
                         "section at p=%.4g and the one at p=%.4g cross each other: going back along the trajectory, "
                         "the section must stay inside (or outside) its first pass, as a section around the "
                         "trajectory does; make the profile monotone there, or centre the section on the trajectory"
                         % (xs[k], xs[k] * self.length, pa[k], pb[k]),
                         p=pa[k], x=xs[k], s=xs[k] * self.length)

    def _invert_piece(self, p0, p1, xs, grid=2049, iterations=40):
        """p in [p0, p1], a monotone piece of the profile, where x(p) = xs: bracketed on a grid
        of the piece (one evaluation), then the Illinois variant of regula falsi, which keeps
        the bracket and converges superlinearly (stops when every x is met to 1e-15)."""
        law = self.spec.profile
        ps = np.linspace(p0, p1, grid)
        xg = law.evaluate(ps)[0]
        if xg[-1] < xg[0]:
            ps, xg = ps[::-1], xg[::-1]
        xg = np.maximum.accumulate(xg)  # monotone by construction; clears round-off wiggles
        j = np.clip(np.searchsorted(xg, xs) - 1, 0, grid - 2)
        lo, hi = ps[j], ps[j + 1]
        f_lo, f_hi = xg[j] - xs, xg[j + 1] - xs
        side = np.zeros(len(xs))
        for _ in range(iterations):
            with np.errstate(divide="ignore", invalid="ignore"):
                mid = np.where(f_hi != f_lo, (lo * f_hi - hi * f_lo) / (f_hi - f_lo), 0.5 * (lo + hi))
            mid = np.where(np.isfinite(mid) & (mid - np.minimum(lo, hi) >= 0) & (np.maximum(lo, hi) - mid >= 0),
                           mid, 0.5 * (lo + hi))
            f = law.evaluate(mid)[0] - xs
            left = np.sign(f) == np.sign(f_lo)
            lo, f_lo = np.where(left, mid, lo), np.where(left, f, f_lo)
            hi, f_hi = np.where(left, hi, mid), np.where(left, f_hi, f)
            # Illinois: halve the value kept twice in a row, so both ends move
            f_hi = np.where(left & (side == 1), 0.5 * f_hi, f_hi)
            f_lo = np.where(~left & (side == -1), 0.5 * f_lo, f_lo)
            side = np.where(left, 1, -1)
            if np.all((np.abs(f) <= 1e-15) | (np.abs(hi - lo) <= 1e-15)):
                break
        return np.where(np.abs(f_lo) <= np.abs(f_hi), lo, hi)

    def _first_crossing(self, pa, pb, closed):
        """Index of the first pair of coplanar placed sections (at pa[k], pb[k]) whose
        boundaries cross, or None. All pairs of places are tested at once (edge against edge,
        in the plane's own 2D coordinates), a few places per numpy call."""
        A, origin, normal = self._positions(pa)
        B = self._positions(pb)[0]
        size = max(float(np.linalg.norm(A - origin[:, None, :], axis=2).max()), 1e-300)
        helper = np.where(np.abs(normal[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
        e1 = _unit(cross(normal, helper))
        e2 = cross(normal, e1)
        rel_a, rel_b = A - origin[:, None, :], B - origin[:, None, :]
        a = np.stack([np.einsum("mkd,md->mk", rel_a, e1), np.einsum("mkd,md->mk", rel_a, e2)], axis=2)
        b = np.stack([np.einsum("mkd,md->mk", rel_b, e1), np.einsum("mkd,md->mk", rel_b, e2)], axis=2)
        if closed:
            a0, a1, b0, b1 = a, np.roll(a, -1, axis=1), b, np.roll(b, -1, axis=1)
        else:
            a0, a1, b0, b1 = a[:, :-1], a[:, 1:], b[:, :-1], b[:, 1:]
        na, nb = a0.shape[1], b0.shape[1]
        ia, ib = np.meshgrid(np.arange(na), np.arange(nb), indexing="ij")
        ia, ib = ia.ravel(), ib.ravel()
        step = max(1, 400000 // max(len(ia), 1))
        for k0 in range(0, len(pa), step):
            sl = slice(k0, k0 + step)
            m = len(pa[sl])
            crossed, _ = segments_cross_2d(a0[sl][:, ia].reshape(-1, 2), a1[sl][:, ia].reshape(-1, 2),
                                         b0[sl][:, ib].reshape(-1, 2), b1[sl][:, ib].reshape(-1, 2), 1e-9 * size)
            hit = np.nonzero(crossed.reshape(m, -1).any(axis=1))[0]
            if len(hit):
                return k0 + int(hit[0])
        return None

    def _global(self):
        spec = self.spec
        rows_p = np.concatenate(self.row_p)
        pts = np.concatenate([r[0] for r in self.row_data])
        origin = np.concatenate([r[1] for r in self.row_data])
        normal = np.concatenate([r[2] for r in self.row_data])
        # drop repeated rows (the same section at both sides of a segment joint)
        keep = np.r_[True, np.linalg.norm(pts[1:] - pts[:-1], axis=2).max(axis=1) > 1e-12 * self.size]
        rows_p, pts, origin, normal = rows_p[keep], pts[keep], origin[keep], normal[keep]
        n_rows, n_cols = pts.shape[:2]
        if n_rows < 3:
            return
        closed_section = spec.section.closed
        ends = np.linalg.norm(pts[0] - pts[-1], axis=1).max() <= max(self.tol, 1e-9 * self.size)
        ring = bool(ends and closed_section and spec.trajectory.closed)
        if ring:
            rows_p, pts, origin, normal = rows_p[:-1], pts[:-1], origin[:-1], normal[:-1]
            n_rows -= 1
        centre = pts.mean(axis=1)
        radius = np.linalg.norm(pts - centre[:, None, :], axis=2).max(axis=1)
        step = np.r_[0.0, np.linalg.norm(np.diff(origin, axis=0), axis=1)]
        travel = np.cumsum(step)
        loop = travel[-1] + (np.linalg.norm(origin[0] - origin[-1]) if ring else 0.0)
        x = spec.profile.evaluate(rows_p)[0]
        sgn = np.sign(np.diff(x))
        last = np.maximum.accumulate(np.where(sgn != 0, np.arange(len(sgn)), 0))
        sgn = sgn[last]  # flat stretches belong to the piece before them
        turns = np.r_[0, np.cumsum(sgn[1:] != sgn[:-1])]
        piece = np.r_[turns[:1], turns]  # monotone piece of each row

        def apart(i, k):
            d = np.abs(travel[i] - travel[k])
            if ring:
                d = np.minimum(d, loop - d)
            return d > 2.0 * np.maximum(radius[i], radius[k]) + 1e-9 * self.size

        overlaps = []
        # sections against sections (thesis IV.5), closed planar sections in one monotone piece
        lo = centre - radius[:, None]
        hi = centre + radius[:, None]
        a, b = aabb_pairs(lo, hi)
        near = np.linalg.norm(centre[a] - centre[b], axis=1) < radius[a] + radius[b]
        a, b = a[near], b[near]
        cand = apart(a, b)
        a, b = a[cand], b[cand]
        if closed_section and spec.profile3 is None and len(a):
            same = piece[a] == piece[b]
            for i, k in zip(a[same][:4000], b[same][:4000]):
                if self._sections_overlap(pts[i], normal[i], pts[k], normal[k]):
                    overlaps.append(("global-overlap", int(i), int(k)))
                    if len(overlaps) >= 64:
                        break
        # bands between consecutive sections (the thesis' blind spot)
        n_bands = n_rows if ring else n_rows - 1
        band_lo = np.minimum(pts, np.roll(pts, -1, axis=0)).min(axis=1)[:n_bands]
        band_hi = np.maximum(pts, np.roll(pts, -1, axis=0)).max(axis=1)[:n_bands]
        folds = self._fold_travels(travel, rows_p)
        # grown by the bands' slack: bands that touch on the cone can be apart by it (_band_hits)
        slack = self._band_slack(pts, rows_p, ring)
        grow = (slack + 0.5 * self.TOUCH * self.size)[:, None]
        ba, bb = aabb_pairs(band_lo - grow, band_hi + grow)
        if len(ba):
            far = apart(ba, bb) & apart((ba + 1) % n_rows, bb) & apart(ba, (bb + 1) % n_rows)
            # and bands closer than that along the cone where the trajectory has turned between
            # them (chord under 0.9 of the way): the local check only compares consecutive rows,
            # so a large section beside a helix, running into itself one turn (32.9 mm) later,
            # within two radii (16.5 mm), was in neither check (fuzz case 2525; chord/way 0.52).
            # Where the way is nearly straight, only the local check's folds can happen.
            gap = np.abs(ba - bb)
            way = np.abs(travel[ba] - travel[bb])
            if ring:
                gap = np.minimum(gap, n_bands - gap)
                way = np.minimum(way, loop - way)
            chord = np.linalg.norm(origin[ba] - origin[bb], axis=1)
            turned = ~far & (gap >= 2) & (chord < 0.9 * way)
            # a local fold also makes the bands next to it cross: those are that finding already
            if len(folds) and np.any(turned):
                reach = 2.0 * np.maximum(radius[ba], radius[bb])
                for t in folds:
                    turned &= (np.abs(travel[ba] - t) > reach) & (np.abs(travel[bb] - t) > reach)
            far |= turned
            ba, bb = ba[far], bb[far]
        # the near look leaves out the bands within two section radii of a local fold, as above,
        # and of the ends of a closed trajectory that meet with different sections (which the
        # build refuses by its own rule, "ends where it starts"), as the end faces' look does
        quiet = np.ones(n_bands, dtype=bool)
        reach = 2.0 * float(radius.max())
        for t in folds:
            quiet &= np.abs(travel[:n_bands] - t) > reach
        if spec.trajectory.closed and not ring:
            quiet &= (travel[:n_bands] > reach) & (travel[-1] - travel[1:n_bands + 1] > reach)
        if len(ba):
            for kind, i, k in self._band_hits(pts, rows_p, ba, bb, band_lo, band_hi, slack, quiet, ring,
                                              closed_section):
                overlaps.append((kind, int(i), int(k)))
        # the planar end faces against the bands: another part of the cone passing through the
        # cone's open end crosses no section and no band, only the cap (fuzz cases 3708, 4259,
        # 4286: a helix whose earlier turn runs through its end face)
        if closed_section and spec.solid and not ring and spec.profile3 is None:
            for end, k in self._end_face_hits(pts, origin, normal, travel, radius, rows_p, folds,
                                              (band_lo, band_hi)):
                overlaps.append(("end-overlap", end, int(k)))
        self._report_overlaps(overlaps, rows_p, x, travel)

    def _fold_travels(self, travel, rows_p):
        """Where along the cone (``travel``, the origins' polyline length) the local folds
        found so far are: the bands and end faces near them are left out of the global look."""
        folds = [f.p for f in self.findings if f.rule == "local-overlap" and f.p is not None]
        if not folds:
            return np.zeros(0)
        return travel[np.clip(np.searchsorted(rows_p, np.asarray(folds)), 0, len(travel) - 1)]

    def _end_face_hits(self, pts, origin, normal, travel, radius, rows_p, folds, band_boxes):
        """(end row, band row) where a triangle of a band between consecutive sections crosses
        the planar face filling the first or last section (even-odd inside its polygon). The
        bands next to the end along the cone are left out as in the band check (within two
        section radii, unless the trajectory has turned between them). Bands and face are flat
        between their points, off the cone by up to the 2 % of the section size the rows are
        refined to (and the sections' chords): bands that come that close to the face are
        sampled again 8 times finer along p and along the section, and what comes within 1e-3
        of the size of the face is taken for a crossing (fuzz case 4286: an earlier turn of a
        helix running 0.13 mm inside the rim of the end face of sections 15 mm across)."""
        n_rows, n_cols = pts.shape[:2]
        eps = 1e-9 * self.size
        margin = 0.02 * self.size
        out = []
        bands = np.arange(n_rows - 1)
        band_lo, band_hi = band_boxes  # of the bands between rows k and k + 1 (not a ring here)
        for end in (0, n_rows - 1):
            poly = pts[end]
            if radius[end] <= 1e-9 * self.size:
                continue  # the cone closes to a point there: no face
            n = normal[end]
            c = poly.mean(axis=0)
            gap = np.minimum(np.abs(bands - end), np.abs(bands + 1 - end))
            way = np.minimum(np.abs(travel[bands] - travel[end]), np.abs(travel[bands + 1] - travel[end]))
            chord = np.minimum(np.linalg.norm(origin[bands] - origin[end], axis=1),
                               np.linalg.norm(origin[bands + 1] - origin[end], axis=1))
            reach = 2.0 * np.maximum(radius[end], np.maximum(radius[bands], radius[bands + 1])) + 1e-9 * self.size
            if self.spec.trajectory.closed:
                # the two ends meet (a closed trajectory with different end sections, which the
                # build refuses by its own rule): what is near one end is near the other
                loop = travel[-1] + float(np.linalg.norm(origin[-1] - origin[0]))
                way = np.minimum(way, loop - way)
                gap = np.minimum(gap, n_rows - 1 - gap)
            keep = (gap >= 1) & ((way > reach) | ((gap >= 2) & (chord < 0.9 * way)))
            # a local fold also runs through the end faces near it: that is its finding already
            for t in folds:
                keep &= (np.abs(travel[bands] - t) > reach) & (np.abs(travel[bands + 1] - t) > reach)
            lo, hi = poly.min(axis=0) - margin, poly.max(axis=0) + margin
            keep &= np.all(band_lo <= hi, axis=1) & np.all(band_hi >= lo, axis=1)
            rows = bands[keep]
            if not len(rows):
                continue
            e1 = _unit(poly[np.argmax(np.linalg.norm(poly - c, axis=1))] - c)
            face = (c, n, e1, cross(n, e1), poly)
            hit, near = _face_crossings(face, pts[rows], pts[rows + 1], eps, margin)
            found = set(rows[hit].tolist())
            if np.any(near & ~hit):
                # 8 times finer along p and along the section: chords within ~3e-4 of the size;
                # what comes within 1e-3 of the size of the face is taken as running into it
                dense = self._section_points(8)
                fine_face = self._positions(np.array([rows_p[end]]), dense)[0][0]
                face = (c, n, e1, cross(n, e1), fine_face)
                for k in rows[near & ~hit]:
                    fine = self._positions(np.linspace(rows_p[k], rows_p[k + 1], 9), dense)[0]
                    if np.any(_face_crossings(face, fine[:-1], fine[1:], eps, 1e-3 * self.size)[1]):
                        found.add(int(k))
            for k in sorted(found)[:16]:
                out.append((end, int(k)))
        return out

    @staticmethod
    def _sections_overlap(pi, ni, pk, nk):
        """Thesis IV.5: the line where the two section planes meet, and the intervals of it
        inside each polygon (even-odd); the sections overlap when the intervals do."""
        direction = cross(ni, nk)
        sine = np.linalg.norm(direction)
        if sine < 1e-9:
            return False  # parallel planes: distinct (else the rows would be the same section)
        direction /= sine
        ci, ck = pi.mean(axis=0), pk.mean(axis=0)
        # a point on both planes: solve [ni; nk; direction] x = [ni.ci, nk.ck, 0]
        m = np.array([ni, nk, direction])
        point = np.linalg.solve(m, np.array([ni @ ci, nk @ ck, 0.0]))

        def intervals(poly, n):
            side = cross(direction, n)  # in the plane, across the line
            d = (poly - point) @ side
            a, b = d, np.roll(d, -1)
            crossed = (a * b < 0)
            if not np.any(crossed):
                return np.zeros((0, 2))
            pa, pb = poly[crossed], np.roll(poly, -1, axis=0)[crossed]
            w = a[crossed] / (a[crossed] - b[crossed])
            t = np.sort(((pa + (pb - pa) * w[:, None]) - point) @ direction)
            return t[: len(t) // 2 * 2].reshape(-1, 2)

        u, v = intervals(pi, ni), intervals(pk, nk)
        if not len(u) or not len(v):
            return False
        scale = max(float(np.ptp(pi, axis=0).max()), float(np.ptp(pk, axis=0).max()), 1e-300)
        lo = np.maximum(u[:, None, 0], v[None, :, 0])
        hi = np.minimum(u[:, None, 1], v[None, :, 1])
        return bool(np.any(hi - lo > 1e-6 * scale))

    @staticmethod
    def _band_triangles(pts, closed_section, bands=None, cyclic=False):
        """Triangles (T, 3, 3) of the bands between consecutive rows of ``pts`` (n, K, 3), two per
        quad, with the row and column of their quad: the bands starting at ``bands`` (by default
        all; the last joins the first when ``cyclic``)."""
        n_rows, n_cols = pts.shape[:2]
        cols = n_cols if closed_section else n_cols - 1
        if bands is None:
            bands = np.arange(n_rows if cyclic else n_rows - 1)
        quads_i = np.repeat(bands, cols)
        quads_j = np.tile(np.arange(cols), len(bands))
        i1 = (quads_i + 1) % n_rows
        j1 = (quads_j + 1) % n_cols
        tris = np.concatenate([
            np.stack([pts[quads_i, quads_j], pts[i1, quads_j], pts[i1, j1]], axis=1),
            np.stack([pts[quads_i, quads_j], pts[i1, j1], pts[quads_i, j1]], axis=1)])
        return tris, np.concatenate([quads_i, quads_i]), np.concatenate([quads_j, quads_j])

    # how far the check's bands can be off the cone, of the size, where _band_slack cannot measure
    # it (the rows are refined to 2 %, a circle's 24-point chords are 0.86 % inside it)
    BAND_SLACK = 0.03
    # parts of the cone closer than this (of the size) count as touching: the solid is refused
    TOUCH = 1e-3

    def _band_hits(self, pts, rows_p, ba, bb, band_lo, band_hi, slack, quiet, ring, closed_section):
        """("band-overlap", row, row) of the band pairs (ba, bb) whose triangles cross, and
        ("band-touch", row, row) of those whose surfaces come within TOUCH of the size of each
        other: pairs whose triangles come within both bands' ``slack`` (:meth:`_band_slack`)
        get a second look, finer along p and along the section (:meth:`_touching_bands`), if
        both bands are ``quiet`` (not next to a local fold) and of separate sheets. Fuzz case
        7901: consecutive turns of a helix whose tubes overlap by 3 um at one place, 0.05 mm
        inside the chords of the check's sections. ``band_lo``, ``band_hi``: the bands' boxes."""
        n_rows, n_cols = pts.shape[:2]
        cols = n_cols if closed_section else n_cols - 1
        tris, tri_row = self._band_triangles(pts, closed_section, cyclic=ring)[:2]
        lo = np.minimum(np.minimum(tris[:, 0], tris[:, 1]), tris[:, 2])
        hi = np.maximum(np.maximum(tris[:, 0], tris[:, 1]), tris[:, 2])
        area = np.linalg.norm(cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1)
        flat = area <= 1e-18 * self.size ** 2
        eps = 1e-9 * self.size
        found = set()
        # crossings: the triangles of the band pairs whose boxes meet
        meet = np.all((band_lo[ba] <= band_hi[bb]) & (band_lo[bb] <= band_hi[ba]), axis=1)
        if np.any(meet):
            wanted = np.zeros(n_rows, dtype=bool)
            wanted[ba[meet]] = True
            wanted[bb[meet]] = True
            idx = np.nonzero(wanted[tri_row] & ~flat)[0]
            a, b = aabb_pairs(lo[idx], hi[idx], cell=float(np.median(np.max(hi[idx] - lo[idx], axis=1))))  # see _grid_crossings
            ra, rb = tri_row[idx[a]], tri_row[idx[b]]
            # only the band pairs given (bands sharing no row); then no shared vertices
            keys = np.minimum(ra, rb).astype(np.int64) * n_rows + np.maximum(ra, rb)
            pair_keys = np.minimum(ba, bb).astype(np.int64) * n_rows + np.maximum(ba, bb)
            ok = np.isin(keys, pair_keys[meet])
            hit = crossing_pairs(tris, idx[a[ok]], idx[b[ok]], eps)
            found = set(zip(np.minimum(ra, rb)[ok][hit].tolist(), np.maximum(ra, rb)[ok][hit].tolist()))
        # near: the band pairs not found crossing, whose triangles come within both bands' slack
        thr = self.TOUCH * self.size
        keep = np.array([(min(i, k), max(i, k)) not in found for i, k in zip(ba.tolist(), bb.tolist())], dtype=bool)
        keep &= quiet[ba] & quiet[bb]
        pi, pk = np.minimum(ba, bb)[keep], np.maximum(ba, bb)[keep]
        if not len(pi):
            return [("band-overlap", i, k) for i, k in sorted(found)[:64]]
        near = slack[pi] + slack[pk] + thr  # per pair
        # only bands of separate sheets: a short way along the surface between two bands means
        # one sheet, not a contact. Near a cone closing to a point its last rows are far apart
        # along the cone against their tiny radius, and yet within thr of each other (fuzz case
        # 1661: bands 0.008 mm apart, 0.04 mm along the surface); a contact of two sheets has
        # the whole cone between them (7901: 100 mm), or a fold (the local check's)
        sheet = self._surface_way(pts, pi, pk, ring, closed_section) > 16.0 * near
        pi, pk, near = pi[sheet], pk[sheet], near[sheet]
        if not len(pi):
            return [("band-overlap", i, k) for i, k in sorted(found)[:64]]
        # the bands in chunks of 4 or more quads along the section, with their boxes: the chunk
        # pairs of each band pair whose boxes come within its margin, then every triangle pair
        # of those chunks (a band around a vase has a box holding most of the bands near it)
        q = len(tri_row) // 2  # the band's triangles: its quads' first and second triangles
        width = max(4, -(-cols // 16))
        n_chunks = -(-cols // width)
        col = np.arange(n_chunks * width).reshape(n_chunks, width)
        valid = col < cols
        col = np.minimum(col, cols - 1)
        chunk = (np.arange(len(slack)) * cols)[:, None, None] + col[None]  # (bands, C, width) quads
        chunk = np.concatenate([chunk, q + chunk], axis=2)  # their two triangles each
        valid = np.concatenate([valid, valid], axis=1)[None] & ~flat[chunk]
        big = (np.where(valid[..., None], lo[chunk], np.inf).min(axis=2),
               np.where(valid[..., None], hi[chunk], -np.inf).max(axis=2))
        g = near[:, None, None, None]
        meet = np.all((big[0][pi][:, :, None] <= big[1][pk][:, None, :] + g)
                      & (big[0][pk][:, None, :] <= big[1][pi][:, :, None] + g), axis=3)  # (P, C, C)
        n_all, ci_all, ck_all = np.nonzero(meet)
        xs, ys, owners = [], [], []
        per = chunk.shape[2] ** 2
        for start in range(0, len(n_all), max(1, 2000000 // per)):  # ~2 million triangle pairs at a time
            n, ci, ck = (v[start:start + max(1, 2000000 // per)] for v in (n_all, ci_all, ck_all))
            ta = np.broadcast_to(chunk[pi[n], ci][:, :, None], (len(n), chunk.shape[2], chunk.shape[2]))
            tb = np.broadcast_to(chunk[pk[n], ck][:, None, :], ta.shape)
            ok = valid[pi[n], ci][:, :, None] & valid[pk[n], ck][:, None, :]
            owner = np.broadcast_to(n[:, None, None], ok.shape)[ok]
            x, y = ta[ok], tb[ok]
            gp = near[owner][:, None]
            ok = np.all((lo[x] <= hi[y] + gp) & (lo[y] <= hi[x] + gp), axis=1)
            x, y, owner = x[ok], y[ok], owner[ok]
            close = triangle_distances(tris[x], tris[y], below=near[owner]) < near[owner]
            xs.append(x[close])
            ys.append(y[close])
            owners.append(owner[close])
        x, y, owner = (np.concatenate(v) if v else np.zeros(0, dtype=np.int64) for v in (xs, ys, owners))
        if len(x):
            touching = self._touching_bands(rows_p, tris, x, y, pi[owner], pk[owner], slack, found, closed_section)
            return ([("band-overlap", i, k) for i, k in sorted(found)[:64]]
                    + [("band-touch", i, k) for i, k in sorted(touching - found)[:64]])
        return [("band-overlap", i, k) for i, k in sorted(found)[:64]]

    @staticmethod
    def _surface_way(pts, first, second, wrap, closed_section):
        """A way along the cone's surface between bands ``first[n]`` < ``second[n]`` (rows
        i..i+1 and k..k+1 of ``pts`` (n, K, 3)), as long as a walk between any of their points
        at most: across band i, along one column from row i+1 to row k (the shortest), across
        band k, and round the rows at both ends (half a closed row, all of an open one); with
        ``wrap`` (a ring), also the other way round, from the last row to the first."""
        step = np.linalg.norm(np.diff(pts, axis=0), axis=2)  # (n - 1, K): each column's steps
        if wrap:
            step = np.concatenate([step, np.linalg.norm(pts[:1] - pts[-1:], axis=2)])
        along = np.concatenate([np.zeros((1, step.shape[1])), np.cumsum(step, axis=0)])  # (rows + 1, K)
        sides = np.linalg.norm(np.diff(pts, axis=1), axis=2).sum(axis=1)
        if closed_section:  # round a closed row, half its length reaches any point; along an open one, all of it
            sides = 0.5 * (sides + np.linalg.norm(pts[:, 0] - pts[:, -1], axis=1))
        n_rows = len(pts)
        band = step.max(axis=1)  # across each band
        i, k = first, second
        way = (along[k] - along[i + 1]).min(axis=1) + sides[(i + 1) % n_rows] + sides[k]
        if wrap:
            back = (along[-1] - along[k + 1] + along[i]).min(axis=1) + sides[(k + 1) % n_rows] + sides[i]
            way = np.minimum(way, back)
        return way + band[i] + band[k]

    def _touching_bands(self, rows_p, t, a, b, ra, rb, slack, found, closed_section):
        """Band pairs (i, k), i < k, among bands ``ra``, ``rb`` of the close coarse triangle
        pairs (t[a], t[b]) (a of band ra), whose bands sampled 8 times finer along p and along
        the section cross or come within TOUCH of the size of each other (their triangles'
        distance, plus the fine bands' slack: 1/64 of the coarse ``slack``). Only the fine
        strips near the other band's close triangles are compared; and first on bands sampled
        twice finer (slack / 4), whose close triangles the 8 times finer look then starts from
        (most pairs of a spring wound with small gaps end there)."""
        n_rows = len(rows_p)
        i_all, k_all = np.minimum(ra, rb), np.maximum(ra, rb)
        pairs = np.unique(i_all.astype(np.int64) * n_rows + k_all)
        pairs = [(int(key // n_rows), int(key % n_rows)) for key in pairs]
        pairs = [pk for pk in pairs if pk not in found]
        index = {pk: n for n, pk in enumerate(pairs)}
        owner = np.array([index.get(pk, -1) for pk in zip(i_all.tolist(), k_all.tolist())], dtype=np.int64)
        swap = ra > rb
        side_i, side_k = np.where(swap, b, a), np.where(swap, a, b)
        out = set()
        start = 0
        while start < len(pairs):  # pairs of at most 96 bands at a time: their fine rows in memory at once
            bands, stop = set(), start
            while stop < len(pairs) and len(bands | set(pairs[stop])) <= 96:
                bands |= set(pairs[stop])
                stop += 1
            stop = max(stop, start + 1)
            sel = (owner >= start) & (owner < stop)
            out |= self._touching_batch(rows_p, t, side_i[sel], side_k[sel], owner[sel] - start,
                                        pairs[start:stop], slack, closed_section)
            if len(out) >= 16:
                break  # enough to report
            start = stop
        return out

    def _touching_batch(self, rows_p, t, side_i, side_k, owner, pairs, slack, closed_section):
        """:meth:`_touching_bands` for the band ``pairs`` (i, k): t[side_i[m]] and
        t[side_k[m]] are close triangles of bands i and k of pair ``owner[m]``."""
        n_rows = len(rows_p)
        thr = self.TOUCH * self.size
        pair_slack = np.array([slack[i] + slack[k] for i, k in pairs])
        prev = slack  # how far the triangles t are off the cone, per band
        sure = set()
        for factor in (2, 8):
            # every band's finer rows at once (one placement of all their parameters)
            bands = sorted({i for n in np.unique(owner).tolist() for i in pairs[n]})
            # (a ring's last band ends at p = 1)
            ends = np.array([rows_p[i + 1] if i + 1 < n_rows else 1.0 for i in bands])
            ps = np.linspace(rows_p[bands], ends, factor + 1, axis=1).ravel()
            fine = self._positions(ps, self._section_points(factor))[0]
            fine = fine.reshape(len(bands), factor + 1, fine.shape[1], 3)
            n_cols = fine.shape[2]
            cols = n_cols if closed_section else n_cols - 1
            # the box of each column strip (factor quads along p) of each band
            lo, hi = fine.min(axis=1), fine.max(axis=1)
            lo = np.minimum(lo, np.roll(lo, -1, axis=1))[:, :cols]
            hi = np.maximum(hi, np.roll(hi, -1, axis=1))[:, :cols]
            slot = {band: n for n, band in enumerate(bands)}
            # the strips of each pair near the other band's close triangles: a point of band i
            # within thr of band k is within prev[k] + thr of a close triangle of band k
            strips = ([], [], [], [], [], [])
            order = np.argsort(owner, kind="stable")
            cuts = np.searchsorted(owner[order], np.arange(len(pairs) + 1))
            for n, (i, k) in enumerate(pairs):
                sel = order[cuts[n]:cuts[n + 1]]
                if not len(sel):
                    continue
                near_i, near_k = t[side_i[sel]], t[side_k[sel]]  # close triangles of band i, of band k
                for side, band, other, reach in ((0, i, near_k, prev[k] + thr), (1, k, near_i, prev[i] + thr)):
                    m = slot[band]
                    j = np.nonzero(np.all((lo[m] <= other.max(axis=(0, 1)) + reach)
                                          & (hi[m] >= other.min(axis=(0, 1)) - reach), axis=1))[0]
                    strips[3 * side].append(np.full(len(j), m))
                    strips[3 * side + 1].append(j)
                    strips[3 * side + 2].append(np.full(len(j), n))
            tris, owners = [], []
            for side in (0, 1):
                m, j, n = (np.concatenate(v) for v in strips[3 * side:3 * side + 3])
                r = np.arange(factor)
                m, j, n, r = (np.repeat(m, factor), np.repeat(j, factor), np.repeat(n, factor), np.tile(r, len(j)))
                j1 = (j + 1) % n_cols
                tri = np.concatenate([np.stack([fine[m, r, j], fine[m, r + 1, j], fine[m, r + 1, j1]], axis=1),
                                      np.stack([fine[m, r, j], fine[m, r + 1, j1], fine[m, r, j1]], axis=1)])
                tris.append(tri)
                owners.append(np.concatenate([n, n]))
            if not len(tris[0]) or not len(tris[1]):
                return sure
            within = thr + pair_slack / factor ** 2  # per pair: touching on the cone if this close here
            # all pairs at once: each pair's boxes shifted along x by its own offset, more than all
            # the boxes span, so pairs never meet (and the pairs found are checked to be one's)
            every = np.concatenate(tris).reshape(-1, 3)
            whole = float(np.ptp(every, axis=0).max()) + 2.0 * float(within.max()) + 1.0
            boxes = []
            for tri, n in zip(tris, owners):
                shift = np.zeros((len(tri), 3))
                shift[:, 0] = n * whole
                grow = 0.5 * within[n][:, None]
                boxes += [np.minimum(np.minimum(tri[:, 0], tri[:, 1]), tri[:, 2]) + shift - grow,
                          np.maximum(np.maximum(tri[:, 0], tri[:, 1]), tri[:, 2]) + shift + grow]
            x, y = _cross_pairs(*boxes)
            same = owners[0][x] == owners[1][y]
            x, y = x[same], y[same]
            if not len(x):
                return sure
            both = np.concatenate(tris)
            own = owners[0][x]
            last = factor == 8
            # touching for sure: closer than thr less both looks' slack (on the last look, closer
            # than within counts); those pairs need no further look, and the last look stops
            # comparing a pair's triangles once it touches (two sheets close over a large area)
            sure_at = within if last else thr - pair_slack / factor ** 2
            close = np.zeros(len(x), dtype=bool)
            touching = np.zeros(len(pairs), dtype=bool)
            for start in range(0, len(x), 50000):
                idx = np.arange(start, min(start + 50000, len(x)))
                if last:
                    idx = idx[~touching[own[idx]]]
                if not len(idx):
                    continue
                d = np.zeros(len(idx))
                crossed = crossing_pairs(both, x[idx], len(tris[0]) + y[idx], 1e-9 * self.size)
                d[~crossed] = triangle_distances(tris[0][x[idx[~crossed]]], tris[1][y[idx[~crossed]]],
                                               below=within[own[idx[~crossed]]])
                close[idx] = d < within[own[idx]]
                touching[own[idx[d < sure_at[own[idx]]]]] = True
            sure |= {pairs[n] for n in np.nonzero(touching)[0].tolist()}
            keep = close & ~touching[own]
            if last or not np.any(keep):
                return sure
            # the close triangles of this look are where the next one starts
            t, side_i, side_k, owner = both, x[keep], len(tris[0]) + y[keep], own[keep]
            prev = slack / factor ** 2
        return sure

    def _report_overlaps(self, overlaps, rows_p, x, travel):
        if not overlaps:
            return
        reported = []
        for rule, i, k in sorted(overlaps, key=lambda o: (o[0] != "global-overlap", o[1])):
            pi, pk = float(rows_p[i]), float(rows_p[k])
            if any(abs(pi - a) < 0.05 and abs(pk - b) < 0.05 for a, b in reported):
                continue
            reported.append((pi, pk))
            xi, xk = float(x[i]), float(x[k])
            apart = abs(float(travel[k] - travel[i]))
            if rule == "end-overlap":
                which = "start" if i == 0 else "end"
                message = ("the surface near p=%.4g (x=%.4g) passes through the cone's %s face (p=%.4g), %.4g mm "
                           "along the cone from it: the cone runs into its own open %s; move those parts of the "
                           "trajectory apart or shrink the profile there" % (pk, xk, which, pi, apart, which))
                rule = "band-overlap"
            elif rule == "band-touch":
                message = ("the surface between the sections near p=%.4g (x=%.4g) touches the surface near p=%.4g "
                           "(x=%.4g), %.4g mm further along the cone (they come within %.2g mm, a thousandth of the "
                           "section's size): the solid would not be valid there; move those parts of the trajectory "
                           "apart or shrink the profile there" % (pi, xi, pk, xk, apart, self.TOUCH * self.size))
                rule = "band-overlap"
            elif rule == "global-overlap":
                message = ("the section at p=%.4g (x=%.4g) overlaps the section at p=%.4g (x=%.4g), %.4g mm further along "
                           "the cone: the cone runs into itself (thesis IV.5); move those parts of the trajectory apart "
                           "or shrink the profile there" % (pi, xi, pk, xk, apart))
            else:
                message = ("the surface between the sections near p=%.4g (x=%.4g) crosses the surface near p=%.4g "
                           "(x=%.4g), %.4g mm further along the cone: one part of the cone slips between the sections "
                           "of another; move those parts of the trajectory apart or shrink the profile there"
                           % (pi, xi, pk, xk, apart))
            self.add(rule, message, p=pi, x=xi, s=xi * self.length)
            if len(reported) >= 4:
                break


def check_points(trajectory, section, profile=None, twist=None, frame="Frenet", smooth_trajectory=True,
                 smooth_section=False, warn=(), **options):
    """The validity findings of a cone given as plain arrays, without FreeCAD and without
    building anything (an empty list when it is valid).

    ``trajectory``: (n, 3) points, interpolated by a cubic B-spline through them (chord-length
    parameters) or, with ``smooth_trajectory=False``, joined as a polyline (corners mitred).
    ``section``: (m, 2) or (m, 3) points in the section plane (x along N, y along B), a closed
    polygon (a repeated closing point is dropped), or with ``smooth_section`` a closed uniform
    cubic through them (thesis Annexe 2). ``profile``: None, a scale, or (x, y) points;
    ``twist``: None, degrees, or (x, degrees) points. ``options``: the other
    :class:`GenCone.core.cone.ConeSpec` fields (``solid``, ``tolerance``, ``up_vector``...).
    Inputs that cannot be read give one finding of the ``input`` rule, as
    :func:`GenCone.check` does.
    """
    from .bspline import Nurbs, interpolate_uniform, spline_interpolation
    from .cone import ConeSpec, Section
    from .errors import GenConeError, InputError
    from .laws import ConstantProfile, LinearTwist, PointsProfile, PointsTwist
    from .path import Path, nurbs_line

    def law(value, number, points, name):
        if value is None:
            return number()
        if np.ndim(value) == 0:
            return number(float(value))
        if np.ndim(value) != 2 or np.shape(value)[1] != 2:
            raise InputError("the %s must be a number or (x, y) points, got an array of shape %s"
                             % (name, np.shape(value)))
        return points(np.asarray(value, dtype=float))

    try:
        pts = np.asarray(trajectory, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 2:
            raise InputError("the trajectory must be at least 2 points (x, y, z), got an array of shape %s"
                             % (pts.shape,))
        if not np.all(np.isfinite(pts)):
            raise InputError("the trajectory points must be finite numbers (NaN or infinity found)")
        step = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        if np.any(step <= 0):
            raise InputError("trajectory point %d repeats the one before it" % (int(np.argmin(step)) + 2))
        if smooth_trajectory and len(pts) > 2:
            knots, poles = spline_interpolation(np.concatenate([[0.0], np.cumsum(step)]), pts, 3)
            path = Path([Nurbs(3, knots, poles)])
        else:
            path = Path([nurbs_line(a, b) for a, b in zip(pts[:-1], pts[1:])])
        sec = np.asarray(section, dtype=float)
        if sec.ndim != 2 or sec.shape[1] not in (2, 3) or len(sec) < 3:
            raise InputError("the section must be at least 3 points (x, y), got an array of shape %s" % (sec.shape,))
        if not np.all(np.isfinite(sec)):
            raise InputError("the section points must be finite numbers (NaN or infinity found)")
        sec = np.c_[sec, np.zeros(len(sec))] if sec.shape[1] == 2 else sec
        if np.allclose(sec[0], sec[-1]):
            sec = sec[:-1]
        if smooth_section:
            curves = [interpolate_uniform(sec, closed=True)]
        else:
            curves = [nurbs_line(a, b) for a, b in zip(sec, np.roll(sec, -1, axis=0))]
        spec = ConeSpec(path, Section.from_curves(curves), law(profile, ConstantProfile, PointsProfile, "profile"),
                        law(twist, LinearTwist, PointsTwist, "twist"), frame_mode=frame, **options)
    except GenConeError as err:
        return [Finding(INPUT_RULE, str(err))]
    except TypeError as err:  # an unknown option
        return [Finding(INPUT_RULE, "check_points: %s" % err)]
    return check_spec(spec, warn)
