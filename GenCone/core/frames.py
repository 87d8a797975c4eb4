"""Frames carried along the trajectory (thesis III.1.1.1, III.2.2.1, III.2.4).

A frame is a 3x3 matrix whose columns are (N, B, TG): the normal, the binormal and the unit
tangent. (N, B, TG) is right handed, so section-local (x, y, z) maps to x N + y B + z TG
without mirroring. Frames are functions of the arc length s only, never of the sampling, so
adaptive refinement sees one fixed surface.
"""

import numpy as np

from .errors import InputError, TrajectoryError

FRAME_MODES = ("Frenet", "Fixed")

_CORNER_ANGLE = 1e-6  # radians: tangents that differ by more make a sharp corner


def unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0, n, 1.0)


def frame_matrix(normal, binormal, tangent):
    """Stack column vectors into frames (m, 3, 3) with columns N, B, TG."""
    return np.stack([normal, binormal, tangent], axis=-1)


def default_normal(tangent):
    """A deterministic normal for straight trajectories.

    The global axis least aligned with the tangent (X first, then Y, then Z), made
    orthogonal to it: a trajectory along Z gets N = X and B = Y, so a section sketched in the
    XY plane keeps its look.
    """
    tangent = np.atleast_2d(tangent)
    axes = np.eye(3)
    dots = np.abs(tangent @ axes.T)
    ref = axes[np.argmin(dots + np.array([0.0, 1e-9, 2e-9]), axis=1)]
    n = ref - np.sum(ref * tangent, axis=1, keepdims=True) * tangent
    return unit(n)


def rotate_about(v, axis, angle):
    """Rodrigues rotation of vectors ``v`` about unit ``axis`` by ``angle`` (all broadcast)."""
    angle = np.asarray(angle, dtype=float)[..., None]
    c, s = np.cos(angle), np.sin(angle)
    return v * c + np.cross(axis, v) * s + axis * np.sum(axis * v, axis=-1, keepdims=True) * (1 - c)


class FrameField:
    """Base of the frame modes: ``at(s)`` returns frames (m, 3, 3) at arc lengths s.

    ``located`` may pass what :meth:`Path.locate_evaluate` (s, 2) already returned for these s,
    so a caller that needs positions too inverts the arc length only once.
    """

    def __init__(self, path):
        self.path = path

    def tangent(self, s):
        d = self.path.evaluate(s, 1)
        return unit(d[1])

    def at(self, s, located=None):
        raise NotImplementedError


class FrenetFrames(FrameField):
    """The Frenet frame where curvature defines it (thesis III.1.1.1, numerator corrected to
    T'(T'.T'') as noted in the seed guide), with straight edges carrying the normal of their
    curved neighbours (thesis III.2.4: start/end runs copy it, middle runs turn it evenly about
    the tangent, by length) and a deterministic normal on a wholly straight trajectory.
    """

    def __init__(self, path, check_corners=True):
        super().__init__(path)
        if check_corners:
            self._check_corners()
        self.straight = [c.is_straight() for c in path.curves]
        self._runs = self._straight_runs()

    def _check_corners(self):
        path = self.path
        n = len(path.curves)
        pairs = [(i, i + 1) for i in range(n - 1)]
        if path.closed:
            pairs.append((n - 1, 0))
        for i, j in pairs:
            a = unit(path.curves[i].evaluate(path.curves[i].domain[1], 1)[1])[0]
            b = unit(path.curves[j].evaluate(path.curves[j].domain[0], 1)[1])[0]
            angle = float(np.arccos(np.clip(a @ b, -1.0, 1.0)))
            if angle > _CORNER_ANGLE:
                s = path.offsets[j] if j else path.length
                raise TrajectoryError(
                    "the trajectory has a sharp corner of %.3g degrees at s=%.6g mm (between edges %d and %d); "
                    "round it with a fillet or tangent arc, sharp corners are not supported yet"
                    % (np.degrees(angle), s, i + 1, j + 1)
                )

    def _curved_normal(self, index, t, d=None):
        """Frenet normal and tangent on a curved curve, from its derivatives d = (C, C', C'')."""
        if d is None:
            d = self.path.fast[index].evaluate(t, 2)
        tg = unit(d[1])
        perp = d[2] - np.sum(d[2] * tg, axis=-1, keepdims=True) * tg
        size = np.linalg.norm(perp, axis=-1)
        scale = np.linalg.norm(d[1], axis=-1) ** 2
        bad = size <= 1e-12 * np.maximum(scale, 1e-300)
        if np.any(bad):
            where = self.path.arc_length_of(index, np.atleast_1d(t)[bad][:1])[0]
            raise TrajectoryError(
                "the Frenet frame is undefined at s=%.6g mm (the curve is straight or inflects there); "
                "use FrameMode 'Fixed' or a curve without inflection" % where
            )
        return unit(perp), tg

    def _straight_runs(self):
        """For each straight curve: (run start s, run length, normal before, normal after)."""
        path = self.path
        n = len(path.curves)
        runs = {}
        i = 0
        while i < n:
            if not self.straight[i]:
                i += 1
                continue
            j = i
            while j + 1 < n and self.straight[j + 1]:
                j += 1
            before = after = None
            prev_i, next_i = i - 1, j + 1
            if path.closed:
                prev_i %= n
                next_i %= n
            if 0 <= prev_i < n and not self.straight[prev_i]:
                c = path.curves[prev_i]
                before = self._curved_normal(prev_i, np.array([c.domain[1]]))[0][0]
            if 0 <= next_i < n and not self.straight[next_i]:
                c = path.curves[next_i]
                after = self._curved_normal(next_i, np.array([c.domain[0]]))[0][0]
            start = path.offsets[i]
            length = path.offsets[j + 1] - start
            for k in range(i, j + 1):
                runs[k] = (start, length, before, after)
            i = j + 1
        return runs

    def at(self, s, located=None):
        s = np.atleast_1d(np.asarray(s, dtype=float))
        idx, t, d = located if located is not None else self.path.locate_evaluate(s, 2)
        normal = np.empty((len(s), 3))
        tangent = np.empty((len(s), 3))
        for i in np.unique(idx):
            m = idx == i
            if not self.straight[i]:
                normal[m], tangent[m] = self._curved_normal(i, t[m], d[:3, m])
                continue
            tg = unit(d[1, m])
            tangent[m] = tg
            start, length, before, after = self._runs[i]
            if before is None and after is None:
                normal[m] = default_normal(tg)
            elif after is None:
                normal[m] = before
            elif before is None:
                normal[m] = after
            else:
                angle = np.arctan2(np.cross(before, after) @ tg[0], before @ after)
                frac = np.clip((s[m] - start) / length, 0.0, 1.0)
                normal[m] = rotate_about(before[None, :], tg, angle * frac)
        normal = unit(normal - np.sum(normal * tangent, axis=1, keepdims=True) * tangent)
        return frame_matrix(normal, np.cross(tangent, normal), tangent)


class FixedFrames(FrameField):
    """The first frame kept along the whole trajectory (thesis III.2.2.1, "repère fixe")."""

    def __init__(self, path):
        super().__init__(path)
        try:
            self.first = FrenetFrames(path, check_corners=False).at(np.array([0.0]))[0]
        except TrajectoryError:
            tg = self.tangent(np.array([0.0]))
            n = default_normal(tg)
            self.first = frame_matrix(n, np.cross(tg, n), tg)[0]

    def at(self, s, located=None):
        s = np.atleast_1d(s)
        return np.broadcast_to(self.first, (len(s), 3, 3)).copy()


def make_frames(path, mode="Frenet"):
    """The frame field of ``mode`` (one of :data:`FRAME_MODES`) along ``path``."""
    if mode == "Frenet":
        return FrenetFrames(path)
    if mode == "Fixed":
        return FixedFrames(path)
    raise InputError("unknown FrameMode %r: use one of %s" % (mode, ", ".join(FRAME_MODES)))
