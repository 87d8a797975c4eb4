"""Band overlap: the case the thesis admits it misses (IV.5), a section slipping between two
others. The bands between consecutive placed sections are triangulated and tested against
each other (triangle pairs from a grid, segment-triangle crossings); bands that come within
their slack of each other get a finer look, which finds the parts of the cone that touch."""

import numpy as np

from ..linalg import cross
from .broadphase import _cross_pairs, aabb_pairs
from .primitives import crossing_pairs, triangle_distances
from .rows import off_run


def band_overlaps(rows, folds, tolerances):
    """("band-overlap", i, k) of the bands (between joined rows i, i + 1 and k, k + 1) that
    cross, and ("band-touch", i, k) of those that come within ``tolerances.touch`` of the size
    of each other, for band pairs farther apart along the cone than two section radii, or
    closer where the trajectory has turned between them. ``folds``: the stretches along the
    cone (travel, (n, 2)) where the local look found folds; the bands near them are that
    finding already."""
    spec = rows.spec
    pts, origin, radius, travel, loop, ring = rows.points, rows.origins, rows.radius, rows.travel, rows.loop, rows.ring
    n_rows = len(pts)
    n_bands = len(rows.band_lo)
    radii = tolerances.apart_radii
    # grown by the bands' slack: bands that touch on the cone can be apart by it (_band_hits)
    slack = band_slack(rows, tolerances)
    grow = (slack + 0.5 * tolerances.touch * rows.size)[:, None]
    ba, bb = aabb_pairs(rows.band_lo - grow, rows.band_hi + grow)
    if len(ba):
        far = rows.apart(ba, bb, radii) & rows.apart((ba + 1) % n_rows, bb, radii) & rows.apart(ba, (bb + 1) % n_rows, radii)
        # and bands closer than that along the cone where the trajectory has turned between
        # them (chord under turned_chord of the way): the local check only compares consecutive
        # rows, so a large section beside a helix running into itself one turn later, within
        # two radii, would be in neither check. Where the way is nearly straight, only the
        # local check's folds can happen.
        gap = np.abs(ba - bb)
        way = np.abs(travel[ba] - travel[bb])
        if ring:
            gap = np.minimum(gap, n_bands - gap)
            way = np.minimum(way, loop - way)
        chord = np.linalg.norm(origin[ba] - origin[bb], axis=1)
        turned = ~far & (gap >= 2) & (chord < tolerances.turned_chord * way)
        # a local fold also makes the bands next to it cross: those are that finding already
        if len(folds) and np.any(turned):
            reach = radii * np.maximum(radius[ba], radius[bb])
            for run in folds:
                turned &= (off_run(travel[ba], run) > reach) & (off_run(travel[bb], run) > reach)
        far |= turned
        ba, bb = ba[far], bb[far]
    # the near look leaves out the bands within two section radii of a local fold, as above,
    # and of the ends of a closed trajectory that meet with different sections (which the
    # build refuses by its own rule, "ends where it starts"), as the end faces' look does
    quiet = np.ones(n_bands, dtype=bool)
    reach = radii * float(radius.max())
    for run in folds:
        quiet &= off_run(travel[:n_bands], run) > reach
    if spec.trajectory.closed and not ring:
        quiet &= (travel[:n_bands] > reach) & (travel[-1] - travel[1:n_bands + 1] > reach)
    if not len(ba):
        return []
    return [(kind, int(i), int(k)) for kind, i, k in _band_hits(rows, ba, bb, slack, quiet, tolerances)]


def band_slack(rows, tolerances):
    """How far the check's bands between consecutive joined rows can be off the cone, per
    band (the first of :func:`deviations`)."""
    return deviations(rows, tolerances)[0]


def deviations(rows, tolerances):
    """(per band, per row): how far the check's bands between consecutive joined rows can be
    off the cone, and how far each row's polygon is inside its exact section.

    A band's slack is ``tolerances.slack_safety`` times the sum of the middle row's distance
    from the average of the two rows, the sections' sides' distance from their chords at their
    middle (a row's own deviation), and the quads' twist (a quad's two triangles against its
    bilinear patch, a quarter of P00 - P10 - P01 + P11). Each is the largest deviation of its
    kind for smooth surfaces (which are close to quadratic at this spacing); at most 4 times
    ``tolerances.band_slack`` of the size, and that (for bands and rows) where the sections'
    sides cannot be lined up."""
    pts, rows_p, ring, size = rows.points, rows.p, rows.ring, rows.size
    ends = np.r_[rows_p[1:], 1.0] if ring else rows_p[1:]
    mids = rows.section_midpoints()
    if mids is None:
        return np.full(len(ends), tolerances.band_slack * size), np.full(len(rows_p), tolerances.band_slack * size)
    mid_rows = rows.positions(0.5 * (rows_p[:len(ends)] + ends))[0]
    nxt = np.roll(pts, -1, axis=0)[:len(ends)]
    row_dev = np.linalg.norm(mid_rows - 0.5 * (pts[:len(ends)] + nxt), axis=2).max(axis=1)
    quad = pts[:len(ends)] - np.roll(pts[:len(ends)], -1, axis=1) - nxt + np.roll(nxt, -1, axis=1)
    if not rows.spec.section.closed:
        quad = quad[:, :-1]
    twist = 0.25 * np.linalg.norm(quad, axis=2).max(axis=1)
    side_mid = rows.positions(rows_p, mids)[0]
    chord = 0.5 * (pts + np.roll(pts, -1, axis=1))
    row_sag = np.linalg.norm(side_mid - chord[:, :side_mid.shape[1]], axis=2).max(axis=1)
    sag = np.maximum(row_sag, np.roll(row_sag, -1))[:len(ends)] if ring else np.maximum(row_sag[:-1], row_sag[1:])
    slack = tolerances.slack_safety * (row_dev + sag + twist) + 1e-6 * size
    return np.minimum(slack, 4.0 * tolerances.band_slack * size), row_sag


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


def _band_hits(rows, ba, bb, slack, quiet, tolerances):
    """("band-overlap", row, row) of the band pairs (ba, bb) whose triangles cross, and
    ("band-touch", row, row) of those whose surfaces come within ``tolerances.touch`` of the
    size of each other: pairs whose triangles come within both bands' ``slack``
    (:func:`band_slack`) get a second look, finer along p and along the section
    (:func:`_touching_bands`), if both bands are ``quiet`` (not next to a local fold) and of
    separate sheets. (Two turns of a helix can overlap by a few micrometres at one place,
    inside the chords of the check's sections.)"""
    pts, ring, size = rows.points, rows.ring, rows.size
    band_lo, band_hi = rows.band_lo, rows.band_hi
    closed_section = rows.spec.section.closed
    n_rows, n_cols = pts.shape[:2]
    cols = n_cols if closed_section else n_cols - 1
    tris, tri_row = _band_triangles(pts, closed_section, cyclic=ring)[:2]
    lo = np.minimum(np.minimum(tris[:, 0], tris[:, 1]), tris[:, 2])
    hi = np.maximum(np.maximum(tris[:, 0], tris[:, 1]), tris[:, 2])
    area = np.linalg.norm(cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1)
    flat = area <= 1e-18 * size ** 2
    eps = 1e-9 * size
    pairs_of = _chunked_pairs(tris, tri_row, lo, hi, flat, len(slack), cols)
    found = set()
    # crossings: the triangles of the band pairs whose boxes meet (only the band pairs given,
    # which share no row: then no shared vertices)
    meet = np.all((band_lo[ba] <= band_hi[bb]) & (band_lo[bb] <= band_hi[ba]), axis=1)
    if np.any(meet):
        ci, ck = np.minimum(ba, bb)[meet], np.maximum(ba, bb)[meet]
        for x, y, owner in pairs_of(ci, ck, np.zeros(len(ci))):
            hit = crossing_pairs(tris, x, y, eps)
            found.update(zip(ci[owner[hit]].tolist(), ck[owner[hit]].tolist()))
    # near: the band pairs not found crossing, whose triangles come within both bands' slack
    thr = tolerances.touch * size
    keep = np.array([(min(i, k), max(i, k)) not in found for i, k in zip(ba.tolist(), bb.tolist())], dtype=bool)
    keep &= quiet[ba] & quiet[bb]
    pi, pk = np.minimum(ba, bb)[keep], np.maximum(ba, bb)[keep]
    if not len(pi):
        return [("band-overlap", i, k) for i, k in sorted(found)[:64]]
    near = slack[pi] + slack[pk] + thr  # per pair
    # only bands of separate sheets: a short way along the surface between two bands means
    # one sheet, not a contact. Near a cone closing to a point its last rows are far apart
    # along the cone against their tiny radius, and yet within thr of each other (a short
    # way along the surface); a contact of two sheets has the whole cone between them, or a
    # fold (the local check's)
    sheet = _surface_way(pts, pi, pk, ring, closed_section) > tolerances.sheet_way * near
    pi, pk, near = pi[sheet], pk[sheet], near[sheet]
    if not len(pi):
        return [("band-overlap", i, k) for i, k in sorted(found)[:64]]
    xs, ys, owners = [], [], []
    for x, y, owner in pairs_of(pi, pk, near):
        close = triangle_distances(tris[x], tris[y], below=near[owner]) < near[owner]
        xs.append(x[close])
        ys.append(y[close])
        owners.append(owner[close])
    x, y, owner = (np.concatenate(v) if v else np.zeros(0, dtype=np.int64) for v in (xs, ys, owners))
    if len(x):
        touching = _touching_bands(rows, tris, x, y, pi[owner], pk[owner], slack, found, tolerances)
        return ([("band-overlap", i, k) for i, k in sorted(found)[:64]]
                + [("band-touch", i, k) for i, k in sorted(touching - found)[:64]])
    return [("band-overlap", i, k) for i, k in sorted(found)[:64]]


def _chunked_pairs(tris, tri_row, lo, hi, flat, n_bands, cols):
    """pairs(pi, pk, margin): yields runs (x, y, owner) of the triangles x of band pi[owner]
    and y of band pk[owner] whose boxes [lo, hi] come within margin[owner] of each other,
    flat triangles left out. The bands are cut in chunks of 4 or more quads along the section,
    with their boxes: the chunk pairs of each band pair whose boxes come within its margin,
    then the quad pairs of those chunks whose boxes do (a quad's box holds its two
    triangles), then those quads' triangle pairs. (One grid of all the bands' triangles pairs
    a band round a vase with the bands inside it all the way round: 29 000 candidate pairs
    there, where the chunks of each band pair keep only those beside each other; the quads
    first gather a quarter of the boxes the triangles would.)"""
    q = len(tri_row) // 2  # the band's triangles: its quads' first and second triangles
    quad_lo, quad_hi = np.minimum(lo[:q], lo[q:]), np.maximum(hi[:q], hi[q:])
    width = max(4, -(-cols // 16))
    n_chunks = -(-cols // width)
    col = np.arange(n_chunks * width).reshape(n_chunks, width)
    valid = col < cols
    col = np.minimum(col, cols - 1)
    chunk = (np.arange(n_bands) * cols)[:, None, None] + col[None]  # (bands, C, width) quads
    valid = valid[None] & ~(flat[chunk] & flat[q + chunk])
    big = (np.where(valid[..., None], quad_lo[chunk], np.inf).min(axis=2),
           np.where(valid[..., None], quad_hi[chunk], -np.inf).max(axis=2))
    per = 4 * width * width
    halves = np.array([[0, 0], [0, 1], [1, 0], [1, 1]]) * q  # a quad pair's four triangle pairs

    def pairs(pi, pk, margin):
        g = margin[:, None, None, None]
        meet = np.all((big[0][pi][:, :, None] <= big[1][pk][:, None, :] + g)
                      & (big[0][pk][:, None, :] <= big[1][pi][:, :, None] + g), axis=3)  # (P, C, C)
        n_all, ci_all, ck_all = np.nonzero(meet)
        step = max(1, 2000000 // per)  # ~2 million triangle pairs at a time
        for start in range(0, len(n_all), step):
            n, ci, ck = (v[start:start + step] for v in (n_all, ci_all, ck_all))
            qa = np.broadcast_to(chunk[pi[n], ci][:, :, None], (len(n), width, width))
            qb = np.broadcast_to(chunk[pk[n], ck][:, None, :], qa.shape)
            ok = valid[pi[n], ci][:, :, None] & valid[pk[n], ck][:, None, :]
            owner = np.broadcast_to(n[:, None, None], ok.shape)[ok]
            x, y = qa[ok], qb[ok]
            gp = margin[owner][:, None]
            ok = np.all((quad_lo[x] <= quad_hi[y] + gp) & (quad_lo[y] <= quad_hi[x] + gp), axis=1)
            x = (x[ok][:, None] + halves[:, 0]).ravel()
            y = (y[ok][:, None] + halves[:, 1]).ravel()
            owner = np.repeat(owner[ok], 4)
            gp = margin[owner][:, None]
            ok = ~flat[x] & ~flat[y] & np.all((lo[x] <= hi[y] + gp) & (lo[y] <= hi[x] + gp), axis=1)
            yield x[ok], y[ok], owner[ok]

    return pairs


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


def _touching_bands(rows, t, a, b, ra, rb, slack, found, tolerances):
    """Band pairs (i, k), i < k, among bands ``ra``, ``rb`` of the close coarse triangle
    pairs (t[a], t[b]) (a of band ra), whose bands sampled ``tolerances.fine`` times finer
    along p and along the section cross or come within ``tolerances.touch`` of the size of
    each other (their triangles' distance, plus the fine bands' slack: the coarse ``slack``
    over the square of the factor). Only the fine strips near the other band's close
    triangles are compared; and first on bands sampled twice finer (slack / 4), whose close
    triangles the finer look then starts from (most pairs of a spring wound with small gaps
    end there: sure to touch, or surely not)."""
    n_rows = len(rows.p)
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
        out |= _touching_batch(rows, t, side_i[sel], side_k[sel], owner[sel] - start, pairs[start:stop], slack,
                               tolerances)
        if len(out) >= 16:
            break  # enough to report
        start = stop
    return out


def _touching_batch(rows, t, side_i, side_k, owner, pairs, slack, tolerances):
    """:func:`_touching_bands` for the band ``pairs`` (i, k): t[side_i[m]] and
    t[side_k[m]] are close triangles of bands i and k of pair ``owner[m]``."""
    rows_p, closed_section = rows.p, rows.spec.section.closed
    n_rows = len(rows_p)
    thr = tolerances.touch * rows.size
    pair_slack = np.array([slack[i] + slack[k] for i, k in pairs])
    prev = slack  # how far the triangles t are off the cone, per band
    sure = set()
    for factor in (2, tolerances.fine):
        # every band's finer rows at once (one placement of all their parameters)
        bands = sorted({i for n in np.unique(owner).tolist() for i in pairs[n]})
        # (a ring's last band ends at p = 1)
        ends = np.array([rows_p[i + 1] if i + 1 < n_rows else 1.0 for i in bands])
        ps = np.linspace(rows_p[bands], ends, factor + 1, axis=1).ravel()
        fine = rows.positions(ps, rows.section_points(factor))[0]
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
        last = factor == tolerances.fine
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
            crossed = crossing_pairs(both, x[idx], len(tris[0]) + y[idx], 1e-9 * rows.size)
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
