"""Exact cones in closed form, and their distance and normal angle to built faces (issue 17).

Nothing here reads GenCone: each exact cone is written from the sweep's definition (README
"Using it", "Frames", "More sweep rules") with numpy, and the built faces are read with OCC
alone (``Surface.value``, ``Face.normalAt``).

A cone whose sections lie in the planes normal to its spine is, with z the spine's parameter,

    S(z, t) = C(z) + E(z) R(theta(z)) diag(P1(z), P2(z)) sigma(t)

C the spine, E = [N B] (3 x 2) the frame's normal and binormal, R the twist (a turn in the
section plane from N towards B), P1, P2 the scales of the section's x and y, sigma the section
curve drawn in its own XY plane. Every :class:`Carrier` gives C, E, theta, P1, P2 and their
derivatives in closed form, so S_z and S_t, and the exact normal S_z x S_t, are closed forms
too. The outward side is the one away from the spine point C(z) (the sections here are convex
and hold the spine point).

For a sampled point X of a built face, the matching exact point is the foot of the
perpendicular from X on S (the exact normal there is what the face's normal must match): a
start from the nearest of dense spine samples, the section coordinates read in that section's
plane, then Gauss-Newton on |X - S(z, t)|^2.
"""

import math

import numpy as np


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def angle_between(a, b):
    """Angles (radians) between rows of a and b, by atan2 (no loss near 0)."""
    c = np.sum(a * b, axis=-1)
    s = np.linalg.norm(np.cross(a, b), axis=-1)
    return np.arctan2(s, c)


# --------------------------------------------------------------------------- carriers (spine, frame, laws)

class Carrier:
    """z in [z0, z1]; subclasses give spine(z) -> (C, C'), frame(z) -> (E, E') with E (m, 3, 2),
    and the laws theta, P1, P2 with their derivatives (defaults: no twist, scale 1)."""

    z0, z1 = 0.0, 1.0

    def theta(self, z):
        return np.zeros_like(z), np.zeros_like(z)

    def scales(self, z):
        one, zero = np.ones_like(z), np.zeros_like(z)
        return one, zero, one, zero  # P1, P1', P2, P2'

    def maps(self, z):
        """M(z) = E R D and M'(z), (m, 3, 2) each."""
        E, dE = self.frame(z)
        th, dth = self.theta(z)
        p1, dp1, p2, dp2 = self.scales(z)
        c, s = np.cos(th), np.sin(th)
        RD = np.empty((len(z), 2, 2))
        RD[:, 0, 0], RD[:, 0, 1], RD[:, 1, 0], RD[:, 1, 1] = c * p1, -s * p2, s * p1, c * p2
        dRD = np.empty((len(z), 2, 2))
        dRD[:, 0, 0] = -s * dth * p1 + c * dp1
        dRD[:, 0, 1] = -c * dth * p2 - s * dp2
        dRD[:, 1, 0] = c * dth * p1 + s * dp1
        dRD[:, 1, 1] = -s * dth * p2 + c * dp2
        return E @ RD, dE @ RD + E @ dRD


class Straight(Carrier):
    """The Z axis from 0 to length; a wholly straight path's frame (README "Frames"): N = X,
    B = Y. ``twist``: total degrees, linear in z; ``p1``, ``p2``: scale laws of x = z / length,
    each a function returning (P, dP/dx)."""

    def __init__(self, length, twist=0.0, p1=None, p2=None):
        self.z0, self.z1 = 0.0, float(length)
        self.w = math.radians(twist) / length
        self.p1, self.p2 = p1, p2 if p2 is not None else p1

    def spine(self, z):
        c = np.zeros((len(z), 3))
        c[:, 2] = z
        d = np.zeros((len(z), 3))
        d[:, 2] = 1.0
        return c, d

    def frame(self, z):
        E = np.zeros((len(z), 3, 2))
        E[:, 0, 0] = 1.0
        E[:, 1, 1] = 1.0
        return E, np.zeros_like(E)

    def theta(self, z):
        return self.w * z, np.full_like(z, self.w)

    def scales(self, z):
        if self.p1 is None:
            return super().scales(z)
        L = self.z1
        a, da = self.p1(z / L)
        b, db = self.p2(z / L)
        return a, da / L, b, db / L


class Arc(Carrier):
    """A circle of ``radius`` about the Z axis in the XY plane, z the angle from 0 to ``angle``
    (radians), counter-clockwise: C = r (cos z, sin z, 0); Frenet (= rotation-minimizing, the
    binormal is constant): N = -(cos z, sin z, 0) towards the centre, B = T x N = +Z."""

    def __init__(self, radius, angle):
        self.r, self.z0, self.z1 = float(radius), 0.0, float(angle)

    def spine(self, z):
        c, s, o = np.cos(z), np.sin(z), np.zeros_like(z)
        return self.r * np.stack([c, s, o], 1), self.r * np.stack([-s, c, o], 1)

    def frame(self, z):
        c, s, o = np.cos(z), np.sin(z), np.zeros_like(z)
        E = np.zeros((len(z), 3, 2))
        E[:, :, 0] = -np.stack([c, s, o], 1)
        E[:, 2, 1] = 1.0
        dE = np.zeros_like(E)
        dE[:, :, 0] = -np.stack([-s, c, o], 1)
        return E, dE


class Helix(Carrier):
    """The right-handed helix H(z) = (r cos z, r sin z, c z), c = pitch / 2 pi, z from 0 to
    ``turns`` 2 pi. Its Frenet frame in closed form, with k = sqrt(r^2 + c^2):
    T = (-r sin z, r cos z, c) / k, N = -(cos z, sin z, 0) (towards the axis),
    B = T x N = (c sin z, -c cos z, r) / k. The UpVector frame with up = +Z is the same: the
    binormal is Z made orthogonal to T, which lies in the plane of T and Z, orthogonal to N,
    so it is +-B, and B . Z = r / k > 0."""

    def __init__(self, radius, pitch, turns):
        self.r, self.c = float(radius), float(pitch) / (2 * math.pi)
        self.z0, self.z1 = 0.0, 2 * math.pi * turns
        self.k = math.hypot(self.r, self.c)

    def point(self, z):
        return np.stack([self.r * np.cos(z), self.r * np.sin(z), self.c * z], 1)

    def spine(self, z):
        c, s = np.cos(z), np.sin(z)
        return self.point(z), np.stack([-self.r * s, self.r * c, np.full_like(z, self.c)], 1)

    def frame(self, z):
        c, s, o = np.cos(z), np.sin(z), np.zeros_like(z)
        E = np.empty((len(z), 3, 2))
        E[:, :, 0] = -np.stack([c, s, o], 1)
        E[:, :, 1] = np.stack([self.c * s, -self.c * c, np.full_like(z, self.r)], 1) / self.k
        dE = np.empty_like(E)
        dE[:, :, 0] = -np.stack([-s, c, o], 1)
        dE[:, :, 1] = np.stack([self.c * c, self.c * s, o], 1) / self.k
        return E, dE


# --------------------------------------------------------------------------- sections

class Ellipse:
    """sigma(t) = (a cos t, b sin t): one smooth piece."""

    def __init__(self, a, b):
        self.a, self.b = float(a), float(b)

    def piece_of(self, uv):
        return 0

    def start(self, piece, uv):
        return np.arctan2(uv[:, 1] / self.b, uv[:, 0] / self.a)

    def curve(self, piece, t):
        return (np.stack([self.a * np.cos(t), self.b * np.sin(t)], 1),
                np.stack([-self.a * np.sin(t), self.b * np.cos(t)], 1))


class Rectangle:
    """The rectangle |x| <= hx, |y| <= hy: four straight pieces, each the whole line of its
    side (t is y on the sides x = +-hx, x on the sides y = +-hy), so the foot of a point near
    a corner stays on the face's own side."""

    def __init__(self, hx, hy):
        self.hx, self.hy = float(hx), float(hy)

    def piece_of(self, uv):
        """The side a point of the section plane is nearest in the rectangle's own scale:
        0: x = +hx, 1: y = +hy, 2: x = -hx, 3: y = -hy."""
        x, y = uv[0] / self.hx, uv[1] / self.hy
        if abs(x) >= abs(y):
            return 0 if x > 0 else 2
        return 1 if y > 0 else 3

    def start(self, piece, uv):
        return uv[:, 1] if piece in (0, 2) else uv[:, 0]

    def curve(self, piece, t):
        one, zero = np.ones_like(t), np.zeros_like(t)
        if piece in (0, 2):
            x = self.hx if piece == 0 else -self.hx
            return np.stack([x * one, t], 1), np.stack([zero, one], 1)
        y = self.hy if piece == 1 else -self.hy
        return np.stack([t, y * one], 1), np.stack([one, zero], 1)


# --------------------------------------------------------------------------- the exact cone

class ExactCone:
    def __init__(self, carrier, section):
        self.carrier, self.section = carrier, section
        self._zs = np.linspace(carrier.z0, carrier.z1, 801)
        self._cs = carrier.spine(self._zs)[0]

    def evaluate(self, piece, z, t):
        """S, S_z, S_t (m, 3) each."""
        C, dC = self.carrier.spine(z)
        M, dM = self.carrier.maps(z)
        sig, dsig = self.section.curve(piece, t)
        S = C + np.einsum("mij,mj->mi", M, sig)
        Sz = dC + np.einsum("mij,mj->mi", dM, sig)
        St = np.einsum("mij,mj->mi", M, dsig)
        return S, Sz, St

    def outward_normal(self, piece, z, t):
        S, Sz, St = self.evaluate(piece, z, t)
        n = _unit(np.cross(Sz, St))
        C = self.carrier.spine(z)[0]
        sign = np.sign(np.sum(n * (S - C), axis=1))
        return n * sign[:, None]

    def section_coordinates(self, X):
        """A start for the foot of points X (m, 3): z of the nearest spine sample refined by
        Newton on (X - C(z)) . C'(z) = 0 (the section planes are normal to the spine), and the
        section-plane coordinates (M^-1 (X - C)), (m, 2)."""
        d2 = np.sum(self._cs ** 2, axis=1)[None, :] - 2.0 * X @ self._cs.T
        z = self._zs[np.argmin(d2, axis=1)]
        for _ in range(4):
            C, dC = self.carrier.spine(z)
            h = 1e-5
            dC2 = (self.carrier.spine(z + h)[1] - self.carrier.spine(z - h)[1]) / (2 * h)
            g = np.sum((X - C) * dC, axis=1)
            dg = -np.sum(dC * dC, axis=1) + np.sum((X - C) * dC2, axis=1)
            z = z - g / dg
        C = self.carrier.spine(z)[0]
        M = self.carrier.maps(z)[0]
        uv = np.linalg.solve(np.einsum("mki,mkj->mij", M, M), np.einsum("mki,mk->mi", M, X - C)[..., None])[..., 0]
        return z, uv

    def foot(self, X, piece=None):
        """Exact parameters (piece, z, t) of the feet of X (m, 3) on the exact cone, and the
        distances. ``piece``: the section piece to project on (default: each point's own, from
        its start)."""
        z, uv = self.section_coordinates(X)
        if piece is None:
            pieces = {self.section.piece_of(p) for p in uv}
            if len(pieces) > 1:
                raise ValueError("points on several pieces: give the face's piece")
            piece = pieces.pop()
        t = self.section.start(piece, uv)
        for _ in range(12):
            S, Sz, St = self.evaluate(piece, z, t)
            r = X - S
            J = np.stack([Sz, St], axis=2)
            step = np.linalg.solve(np.einsum("mki,mkj->mij", J, J), np.einsum("mki,mk->mi", J, r)[..., None])[..., 0]
            z, t = z + step[:, 0], t + step[:, 1]
            if np.max(np.abs(step)) < 1e-13:
                break
        S, Sz, St = self.evaluate(piece, z, t)
        return piece, z, t, np.linalg.norm(X - S, axis=1)


# --------------------------------------------------------------------------- reading built faces with OCC

def face_grid(face, grid=40, per_span=1):
    """(u, v) of a grid x grid of the face's parameter range plus ``per_span`` points equally
    spaced inside each of its knot spans in either direction (1: the middles, where
    interpolants err most)."""
    u0, u1, v0, v1 = face.ParameterRange
    surface = face.Surface

    def params(lo, hi, knots):
        values = list(np.linspace(lo, hi, grid))
        ks = [k for k in knots if lo - 1e-12 <= k <= hi + 1e-12]
        for a, b in zip(ks, ks[1:]):
            values += list(np.linspace(a, b, per_span + 2)[1:-1])
        return sorted(values)

    uk = surface.getUKnots() if hasattr(surface, "getUKnots") else []
    vk = surface.getVKnots() if hasattr(surface, "getVKnots") else []
    return params(u0, u1, uk), params(v0, v1, vk)


def sample_face(face, grid=40, per_span=1):
    """Points and unit normals (following the face's orientation) of ``face`` on
    :func:`face_grid`, from OCC: the surface's normal, reversed on a reversed face, which is
    what ``Face.normalAt`` gives (checked here at the face's middle), at a fifth of its cost."""
    us, vs = face_grid(face, grid, per_span)
    pts, nrm = [], []
    surface = face.Surface
    sign = -1.0 if face.Orientation == "Reversed" else 1.0
    u0, u1, v0, v1 = face.ParameterRange
    um, vm = 0.5 * (u0 + u1), 0.5 * (v0 + v1)
    if (face.normalAt(um, vm) - surface.normal(um, vm) * sign).Length > 1e-12:
        raise AssertionError("Face.normalAt is not the surface's normal signed by the face's orientation")
    for u in us:
        for v in vs:
            p = surface.value(u, v)
            n = surface.normal(u, v)
            pts.append((p.x, p.y, p.z))
            nrm.append((sign * n.x, sign * n.y, sign * n.z))
    return np.array(pts), _unit(np.array(nrm))


def middle_point(face):
    u0, u1, v0, v1 = face.ParameterRange
    p = face.Surface.value(0.5 * (u0 + u1), 0.5 * (v0 + v1))
    return np.array([[p.x, p.y, p.z]])


def measure(exact, faces, grid=40, per_span=1):
    """The largest normal angle (signed: the face's orientation must be outward), the largest
    distance to the exact cone, and where the angle peaks (point, angle), over ``faces``."""
    worst_angle, worst_distance, where = 0.0, 0.0, None
    for face in faces:
        X, n = sample_face(face, grid, per_span)
        piece = exact.section.piece_of(exact.section_coordinates(middle_point(face))[1][0])
        piece, z, t, dist = exact.foot(X, piece)
        angle = angle_between(n, exact.outward_normal(piece, z, t))
        i = int(np.argmax(angle))
        if angle[i] > worst_angle:
            worst_angle, where = float(angle[i]), (tuple(np.round(X[i], 4)), float(z[i]), float(t[i]))
        worst_distance = max(worst_distance, float(dist.max()))
    return worst_angle, worst_distance, where
