"""Section morphing: the section changes from one key section to the next along the cone
(thesis III.2.3.2).

Key sections are made compatible before anything is interpolated:

* correspondence: every key section is measured by normalised arc length from a start point;
  the starts and directions of the later sections are chosen to match the first one (the
  renumbering of III.2.3.2.2: the shift of start point, and the reversal, that bring the
  corresponding points closest), so the morph does not twist;
* pieces: all sections are cut at the union of their vertices (in that common normalised arc
  length), so a square and a circle both have four pieces, the circle's corners being where the
  square's are (the thesis' point insertion on the section with fewer points);
* representation: each piece is sampled at the same parameters on every key section and
  interpolated with the same knots (straight on every key: a line, exactly), so corresponding
  poles exist.

Between two keys the poles move as in III.2.3.2.1: the direction from the section's origin by
slerp, its length linearly (``morph``).
"""

from dataclasses import dataclass
from typing import List

import numpy as np

from .errors import InputError
from .path import Path, unit_tangent
from .sampling import adaptive_segments, tangent_angles

_PROBES = 240  # points per section to measure the correspondence of two sections


def morph(v0, v1, u):
    """Thesis III.2.3.2.1: |V_u| = |V0| + u (|V1| - |V0|), direction slerped from V0 to V1.

    ``v0``, ``v1``: (..., dim) vectors from the section origin; ``u`` broadcasts against their
    leading shape. Where a vector is zero the interpolation is linear.
    """
    v0 = np.asarray(v0, dtype=float)
    v1 = np.asarray(v1, dtype=float)
    u = np.asarray(u, dtype=float)[..., None]
    n0 = np.linalg.norm(v0, axis=-1, keepdims=True)
    n1 = np.linalg.norm(v1, axis=-1, keepdims=True)
    ok = (n0 > 1e-12) & (n1 > 1e-12)
    d0 = v0 / np.where(ok, n0, 1.0)
    d1 = v1 / np.where(ok, n1, 1.0)
    cos = np.clip(np.sum(d0 * d1, axis=-1, keepdims=True), -1.0, 1.0)
    theta = np.arccos(cos)
    small = theta < 1e-9
    sin = np.where(small, 1.0, np.sin(theta))
    a = np.where(small, 1.0 - u, np.sin((1.0 - u) * theta) / sin)
    b = np.where(small, u, np.sin(u * theta) / sin)
    direction = a * d0 + b * d1
    curved = ((1.0 - u) * n0 + u * n1) * direction
    return np.where(ok, curved, (1.0 - u) * v0 + u * v1)


@dataclass
class KeySection:
    """A key section on its arc-length path, with the start shift and direction chosen."""

    path: Path
    closed: bool
    shift: float = 0.0  # normalised arc length of the start point
    reverse: bool = False

    def at(self, u):
        """Points at normalised arc lengths u (0..1) from the (matched) start."""
        u = np.asarray(u, dtype=float)
        w = (self.shift - u) if self.reverse else (self.shift + u)
        if self.closed:
            w = np.mod(w, 1.0)
        return self.path.point(np.clip(w, 0.0, 1.0) * self.path.length)

    def corners(self):
        """Normalised arc lengths (the section's own) of its vertices where the tangent turns;
        a smooth join, like a circle's seam, is no vertex for the morph."""
        path = self.path
        out = [0.0] if not self.closed else []
        n = len(path.curves)
        joints = list(range(1, n)) + ([0] if self.closed else [])
        for j in joints:
            i = j - 1 if j else n - 1
            # unit tangents from the first non-zero derivative: a C2 section whose tripled control
            # points stop it (thesis III.2.3.2.2, "C2 but not G2") has its corners where C' = 0
            fa, fb = path.fast[i], path.fast[j]
            a = unit_tangent(fa.evaluate(np.array([fa.domain[1]]), 3, left=True), True, fa.scales)[0]
            b = unit_tangent(fb.evaluate(np.array([fb.domain[0]]), 3), False, fb.scales)[0]
            if np.linalg.norm(a - b) > 1e-7:
                out.append(path.offsets[j] / path.length)
        if not self.closed:
            out.append(1.0)
        return np.array(out)

    def vertices(self):
        """Normalised arc lengths (in the matched coordinate) of the section's corners."""
        raw = self.corners()
        w = (self.shift - raw) if self.reverse else (raw - self.shift)
        if self.closed:
            w = np.mod(w, 1.0)
        return w


def _match(first, key):
    """Choose the start shift and direction of ``key`` that bring its points closest to those
    of ``first`` (thesis III.2.3.2.2)."""
    u = np.linspace(0.0, 1.0, _PROBES, endpoint=not first.closed)
    target = first.at(u)

    def costs(starts, reverse):
        """The cost of each start: the points of :meth:`KeySection.at` with that start, all
        starts in one evaluation of the key (one per start made a morph's plan 0.2 s), each
        summed as one start's would be."""
        w = (starts[:, None] - u[None, :]) if reverse else (starts[:, None] + u[None, :])
        if key.closed:
            w = np.mod(w, 1.0)
        points = key.path.point(np.clip(w, 0.0, 1.0).ravel() * key.path.length).reshape(w.shape + (-1,))
        return [float(np.sum((at - target) ** 2)) for at in points]

    best = None
    shifts = np.linspace(0.0, 1.0, _PROBES, endpoint=False) if key.closed else np.zeros(1)
    for reverse in (False, True):
        starts = shifts + (1.0 if (reverse and not key.closed) else 0.0)
        for shift, cost in zip(starts, costs(starts, reverse)):
            if best is None or cost < best[0]:
                best = (cost, float(shift), reverse)
    key.shift, key.reverse = best[1], best[2]
    if key.closed:
        # refine the shift between neighbouring candidates (golden section on the cost)
        step = 1.0 / _PROBES
        lo, hi = key.shift - step, key.shift + step
        for _ in range(40):
            m1, m2 = lo + (hi - lo) * 0.382, lo + (hi - lo) * 0.618
            c1, c2 = costs(np.array([m1 % 1.0, m2 % 1.0]), key.reverse)
            if c1 < c2:
                hi = m2
            else:
                lo = m1
        key.shift = (0.5 * (lo + hi)) % 1.0
        # a start next to a corner is that corner: sampled costs straddle corners unevenly
        corners = key.corners()
        if len(corners):
            gap = np.abs((corners - key.shift + 0.5) % 1.0 - 0.5)
            if gap.min() < 2.0 / _PROBES:
                key.shift = float(corners[np.argmin(gap)])


@dataclass
class MorphPlan:
    """Compatible key sections: one polynomial B-spline per piece, same knots on every key."""

    p: np.ndarray  # profile parameters of the keys, increasing, p[0] = 0
    degrees: List[int]
    knots: List[np.ndarray]
    periodic: List[bool]
    poles: List[np.ndarray]  # per piece: (n_keys, n_poles, 3)
    error: float
    angle: float = 0.0  # how far (radians) the pieces' tangents can be off the key sections' (with angle_tol)

    def tracks_poles(self, p):
        """Poles of the section at profile parameters p: (m, K, 3), K all pieces' poles."""
        p = np.atleast_1d(np.asarray(p, dtype=float))
        stacked = np.concatenate(self.poles, axis=1)  # (keys, K, 3)
        k = np.clip(np.searchsorted(self.p, p, side="right") - 1, 0, len(self.p) - 2)
        w = np.clip((p - self.p[k]) / (self.p[k + 1] - self.p[k]), 0.0, 1.0)
        return morph(stacked[k], stacked[k + 1], w[:, None])


def plan_morph(sections, tol, degree=5, angle_tol=None):
    """A :class:`MorphPlan` for key sections [(p, Section), ...] (the first at p = 0): every
    piece within ``tol`` of every key section and, with ``angle_tol``, its tangents within that
    angle of the key sections' (the surface's normals follow the section's tangents)."""
    ps = np.array([float(p) for p, _ in sections])
    closed = [sec.closed for _, sec in sections]
    if len(set(closed)) > 1:
        raise InputError("the morph sections must all be closed or all open (the section at p=%.4g is %s)"
                         % (ps[closed.index(not closed[0])], "open" if closed[0] else "closed"))
    keys = [KeySection(Path(sec.curves), sec.closed) for _, sec in sections]
    for key in keys[1:]:
        _match(keys[0], key)
    cuts = np.unique(np.round(np.concatenate([k.vertices() for k in keys] + [[0.0, 1.0]]), 12))
    cuts = cuts[(cuts >= 0.0) & (cuts <= 1.0)]
    merged = [cuts[0]]
    for c in cuts[1:]:
        if c - merged[-1] > 1e-9:
            merged.append(c)
    cuts = np.array(merged)
    if cuts[-1] < 1.0:
        cuts = np.append(cuts, 1.0)
    single_closed = closed[0] and len(cuts) == 2
    degrees, knots, periodic, poles, error, turned = [], [], [], [], 0.0, 0.0
    for a, b in zip(cuts[:-1], cuts[1:]):
        def fn(v, a=a, b=b):
            u = a + (b - a) * np.asarray(v)
            return np.stack([key.at(u) for key in keys], axis=1)  # (m, keys, 3)

        ends = fn(np.linspace(0.0, 1.0, 9))
        chord = ends[-1] - ends[0]
        straight = not single_closed and np.all(np.linalg.norm(
            (ends - ends[:1]) - np.sum((ends - ends[:1]) * chord, axis=-1, keepdims=True) * chord
            / np.maximum(np.sum(chord * chord, axis=-1, keepdims=True), 1e-300), axis=-1) <= 1e-9 * (
            1.0 + np.linalg.norm(chord, axis=-1).max()))
        if straight:
            degrees.append(1)
            knots.append(np.array([0.0, 0.0, 1.0, 1.0]))
            periodic.append(False)
            pts = fn(np.array([0.0, 1.0]))
            poles.append(np.swapaxes(pts, 0, 1))
            continue
        found = []
        angle = None if angle_tol is None else (angle_tol, tangent_angles(fn, 0.0, 1.0, single_closed, degree), found)
        params, kn, pl, err = adaptive_segments(fn, [(0.0, 1.0)], tol, degree, single_closed, [16],
                                                "the morph sections", angle=angle)[0]
        turned = max(turned, found[0] if found else 0.0)
        degrees.append(degree)
        knots.append(kn)
        periodic.append(single_closed)
        poles.append(np.swapaxes(pl, 0, 1))  # (keys, n_poles, 3)
        error = max(error, err)
    return MorphPlan(ps, degrees, knots, periodic, poles, error, turned)
