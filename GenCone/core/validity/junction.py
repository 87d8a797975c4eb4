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


def grid_crossings(grids):
    """The number of crossing triangle pairs among the grids' triangles: any two of different
    grids, and two of one grid whose cells are not neighbours."""
    tris, owner, cell_i, cell_j = [], [], [], []
    for k, g in enumerate(grids):
        a, b, c, d = g[:-1, :-1], g[1:, :-1], g[1:, 1:], g[:-1, 1:]
        i, j = np.meshgrid(np.arange(g.shape[0] - 1), np.arange(g.shape[1] - 1), indexing="ij")
        for tri in (np.stack([a, b, c], axis=2), np.stack([a, c, d], axis=2)):
            tris.append(tri.reshape(-1, 3, 3))
            owner.append(np.full(tri.shape[0] * tri.shape[1], k))
            cell_i.append(i.ravel())
            cell_j.append(j.ravel())
    tris = np.concatenate(tris)
    owner, cell_i, cell_j = (np.concatenate(x) for x in (owner, cell_i, cell_j))
    size = float(np.ptp(tris.reshape(-1, 3), axis=0).max())
    lo, hi = tris.min(axis=1), tris.max(axis=1)
    count = 0
    for a, b in aabb_pair_runs(lo, hi, cell=float(np.median(np.max(hi - lo, axis=1)))):
        near = (owner[a] == owner[b]) & (np.abs(cell_i[a] - cell_i[b]) <= 1) & (np.abs(cell_j[a] - cell_j[b]) <= 1)
        a, b = a[~near], b[~near]
        if len(a):
            count += int(np.count_nonzero(crossing_pairs(tris, a, b, 1e-9 * size)))
    return count
