"""How smooth a shape is, measured with OCC alone (no GenCone code): the normal angle across
every seam between faces, and the angle between a tube's normals and the exact tube's.

A *seam* is an edge with a face on either side (or one periodic face on both of its sides).
Along it, at ``samples`` points spread by the edge's own parameter, each face's normal is taken
where the point projects on the face (``Surface.parameter``, then ``Face.normalAt``, which
follows the face's orientation), and the largest angle between the two sides is the seam's.
A G1 seam has an angle of rounding size; a crease (a box's edge) has its dihedral angle.
"""

import math
from dataclasses import dataclass

import FreeCAD
import Part

V = FreeCAD.Vector


@dataclass
class Seam:
    edge: int  # index in shape.Edges
    faces: tuple  # indices in shape.Faces (the same twice for a periodic face's own seam)
    angle: float  # the largest normal angle across it, in radians
    length: float


def _face_index(shape):
    return {f.hashCode(): i for i, f in enumerate(shape.Faces)}


def _normal_near(face, point, side_hint=None):
    """Face normal at the projection of ``point`` on ``face``; with ``side_hint`` (a u or v
    value and which), the projection moved to the other end of a periodic direction."""
    u, v = face.Surface.parameter(point)
    if side_hint is not None:
        axis, value = side_hint
        if axis == 0:
            u = value
        else:
            v = value
    n = face.normalAt(u, v)
    return n


def _angle(a, b):
    la, lb = a.Length, b.Length
    if la == 0 or lb == 0:
        return math.pi
    c = max(-1.0, min(1.0, a.dot(b) / (la * lb)))
    # acos loses precision near 0; the cross product's length keeps it
    s = a.cross(b).Length / (la * lb)
    return math.atan2(s, c)


def seam_angles(shape, samples=100):
    """Every seam of ``shape`` (:class:`Seam`), with its largest normal angle over ``samples``
    points (the ends left out: a seam's normals are measured inside it)."""
    index = _face_index(shape)
    out = []
    for k, edge in enumerate(shape.Edges):
        if edge.isDegenerated() if hasattr(edge, "isDegenerated") else edge.Length < 1e-12:
            continue
        faces = shape.ancestorsOfType(edge, Part.Face)
        ids = sorted({index[f.hashCode()] for f in faces if f.hashCode() in index})
        if len(ids) == 1:
            face = shape.Faces[ids[0]]
            if not edge.isSeam(face):
                continue  # a free edge (an open shell's boundary)
            out.append(Seam(k, (ids[0], ids[0]), _periodic_seam_angle(face, edge, samples), edge.Length))
            continue
        if len(ids) != 2:
            continue
        fa, fb = shape.Faces[ids[0]], shape.Faces[ids[1]]
        worst = 0.0
        a, b = edge.FirstParameter, edge.LastParameter
        for i in range(1, samples + 1):
            point = edge.valueAt(a + (b - a) * i / (samples + 1))
            worst = max(worst, _angle(_normal_near(fa, point), _normal_near(fb, point)))
        out.append(Seam(k, (ids[0], ids[1]), worst, edge.Length))
    return out


def _periodic_seam_angle(face, edge, samples):
    """The angle across a periodic face's own seam: the normal at both ends of the periodic
    direction at each point."""
    u0, u1, v0, v1 = face.ParameterRange
    surface = face.Surface
    a, b = edge.FirstParameter, edge.LastParameter
    worst = 0.0
    for i in range(1, samples + 1):
        point = edge.valueAt(a + (b - a) * i / (samples + 1))
        u, v = surface.parameter(point)
        if min(abs(u - u0), abs(u - u1)) < min(abs(v - v0), abs(v - v1)):
            n0, n1 = face.normalAt(u0, v), face.normalAt(u1, v)
        else:
            n0, n1 = face.normalAt(u, v0), face.normalAt(u, v1)
        worst = max(worst, _angle(n0, n1))
    return worst


def tube_normal_error(shape, spine, grid=40):
    """The largest angle between the normals of the non-planar faces of ``shape`` and the exact
    tube's (the unit direction from the nearest point of the ``spine`` edge, OCC's projection)
    on a grid x grid of each face's parameters plus its knot spans' middles."""
    curve = spine.Curve
    lo, hi = spine.FirstParameter, spine.LastParameter
    worst = 0.0
    for face in shape.Faces:
        if isinstance(face.Surface, Part.Plane):
            continue
        u0, u1, v0, v1 = face.ParameterRange
        us = _params(face.Surface, "u", u0, u1, grid)
        vs = _params(face.Surface, "v", v0, v1, grid)
        for u in us:
            for v in vs:
                point = face.Surface.value(u, v)
                t = min(max(curve.parameter(point), lo), hi)
                radial = point - curve.value(t)
                worst = max(worst, _angle(face.normalAt(u, v), radial))
    return worst


def _params(surface, direction, lo, hi, grid):
    values = [lo + (hi - lo) * i / (grid - 1) for i in range(grid)]
    getter = getattr(surface, "getUKnots" if direction == "u" else "getVKnots", None)
    if getter is not None:
        knots = [k for k in getter() if lo - 1e-12 <= k <= hi + 1e-12]
        values += [0.5 * (a + b) for a, b in zip(knots, knots[1:])]
    return sorted(values)
