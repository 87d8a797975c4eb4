"""The local fold (thesis IV.3-IV.4, sharpened): neighbouring sections crossing each other.

The sweep map F(p, w) = T(p) + A(p) w stops being locally one-to-one where the velocity of a
section point across its plane, dF/dp . n, changes sign relative to the spine's. For a section
in the normal plane this is 1 - kappa (w . N) <= 0, "the section reaches the centre of
curvature on the normal side"; the same test covers mitred corners (the sheared sections),
twist, orientation keys and morphing, and it is linear in w, so the section's boundary
decides. A fat section on the convex side passes; the thesis' circumscribed-radius test would
refuse it.
"""

import numpy as np

from .findings import finding


def local_folds(rows, tolerances):
    """Findings where consecutive placed sections (i, i+1) of one face cross: the move of each
    boundary point across the plane of section i (and of section i + 1), against the spine's;
    exact for circular motion. At most four, one per run of folding rows, at its worst."""
    spec = rows.spec
    path = spec.trajectory
    bad_runs = []
    for p, (pts, origin, normal) in zip(rows.row_p, rows.row_data):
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
        bad = worst < tolerances.local_margin
        if not np.any(bad):
            continue
        edges = np.flatnonzero(np.diff(np.r_[0, bad.astype(int), 0]))
        for start, stop in zip(edges[::2], edges[1::2]):
            i = start + int(np.argmin(worst[start:stop]))
            bad_runs.append((float(0.5 * (p[i] + p[i + 1])), float(worst[i]), pts[i], origin[i], int(np.argmin(ratio[i]))))
    out = []
    for p, worst, pts, origin, j in bad_runs[:4]:
        x = float(np.clip(spec.profile.evaluate(np.array([p]))[0][0], 0, 1))
        s = x * rows.length
        d = path.evaluate(np.array([s]), 2)
        v = np.linalg.norm(d[1][0])
        tangent = d[1][0] / max(v, 1e-300)
        kvec = (d[2][0] - np.dot(d[2][0], tangent) * tangent) / max(v * v, 1e-300)
        kappa = float(np.linalg.norm(kvec))
        corner = _near_corner(rows, s)
        if corner is not None:
            message = ("the sections sheared onto the miter plane of the corner at s=%.6g mm cross each other near "
                       "p=%.4g (x=%.4g, s=%.6g mm): the section is too large for that corner and the edges next to "
                       "it; shrink the profile there, lengthen the edges or round the corner" % (corner, p, x, s))
        elif kappa * rows.size > 1e-6:
            reach = float(np.dot(pts[j] - origin, kvec / kappa))
            message = ("the section reaches the centre of curvature at p=%.4g (x=%.4g, s=%.6g mm): the trajectory "
                       "bends with radius %.4g mm there but the section extends %.4g mm towards the inside of the "
                       "bend, so the cone folds through itself; reduce the profile there or smooth the trajectory"
                       % (p, x, s, 1 / kappa, reach))
        else:
            message = ("neighbouring sections cross each other at p=%.4g (x=%.4g, s=%.6g mm): the section turns "
                       "(twist, orientation or frame) too fast for its size there, so the cone folds through "
                       "itself; slow the turn down or shrink the profile there" % (p, x, s))
        out.append(finding("local-overlap", message, p=p, x=x, s=s))
    return out


def _near_corner(rows, s):
    """Arc length of the trajectory corner whose mitred edges hold s (the nearest), or None."""
    corners = getattr(rows.sampler.frames, "corners", None)
    if not corners:
        return None
    offsets = rows.spec.trajectory.offsets
    best = None
    for i, j, _ in corners:
        at = float(offsets[j])
        lo, hi = float(offsets[i]), float(offsets[j + 1]) if j + 1 < len(offsets) else float(offsets[-1])
        if lo - 1e-9 <= s <= hi + 1e-9 and (best is None or abs(at - s) < abs(best - s)):
            best = at
    return best
