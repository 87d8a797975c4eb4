"""The broad phase of the validity check: which boxes overlap (segments of a curve, sections,
bands, triangles), without comparing all n^2 pairs unless there are few: by sort and sweep along
one axis where the boxes' extents overlap in few pairs, else from uniform grids."""

import numpy as np


def aabb_pairs(lo, hi, cell=None):
    """Index pairs (a, b), a < b, of boxes [lo, hi] (n, d) that overlap, from uniform grids.

    One grid suits boxes of about one size. Many boxes far smaller than the cells crowd into a
    few of them and make every pair there a candidate (the tiny triangles of a cone closing to
    a point: ten candidates for each pair that overlaps). So boxes smaller than an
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
    of a cone folding through itself (a section reaching the centre of curvature of a tight
    bend) crowd into a few cells and overlap in a hundred million pairs, too many for memory at
    once."""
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
    if len(slo) * len(llo) <= _ALL_PAIRS:
        yield _all_pairs(slo, shi, (llo, lhi))
        return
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


#: up to this many pairs, every pair is compared (one vectorised test) instead of gridding the
#: boxes: a grid costs about as much per box as a pair test costs per pair, and a few hundred
#: boxes that mostly overlap (a cone's bands near a rim: 2083 of 91 boxes' 4095 pairs) make
#: it look at nearly every pair anyway
_ALL_PAIRS = 1 << 15


def _all_pairs(lo, hi, rows=None):
    """Every overlapping pair (a, b), a < b, of boxes [lo, hi] by comparing all pairs; with
    ``rows`` (boxes (llo, lhi) of a second set), every overlapping pair (i of the first, j of
    the second)."""
    if rows is None:
        a, b = np.triu_indices(len(lo), 1)
        ok = np.all((lo[a] <= hi[b]) & (lo[b] <= hi[a]), axis=1)
        return a[ok], b[ok]
    llo, lhi = rows
    i = np.repeat(np.arange(len(lo)), len(llo))
    j = np.tile(np.arange(len(llo)), len(lo))
    ok = np.all((lo[i] <= lhi[j]) & (llo[j] <= hi[i]), axis=1)
    return i[ok], j[ok]


#: sort and sweep is used when the boxes overlap along its best axis in at most this many pairs
#: a box: it costs about as much per candidate as the grid (0.1-0.2 us), and the grid's cells
#: cost 16 entries a box before any candidate (a cone's bands near a rim, 667 boxes: 15 ms by
#: the grid, 3 ms swept, 48 candidates a box; 3168 boxes at 113 a box: 44 ms by the grid, 58 swept)
_SWEEP_PER_BOX = 64


def _sweep_axis(lo, hi):
    """(order, more) for sort and sweep along the axis where the boxes' extents overlap in the
    fewest pairs, when those are at most _SWEEP_PER_BOX a box, else None: ``order`` sorts the
    boxes by their low end there and ``more[k]`` counts the later boxes whose low end is within
    box k's extent (the only ones it can overlap)."""
    n = len(lo)
    best = None
    for axis in range(lo.shape[1]):
        order = np.argsort(lo[:, axis], kind="stable")
        ends = np.searchsorted(lo[order, axis], hi[order, axis], side="right")
        more = np.maximum(ends - np.arange(n) - 1, 0)
        total = int(more.sum())
        if best is None or total < best[0]:
            best = (total, order, more)
    if best[0] > _SWEEP_PER_BOX * n:
        return None
    return best[1], best[2]


def _sweep_pair_runs(lo, hi, order, more):
    """The overlapping pairs by sort and sweep (:func:`_sweep_axis`), in runs of at most ~_PAIR_RUN
    candidates; each pair once, as the later box in the order is the one found."""
    slo, shi = lo[order], hi[order]
    for e0, e1 in _runs(more):
        m = more[e0:e1]
        first = np.repeat(np.arange(e0, e1), m)
        second = first + 1 + (np.arange(int(m.sum())) - np.repeat(np.cumsum(m) - m, m))
        ok = np.all((slo[first] <= shi[second]) & (slo[second] <= shi[first]), axis=1)
        a, b = order[first[ok]], order[second[ok]]
        yield np.minimum(a, b), np.maximum(a, b)


def _grid_pair_runs(lo, hi, cell=None):
    """:func:`_grid_pairs` in runs of at most ~_PAIR_RUN candidates (pairs of boxes in one cell)."""
    n, d = lo.shape
    if n < 2:
        return
    if n * (n - 1) // 2 <= _ALL_PAIRS:
        yield _all_pairs(lo, hi)
        return
    swept = _sweep_axis(lo, hi)
    if swept is not None:
        yield from _sweep_pair_runs(lo, hi, *swept)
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


# Up to this many points, every pair of them is a candidate of near_pairs (cheaper than the grid's 27 lookups).
_NEAR_ALL = 256


def near_pairs(points, distance):
    """Index pairs (i, j), i <= j, of ``points`` (m, 3) that may be within ``distance`` of each
    other: those in the same or neighbouring cells of a grid of that size (a superset; the
    caller measures). A hash join of sorted cell keys, linear in m for points spread along a
    curve (:func:`aabb_pairs`, made for boxes of mixed sizes, costs 20 times more on 10 000
    points)."""
    if len(points) <= _NEAR_ALL:
        return np.triu_indices(len(points))
    cells = np.floor((points - points.min(axis=0)) / max(distance, 1e-300)).astype(np.int64)
    span = cells.max(axis=0) + 3
    key = lambda c: ((c[:, 0] + 1) * span[1] + c[:, 1] + 1) * span[2] + c[:, 2] + 1  # noqa: E731
    order = np.argsort(key(cells), kind="stable")
    sorted_keys = key(cells)[order]
    out_i, out_j = [], []
    for offset in np.array(np.meshgrid([-1, 0, 1], [-1, 0, 1], [-1, 0, 1])).reshape(3, -1).T:
        query = key(cells + offset)
        lo = np.searchsorted(sorted_keys, query, side="left")
        count = np.searchsorted(sorted_keys, query, side="right") - lo
        i = np.repeat(np.arange(len(points)), count)
        start = np.repeat(lo - np.r_[0, np.cumsum(count)[:-1]], count)
        j = order[start + np.arange(len(i))]
        mine = i <= j
        out_i.append(i[mine])
        out_j.append(j[mine])
    return np.concatenate(out_i), np.concatenate(out_j)
