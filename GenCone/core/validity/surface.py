"""The grid of the built surface: crossing triangle pairs of a fine grid on the B-spline faces
the build made, everywhere (the final guard's first stage, and the oracle of the tests)."""

import numpy as np

from ..linalg import cross
from .broadphase import aabb_pair_runs
from .primitives import crossing_pairs
from .tolerances import TOLERANCES


def surface_crossings(patches, per_span=4, min_cols=48, tolerances=TOLERANCES):
    """The number of crossing triangle pairs of a fine grid on B-spline patches, confirmed: a
    few crossings (fewer than ``tolerances.crossings_enough``) are looked for again on a grid
    twice as fine, whose count is returned. Flat triangles on curved faces that pass close to
    each other can cross where the faces do not, fewer at each finer grid; a true crossing
    stays at every resolution. A true fold gives many crossings: counting stops once there are
    that many (:func:`crossings_text` says "at least"), and they are not refined (the finer
    grid would take much memory). See :func:`_grid_crossings`."""
    enough = tolerances.crossings_enough
    count = _grid_crossings(patches, per_span, min_cols, enough)
    if 0 < count < enough:
        count = _grid_crossings(patches, 2 * per_span, 2 * min_cols, enough)
    return count


def crossings_text(count, tolerances=TOLERANCES):
    """'N crossing facets' for a count of :func:`surface_crossings` ('at least N' where it
    stopped counting)."""
    return "%s%d crossing facets" % ("at least " if count >= tolerances.crossings_enough else "", count)


def _grid_crossings(patches, per_span=4, min_cols=48, enough=None):
    """The number of crossing triangle pairs of a fine grid on B-spline patches (each knot span
    cut in ``per_span``, at least ``min_cols`` columns around), pairs sharing a vertex excepted
    (vertices are identified by position, so neighbours across patch boundaries are known).

    Unlike the check, which looks at the exact placed sections within a window along the cone,
    this looks at the surface actually built, everywhere, so it is the guard's first stage when
    a rule has been downgraded to a warning: OCC's boolean check can take very long on a
    surface that folds through itself, this does not. (OCC's boolean check does not look
    for a face folding through itself, and its tessellation of strongly stretched faces crosses
    itself where the faces do not, so neither could serve here.)"""
    from ..bspline import evaluate_poles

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
            # which makes the pairs, not the triangles, the cost. The step along is measured on a
            # coarse grid.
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
    # cells of the median box: the default (90th percentile) crowds a folded grid's cells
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
        # while the faces meet only on the edge (a twisted star's faces, whose sections OCC
        # finds to be exactly their shared edges). A real crossing goes on past one ring of
        # triangles.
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
