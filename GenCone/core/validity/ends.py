"""End faces: another part of the cone passing through the cone's open end crosses no section
and no band, only the planar face that fills the first or last section."""

import numpy as np

from ..linalg import cross, unit
from .primitives import segment_distance, segments_cross_2d
from .bands import deviations
from .rows import off_run


def end_face_overlaps(rows, folds, tolerances):
    """("end-overlap", end row, band row) of the bands that cross the cone's planar end faces
    (closed sections of a solid that is not a ring, planar sections). ``folds``: the stretches
    along the cone (travel, (n, 2)) where the local look found folds."""
    spec = rows.spec
    if not (spec.section.closed and spec.solid and not rows.ring and spec.profile3 is None):
        return []
    return [("end-overlap", end, int(k)) for end, k in _end_face_hits(rows, folds, tolerances)]


def _end_face_hits(rows, folds, tolerances):
    """(end row, band row) where a triangle of a band between consecutive sections crosses
    the planar face filling the first or last section (even-odd inside its polygon). The
    bands next to the end along the cone are left out as in the band check (within two
    section radii, unless the trajectory has turned between them). Bands and face are flat
    between their points: the bands off the cone by up to their slack, the face's polygon
    inside the exact section by its row's sag (:func:`deviations`). So a band that comes within
    ``tolerances.touch`` of the size of the face comes within the largest slack, the sag and
    that of the polygon: such bands are sampled again ``tolerances.fine`` times finer along p
    and along the section, and what comes within ``tolerances.touch`` of the size of the face
    is taken for a crossing (an earlier turn of a helix can run just inside the rim of the end
    face)."""
    pts, origin, normal, travel, radius, rows_p = rows.points, rows.origins, rows.normals, rows.travel, rows.radius, rows.p
    size, fine_factor, radii = rows.size, tolerances.fine, tolerances.apart_radii
    n_rows, n_cols = pts.shape[:2]
    eps = 1e-9 * size
    slack, sag = deviations(rows, tolerances)
    out = []
    bands = np.arange(n_rows - 1)
    band_lo, band_hi = rows.band_lo, rows.band_hi  # of the bands between rows k and k + 1 (not a ring here)
    for end in (0, n_rows - 1):
        poly = pts[end]
        if radius[end] <= 1e-9 * size:
            continue  # the cone closes to a point there: no face
        margin = float(slack.max()) + float(sag[end]) + tolerances.touch * size
        n = normal[end]
        c = poly.mean(axis=0)
        gap = np.minimum(np.abs(bands - end), np.abs(bands + 1 - end))
        way = np.minimum(np.abs(travel[bands] - travel[end]), np.abs(travel[bands + 1] - travel[end]))
        chord = np.minimum(np.linalg.norm(origin[bands] - origin[end], axis=1),
                           np.linalg.norm(origin[bands + 1] - origin[end], axis=1))
        reach = radii * np.maximum(radius[end], np.maximum(radius[bands], radius[bands + 1])) + 1e-9 * size
        if rows.spec.trajectory.closed:
            # the two ends meet (a closed trajectory with different end sections, which the
            # build refuses by its own rule): what is near one end is near the other
            loop = travel[-1] + float(np.linalg.norm(origin[-1] - origin[0]))
            way = np.minimum(way, loop - way)
            gap = np.minimum(gap, n_rows - 1 - gap)
        keep = (gap >= 1) & ((way > reach) | ((gap >= 2) & (chord < tolerances.turned_chord * way)))
        # a local fold also runs through the end faces near it: that is its finding already
        for run in folds:
            keep &= (off_run(travel[bands], run) > reach) & (off_run(travel[bands + 1], run) > reach)
        lo, hi = poly.min(axis=0) - margin, poly.max(axis=0) + margin
        keep &= np.all(band_lo <= hi, axis=1) & np.all(band_hi >= lo, axis=1)
        near_rows = bands[keep]
        if not len(near_rows):
            continue
        e1 = unit(poly[np.argmax(np.linalg.norm(poly - c, axis=1))] - c)
        face = (c, n, e1, cross(n, e1), poly)
        hit, near = _face_crossings(face, pts[near_rows], pts[near_rows + 1], eps, margin)
        found = set(near_rows[hit].tolist())
        if np.any(near & ~hit):
            # finer along p and along the section; what comes within touch of the size of the
            # face is taken as running into it
            dense = rows.section_points(fine_factor)
            fine_face = rows.positions(np.array([rows_p[end]]), dense)[0][0]
            face = (c, n, e1, cross(n, e1), fine_face)
            for k in near_rows[near & ~hit]:
                fine = rows.positions(np.linspace(rows_p[k], rows_p[k + 1], fine_factor + 1), dense)[0]
                if np.any(_face_crossings(face, fine[:-1], fine[1:], eps, tolerances.touch * size)[1]):
                    found.add(int(k))
        for k in sorted(found)[:16]:
            out.append((end, int(k)))
    return out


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

