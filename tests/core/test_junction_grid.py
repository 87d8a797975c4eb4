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


def _annulus_sector(n=400):
    """The closed boundary of {1 <= r <= 2, 30 <= theta <= 330 degrees} in z = 0: a C, not
    star-shaped about its centroid (which lies in its notch's mouth or its hole)."""
    t = np.radians(np.linspace(30.0, 330.0, n))
    outer = np.stack([2 * np.cos(t), 2 * np.sin(t), 0 * t], axis=1)
    inner = np.stack([np.cos(t[::-1]), np.sin(t[::-1]), 0 * t], axis=1)
    return np.concatenate([outer, inner])


def _pin(x, y):
    """A narrow vertical strip through (x, y, 0): a (2, 4) grid whose two columns each cross
    z = 0 once (no vertex on the plane)."""
    z = np.linspace(-1.0, 1.0, 4)
    return np.stack([np.stack([np.full(4, x + dx), np.full(4, y), z], axis=1) for dx in (0.0, 0.01)])


def _in_sector(x, y):
    r, theta = np.hypot(x, y), np.degrees(np.arctan2(y, x)) % 360.0
    return 1.0 <= r <= 2.0 and 30.0 <= theta <= 330.0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_cap_crossings_count_the_edges_through_the_cap_itself(seed):
    """Strips through a C-shaped cap and around it, the cap turned and moved anywhere: each strip
    through the cap counts its two crossing edges; one through the C's notch, its hole (where
    a fan from the centroid would be) or outside it, or one lying flat above it, none. The
    expected count is the closed form of the sector (polar coordinates), not a polygon test."""
    from GenCone.core.validity.junction import cap_crossings

    rng = np.random.default_rng(seed)
    spots = [(-1.5, 0.0), (0.0, 1.5), (1.2 * np.cos(2.0), 1.2 * np.sin(2.0)), (0.0, 0.0), (1.5, 0.0),
             (1.9 * np.cos(0.3), 1.9 * np.sin(0.3)), (3.0, 0.0), (0.0, -0.5)]
    expected = 2 * sum(_in_sector(x, y) for x, y in spots)
    assert expected == 6
    flat = sheet(lambda u, v: (4 * u - 2, 4 * v - 2, 0 * u + 0.25))
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    shift = rng.normal(size=3) * 10

    def moved(points):
        return points @ q.T + shift

    grids = [moved(_pin(x, y)) for x, y in spots] + [moved(flat)]
    assert cap_crossings(moved(_annulus_sector()), grids) == expected
    assert cap_crossings(moved(_annulus_sector()[::-1]), grids) == expected  # either way round
