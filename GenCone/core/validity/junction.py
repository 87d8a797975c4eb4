"""The check of a junction's patches (thesis VII.3's bridges and hole fills): nothing runs through
anything. A fine grid of triangles on every patch of the junction and on the cones that end at
it (as far from the node as the junction's patches reach), crossing pairs counted
(:func:`GenCone.core.validity.primitives.crossing_pairs`).

Every patch of a junction is joined G1 along all its sides (to a cone, a bridge or a fill's
quad), with the neighbour on the other side by construction, so two patches cannot cross next to
their common side; there the flat triangles of two grids that do not share their vertices would
cross by their chord error alone. So each grid leaves out a band of BAND cells along the sides
it shares (a cone only at its end at the node), and within one patch pairs of neighbouring cells.
"""

import numpy as np

from ..bspline import evaluate_poles
from .broadphase import aabb_pair_runs
from .primitives import crossing_pairs

#: cells of each junction patch's grid along each side
CELLS = 24
#: cells left out along each shared side (see the module)
BAND = 1


def _domain(knots, degree):
    return float(knots[degree]), float(knots[len(knots) - degree - 1])


def _grid(patch, us, vs):
    rows = evaluate_poles(patch.u_knots, patch.u_degree, patch.poles, us)[0]  # (nu, nv_poles, 3)
    return evaluate_poles(patch.v_knots, patch.v_degree, rows.transpose(1, 0, 2), vs)[0].transpose(1, 0, 2)


def patch_grids(junction_patches, cones=(), cells=None, band=None):
    """Grids (nu, nv, 3) of the junction's patches (all four sides shared) and of ``cones``:
    (SurfacePatch, end) pairs, the cone's face and which of its ends (0 or 1 in u) is at the
    node, sampled from one band past that end to its other end as finely as the junction's."""
    cells = CELLS if cells is None else cells
    band = BAND if band is None else band
    grids = []
    size = 0.0
    for p in junction_patches:
        (u0, u1), (v0, v1) = _domain(p.u_knots, p.u_degree), _domain(p.v_knots, p.v_degree)
        t = (band + np.arange(cells - 2 * band + 1)) / cells
        grid = _grid(p, u0 + t * (u1 - u0), v0 + t * (v1 - v0))
        grids.append(grid)
        size = max(size, float(np.max(np.linalg.norm(np.diff(grid, axis=0), axis=2))),
                   float(np.max(np.linalg.norm(np.diff(grid, axis=1), axis=2))))
    reach = float(np.max(np.ptp(np.concatenate([g.reshape(-1, 3) for g in grids]), axis=0))) if grids else 0.0
    for p, end in cones:
        # the cone as far from its end as the junction's patches reach (no patch goes farther;
        # beyond, branches running into each other are the tubes' test, branches_apart)
        grids.append(cone_grid(p, end, size, cells, band, reach))
    return grids


def cone_grid(p, end, size, cells=None, band=None, reach=None):
    """A grid (nu, nv, 3) of a cone's face at about ``size`` a cell (at most 4 ``cells`` each
    way): from one band of cells off its end ``end`` (0 or 1 in u; None: the whole face, no
    band) to as far from that end as ``reach`` (None: the other end)."""
    cells = CELLS if cells is None else cells
    band = BAND if band is None else band
    (u0, u1), (v0, v1) = _domain(p.u_knots, p.u_degree), _domain(p.v_knots, p.v_degree)
    skip = band if end is not None else 0
    coarse = _grid(p, np.linspace(u1, u0, 129) if end == 1 else np.linspace(u0, u1, 129), np.linspace(v0, v1, 9))
    along = np.concatenate([[0.0], np.cumsum(np.max(np.linalg.norm(np.diff(coarse, axis=0), axis=2), axis=1))])
    stop = len(along) - 1 if reach is None else int(min(np.searchsorted(along, reach) + 1, len(along) - 1))
    length = float(along[stop])
    far = stop / (len(along) - 1)
    around = float(np.max(np.linalg.norm(np.diff(coarse, axis=1), axis=2).sum(axis=1)))
    step = max(size, 1e-12 * max(length, around))
    nu = int(np.clip(np.ceil(length / step), 2, 4 * cells))
    nv = int(np.clip(np.ceil(around / step), 8, 4 * cells))
    t = far * (skip + np.arange(nu + 1) * (nu - skip) / nu) / nu  # from one band off the end
    us = u1 - t * (u1 - u0) if end == 1 else u0 + t * (u1 - u0)
    return _grid(p, us, np.linspace(v0, v1, nv + 1))


def grid_crossings(grids, skip_self=(), groups=None):
    """The number of crossing triangle pairs among the grids' triangles: any two of different
    grids, and two of one grid whose cells are not neighbours (but for the grids whose indices
    are in ``skip_self``: the cones', each checked whole by the cone's own validity check).
    ``groups``: a label per grid (None: each grid its own); two grids of one label are not
    compared with each other (the faces of one cone, which its own check judges together).

    The broad phase pairs tiles of 2 x 2 cells (their corners' boxes hold their triangles), each
    pair of tiles then giving its pairs of cells and those their pairs of triangles, each
    filtered by their boxes: a grid's cells all overlap their neighbours, so pairing triangles
    (or cells) directly made most of the broad phase's candidates out of neighbours, and the
    broad phase was nine tenths of the test's time; a tile's own cells are all neighbours."""
    skip_self = set(skip_self)
    quads, owner, cell_i, cell_j, tile_of = [], [], [], [], []
    tile_lo, tile_hi, tile_owner = [], [], []
    first = 0
    for k, g in enumerate(grids):
        nu, nv = g.shape[0] - 1, g.shape[1] - 1
        i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
        q = np.stack([g[:-1, :-1], g[1:, :-1], g[1:, 1:], g[:-1, 1:]], axis=2)  # (nu, nv, 4, 3)
        quads.append(q.reshape(-1, 4, 3))
        owner.append(np.full(i.size, k))
        cell_i.append(i.ravel())
        cell_j.append(j.ravel())
        nti, ntj = -(-nu // 2), -(-nv // 2)
        tile_of.append((first + (i // 2) * ntj + j // 2).ravel())
        lo, hi = q.min(axis=2), q.max(axis=2)
        pad = ((0, 2 * nti - nu), (0, 2 * ntj - nv), (0, 0))
        lo, hi = np.pad(lo, pad, mode="edge"), np.pad(hi, pad, mode="edge")
        tile_lo.append(lo.reshape(nti, 2, ntj, 2, 3).min(axis=(1, 3)).reshape(-1, 3))
        tile_hi.append(hi.reshape(nti, 2, ntj, 2, 3).max(axis=(1, 3)).reshape(-1, 3))
        tile_owner.append(np.full(nti * ntj, k))
        first += nti * ntj
    quads = np.concatenate(quads)
    owner, cell_i, cell_j, tile_of = (np.concatenate(x) for x in (owner, cell_i, cell_j, tile_of))
    tile_lo, tile_hi, tile_owner = (np.concatenate(x) for x in (tile_lo, tile_hi, tile_owner))
    # triangle 2 q is (a, b, c) of quad q, 2 q + 1 is (a, c, d)
    tris = np.stack([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]], axis=1).reshape(-1, 3, 3)
    size = float(np.ptp(quads.reshape(-1, 3), axis=0).max())
    lo, hi = quads.min(axis=1), quads.max(axis=1)
    tlo, thi = tris.min(axis=1), tris.max(axis=1)
    own = np.array([k not in skip_self for k in range(len(grids))], dtype=bool)
    group = np.arange(len(grids)) if groups is None else np.unique(np.asarray(groups), return_inverse=True)[1]
    # the cells of each tile, padded to four (-1: none)
    cells = np.full((len(tile_lo), 4), -1, dtype=np.int64)
    order = np.argsort(tile_of, kind="stable")
    counts = np.bincount(tile_of, minlength=len(tile_lo))
    slot = np.arange(len(order)) - np.repeat(np.cumsum(counts) - counts, counts)
    cells[tile_of[order], slot] = order
    count = 0
    for ta, tb in aabb_pair_runs(tile_lo, tile_hi, cell=float(np.median(np.max(tile_hi - tile_lo, axis=1)))):
        oa, ob = tile_owner[ta], tile_owner[tb]
        keep = np.where(oa == ob, own[oa], group[oa] != group[ob])
        ta, tb = ta[keep], tb[keep]
        if not len(ta):
            continue
        a = np.repeat(cells[ta], 4, axis=1).ravel()
        b = np.tile(cells[tb], (1, 4)).ravel()
        ok = (a >= 0) & (b >= 0)
        a, b = a[ok], b[ok]
        ok = np.all((lo[a] <= hi[b]) & (lo[b] <= hi[a]), axis=1)
        near = (owner[a] == owner[b]) & (np.abs(cell_i[a] - cell_i[b]) <= 1) & (np.abs(cell_j[a] - cell_j[b]) <= 1)
        a, b = a[ok & ~near], b[ok & ~near]
        if not len(a):
            continue
        t1 = (2 * a[:, None] + np.array([0, 0, 1, 1])).ravel()
        t2 = (2 * b[:, None] + np.array([0, 1, 0, 1])).ravel()
        ok = np.all((tlo[t1] <= thi[t2]) & (tlo[t2] <= thi[t1]), axis=1)
        t1, t2 = t1[ok], t2[ok]
        if len(t1):
            count += int(np.count_nonzero(crossing_pairs(tris, t1, t2, 1e-9 * size)))
    return count


def cap_crossings(rim, grids):
    """The number of edges of the ``grids``' cells that pass through a planar cap: the polygon
    ``rim`` (n, 3), the cap's closed boundary in order (its last point not repeated). An edge
    passes through it where its ends lie on both sides of the rim's plane (Newell's normal) and
    the point where it meets the plane lies inside the polygon (the even-odd rule in the plane).

    A surface crossing the cap meets its plane along a curve inside the rim; the cells that
    curve runs through have edges across the plane at points of it, so each such cell counts.
    The polygon's chords lie inside the rim where it is convex and outside by their chord
    error where it is concave: a surface counted there passes that close to the cone's side.
    The cap is not a grid of triangles: a fan from its centre would cover the outside of a
    section that is not star-shaped (a bean)."""
    rim = np.asarray(rim, dtype=float)
    centre = rim.mean(axis=0)
    normal = np.sum(np.cross(rim - centre, np.roll(rim, -1, axis=0) - centre), axis=0)
    area2 = float(np.linalg.norm(normal))
    if area2 <= 0.0:
        return 0
    normal /= area2
    e1 = rim[int(np.argmax(np.linalg.norm(rim - centre, axis=1)))] - centre
    e1 -= normal * float(e1 @ normal)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(normal, e1)
    poly = np.stack([(rim - centre) @ e1, (rim - centre) @ e2], axis=1)
    reach = float(np.max(np.linalg.norm(poly, axis=1)))
    x0, y0 = poly[:, 0], poly[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    count = 0
    for g in grids:
        for a, b in ((g[:-1], g[1:]), (g[:, :-1], g[:, 1:])):
            a, b = a.reshape(-1, 3), b.reshape(-1, 3)
            da, db = (a - centre) @ normal, (b - centre) @ normal
            across = (da > 0) != (db > 0)
            if not np.any(across):
                continue
            a, b, da, db = a[across], b[across], da[across], db[across]
            at = a + (da / (da - db))[:, None] * (b - a) - centre
            px, py = at @ e1, at @ e2
            near = px * px + py * py <= reach * reach
            px, py = px[near], py[near]
            for lo in range(0, len(px), 4096):  # the even-odd rule, a block of points at a time
                x, y = px[lo:lo + 4096, None], py[lo:lo + 4096, None]
                spans = (y0 > y) != (y1 > y)
                with np.errstate(divide="ignore", invalid="ignore"):
                    cut = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
                inside = np.count_nonzero(spans & (x < cut), axis=1) % 2 == 1
                count += int(np.count_nonzero(inside))
    return count


def cap_rim(patches, end, points):
    """The closed boundary (n, 3) of a planar cap: the rows of one segment's ``patches`` at the
    start (``end`` 0) or the end (1) of u, the section's pieces in their order round it,
    ``points`` a piece (each piece's last point is the next one's first, not repeated)."""
    rows = []
    for p in sorted(patches, key=lambda q: q.section_index):
        u = _domain(p.u_knots, p.u_degree)[end]
        v0, v1 = _domain(p.v_knots, p.v_degree)
        rows.append(_grid(p, [u], np.linspace(v0, v1, points + 1))[0, :-1])
    return np.concatenate(rows)
