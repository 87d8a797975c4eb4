"""The junction check's broad phase (GenCone.core.validity.junction.grid_crossings) against all
pairs of triangles tested one by one: tiles of cells, cells, triangles, neighbours left out."""

import numpy as np
import pytest

from GenCone.core.validity.junction import grid_crossings
from GenCone.core.validity.primitives import triangles_cross


def sheet(f, n=13):
    u, v = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n), indexing="ij")
    return np.stack(f(u, v), axis=-1)


def brute(grids, skip_self=()):
    """Every pair of triangles, but neighbouring cells of one grid and a skipped grid's own."""
    tris, info = [], []
    for k, g in enumerate(grids):
        for i in range(g.shape[0] - 1):
            for j in range(g.shape[1] - 1):
                a, b, c, d = g[i, j], g[i + 1, j], g[i + 1, j + 1], g[i, j + 1]
                for t in ((a, b, c), (a, c, d)):
                    tris.append(np.array(t))
                    info.append((k, i, j))
    tris = np.array(tris)
    size = float(np.ptp(tris.reshape(-1, 3), axis=0).max())
    a, b = np.triu_indices(len(tris), 1)
    ka, ia, ja = np.array(info)[a].T
    kb, ib, jb = np.array(info)[b].T
    same = ka == kb
    drop = same & (((np.abs(ia - ib) <= 1) & (np.abs(ja - jb) <= 1)) | np.isin(ka, list(skip_self)))
    a, b = a[~drop], b[~drop]
    return int(np.count_nonzero(triangles_cross(tris[a], tris[b], 1e-9 * size)))


FLAT = sheet(lambda u, v: (u, v, 0 * u))
WALL = sheet(lambda u, v: (0.5 + 0.013 * v, u, v - 0.47))  # through the flat sheet
AWAY = sheet(lambda u, v: (0.5 + 0.013 * v, u, v + 0.01))  # above it
# a figure of eight drawn up: the sheet runs through itself along a vertical line
ROLL = sheet(lambda u, v: (np.sin(2 * np.pi * u + 0.1) + 0.03 * u, 0.5 * np.sin(4 * np.pi * u + 0.2), v + 0.01 * u), n=25)


@pytest.mark.parametrize("grids, skip, crossing", [
    ([FLAT, WALL], (), True),
    ([FLAT, AWAY], (), False),
    ([ROLL], (), True),
    ([ROLL], (0,), False),
    ([FLAT, ROLL * 0.5 + 2.0], (1,), False),
])
def test_the_tiled_broad_phase_finds_what_all_pairs_find(grids, skip, crossing):
    expected = brute(grids, skip)
    assert grid_crossings(grids, skip_self=skip) == expected
    assert (expected > 0) == crossing
