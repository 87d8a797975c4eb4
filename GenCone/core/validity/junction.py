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
        (u0, u1), (v0, v1) = _domain(p.u_knots, p.u_degree), _domain(p.v_knots, p.v_degree)
        coarse = _grid(p, np.linspace(u0, u1, 129) if end == 0 else np.linspace(u1, u0, 129), np.linspace(v0, v1, 9))
        # the cone as far from its end as the junction's patches reach (no patch goes farther;
        # beyond, branches running into each other are the tubes' test, branches_apart)
        along = np.concatenate([[0.0], np.cumsum(np.max(np.linalg.norm(np.diff(coarse, axis=0), axis=2), axis=1))])
        stop = int(min(np.searchsorted(along, reach) + 1, len(along) - 1))
        length = float(along[stop])
        far = stop / (len(along) - 1)
        around = float(np.max(np.linalg.norm(np.diff(coarse, axis=1), axis=2).sum(axis=1)))
        step = max(size, 1e-12 * max(length, around))
        nu = int(np.clip(np.ceil(length / step), 2, 4 * cells))
        nv = int(np.clip(np.ceil(around / step), 8, 4 * cells))
        t = far * (band + np.arange(nu + 1) * (nu - band) / nu) / nu  # from one band off the node
        us = u0 + t * (u1 - u0) if end == 0 else u1 - t * (u1 - u0)
        grids.append(_grid(p, us, np.linspace(v0, v1, nv + 1)))
    return grids


def grid_crossings(grids, skip_self=()):
    """The number of crossing triangle pairs among the grids' triangles: any two of different
    grids, and two of one grid whose cells are not neighbours (but for the grids whose indices
    are in ``skip_self``: the cones', each checked whole by the cone's own validity check).

    The broad phase pairs the grids' cells (quads: the box of a cell's four corners holds its
    two triangles), each pair of cells then giving its four pairs of triangles: half the boxes
    of pairing the triangles and a quarter of the pairs, the broad phase being nine tenths of
    the test's time."""
    skip_self = set(skip_self)
    quads, owner, cell_i, cell_j = [], [], [], []
    for k, g in enumerate(grids):
        i, j = np.meshgrid(np.arange(g.shape[0] - 1), np.arange(g.shape[1] - 1), indexing="ij")
        quads.append(np.stack([g[:-1, :-1], g[1:, :-1], g[1:, 1:], g[:-1, 1:]], axis=2).reshape(-1, 4, 3))
        owner.append(np.full(i.size, k))
        cell_i.append(i.ravel())
        cell_j.append(j.ravel())
    quads = np.concatenate(quads)
    owner, cell_i, cell_j = (np.concatenate(x) for x in (owner, cell_i, cell_j))
    # triangle 2 q is (a, b, c) of quad q, 2 q + 1 is (a, c, d)
    tris = np.stack([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]], axis=1).reshape(-1, 3, 3)
    size = float(np.ptp(quads.reshape(-1, 3), axis=0).max())
    lo, hi = quads.min(axis=1), quads.max(axis=1)
    tlo, thi = tris.min(axis=1), tris.max(axis=1)
    own = np.array([k not in skip_self for k in range(len(grids))], dtype=bool)
    count = 0
    for a, b in aabb_pair_runs(lo, hi, cell=float(np.median(np.max(hi - lo, axis=1)))):
        same = owner[a] == owner[b]
        near = same & (np.abs(cell_i[a] - cell_i[b]) <= 1) & (np.abs(cell_j[a] - cell_j[b]) <= 1)
        keep = ~near & (~same | own[owner[a]])
        a, b = a[keep], b[keep]
        if not len(a):
            continue
        ta = (2 * a[:, None] + np.array([0, 0, 1, 1])).ravel()
        tb = (2 * b[:, None] + np.array([0, 1, 0, 1])).ravel()
        ok = np.all((tlo[ta] <= thi[tb]) & (tlo[tb] <= thi[ta]), axis=1)
        ta, tb = ta[ok], tb[ok]
        if len(ta):
            count += int(np.count_nonzero(crossing_pairs(tris, ta, tb, 1e-9 * size)))
    return count
