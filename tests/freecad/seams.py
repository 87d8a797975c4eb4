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
    return [seam for seam, _ in _seams_with_points(shape, samples)]


def _uv_on(face, surface, edge, points, params):
    """(u, v) on ``face`` of each of ``points`` (the edge's own at ``params``): read on the
    edge's curve on the face (its pcurve, which shares the edge's parameter) where that lands
    on the point, else by projecting the point (``Surface.parameter``, 1000x slower)."""
    try:
        curve2d = face.curveOnSurface(edge)[0]
    except (Part.OCCError, TypeError, IndexError):
        curve2d = None
    out = []
    for point, t in zip(points, params):
        uv = None
        if curve2d is not None:
            q = curve2d.value(t)
            if (surface.value(q.x, q.y) - point).Length <= 1e-9 * max(1.0, point.Length):
                uv = (q.x, q.y)
        out.append(uv if uv is not None else surface.parameter(point))
    return out


def _seams_with_points(shape, samples):
    """[(Seam, its sample points)] of every seam of ``shape``."""
    faces = shape.Faces
    surfaces = {}
    index = {f.hashCode(): i for i, f in enumerate(faces)}
    out = []
    for k, edge in enumerate(shape.Edges):
        if edge.isDegenerated() if hasattr(edge, "isDegenerated") else edge.Length < 1e-12:
            continue
        ids = sorted({index[f.hashCode()] for f in shape.ancestorsOfType(edge, Part.Face) if f.hashCode() in index})
        if len(ids) not in (1, 2):
            continue
        if len(ids) == 1 and not edge.isSeam(faces[ids[0]]):
            continue  # a free edge (an open shell's boundary)
        a, b = edge.FirstParameter, edge.LastParameter
        params = [a + (b - a) * i / (samples + 1) for i in range(1, samples + 1)]
        points = [edge.valueAt(t) for t in params]
        for i in ids:
            if i not in surfaces:
                surfaces[i] = faces[i].Surface
        if len(ids) == 1:
            face = faces[ids[0]]
            uvs = _uv_on(face, surfaces[ids[0]], edge, points, params)
            angle = _periodic_seam_angle(face, uvs)
            out.append((Seam(k, (ids[0], ids[0]), angle, edge.Length), points))
            continue
        fa, fb = faces[ids[0]], faces[ids[1]]
        uva = _uv_on(fa, surfaces[ids[0]], edge, points, params)
        uvb = _uv_on(fb, surfaces[ids[1]], edge, points, params)
        worst = 0.0
        for (ua, va), (ub, vb) in zip(uva, uvb):
            worst = max(worst, _angle(fa.normalAt(ua, va), fb.normalAt(ub, vb)))
        out.append((Seam(k, (ids[0], ids[1]), worst, edge.Length), points))
    return out


def _periodic_seam_angle(face, uvs):
    """The angle across a periodic face's own seam: the normal at both ends of the periodic
    direction at each point."""
    u0, u1, v0, v1 = face.ParameterRange
    worst = 0.0
    for u, v in uvs:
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


# --- Creases: where the exact cone has its own, told from the input geometry alone ---------

#: The largest normal angle a seam that the exact cone does not crease may have (issue 17).
SMOOTH = 1e-6


@dataclass
class Crease:
    """A locus where the exact cone has a crease, described from the INPUT geometry (OCC's
    evaluation of the input curves, or closed forms), never from the built shape's construction.

    ``distance(point)``: how far a point is from the locus (mm). A seam lies on the crease when
    all its sample points are within ``tol`` of it. The crease must be present: seams on it
    adding up to at least ``length`` (and at least one), each with an angle above
    ``min_angle`` (a crease is well above rounding). ``tol``: twice GenCone's default Tolerance,
    since the faces, hence their edges, follow the exact cone within it."""

    name: str
    distance: object
    length: float = 0.0
    min_angle: float = 1e-4
    tol: float = 2e-3  # a built cone's faces are within its Tolerance (default 1e-3 mm) of the exact cone


def plane_crease(name, point, normal, **kw):
    """A crease in a plane (through ``point``, normal ``normal``): a cap's edge, the section
    plane at a profile's vertex or a Frenet torsion jump, the mitre plane of a trajectory
    corner."""
    n = V(*normal)
    n.normalize()
    p0 = V(*point)
    return Crease(name, lambda p: abs((p - p0).dot(n)), **kw)


def gap_of(shape, seams_found):
    """The largest distance from points of each seam's edge (12 a seam) to the surfaces of the
    faces on its sides (projected by OCC): how far the faces part along their shared edges."""
    gap = 0.0
    for seam in seams_found:
        edge = shape.Edges[seam.edge]
        for k in range(1, 101, 9):
            point = edge.valueAt(edge.FirstParameter + k * (edge.LastParameter - edge.FirstParameter) / 101)
            for i in set(seam.faces):
                surface = shape.Faces[i].Surface
                gap = max(gap, (surface.value(*surface.parameter(point)) - point).Length)
    return gap


def nearest_on_edges(edges, point):
    """(distance, arc length from the start of ``edges`` taken in order, total length) of the
    point of the chain of ``edges`` nearest ``point`` (OCC's projection on each edge's curve,
    clamped to the edge, and its ends)."""
    best, at, before = math.inf, 0.0, 0.0
    for edge in edges:
        curve, lo, hi = edge.Curve, edge.FirstParameter, edge.LastParameter
        t = curve.parameter(point)
        if curve.isPeriodic():  # a circle's projection may come a period off the edge's range
            period = curve.getPeriod() if hasattr(curve, "getPeriod") else 2 * math.pi
            t = min((t + k * period for k in (-1, 0, 1)), key=lambda x: max(lo - x, x - hi, 0.0))
        for t in (min(max(t, lo), hi), lo, hi):
            d = (curve.value(t) - point).Length
            if d < best:
                best = d
                at = before + (Part.Edge(curve, lo, t).Length if t > lo else 0.0)
        before += edge.Length
    return best, at, before


def tube_crease(name, spine_edges, radii, **kw):
    """Creases at a distance from a spine (the chain of ``spine_edges``, in order from the
    trajectory's start): the tracks of a section's vertices, which sit at their distance from
    the trajectory whatever the frame turns the section by. ``radii``: the distances (numbers),
    or functions of the fraction of the spine's length (a morph's corners, whose norm moves
    linearly)."""
    edges = list(spine_edges)

    def distance(point):
        d, s, total = nearest_on_edges(edges, point)
        return min(abs(d - (r(s / total) if callable(r) else r)) for r in radii)
    return Crease(name, distance, **kw)


def line_crease(name, a, b, radii, **kw):
    """Creases at the given distances from the infinite line through ``a`` and ``b`` (the
    vertex tracks of a polygon section along a straight stretch, whose mitred ends would spoil
    a distance to the whole path)."""
    a, b = V(*a), V(*b)
    d = b - a
    d.normalize()

    def distance(point):
        w = point - a
        off = (w - d * w.dot(d)).Length
        return min(abs(off - r) for r in radii)
    return Crease(name, distance, **kw)


def any_crease(name, parts, **kw):
    """One crease made of several loci (the nearest one counts)."""
    parts = list(parts)
    return Crease(name, lambda p: min(c.distance(p) for c in parts), **kw)


@dataclass
class Kind:
    seam: Seam
    kind: str  # "crease" or "smooth"
    crease: object  # the name of the Crease it lies on, or None


def classify(shape, creases, samples=100):
    """Each seam of ``shape`` as a :class:`Kind`: a crease when all its ``samples`` points lie on
    one of the expected ``creases`` (the first that holds it), else smooth."""
    out = []
    for seam, points in _seams_with_points(shape, samples):
        on = None
        for crease in creases:
            if all(crease.distance(p) <= crease.tol for p in points):
                on = crease
                break
        out.append(Kind(seam, "crease" if on else "smooth", on.name if on else None))
    return out


@dataclass
class SeamReport:
    kinds: list
    smooth_max: float  # the largest angle over the smooth seams (0 without any)
    smooth_count: int
    creases: dict  # name -> (seam count, total length, smallest angle, largest angle)

    def __str__(self):
        parts = ["smooth %d seams, max %.3g rad" % (self.smooth_count, self.smooth_max)]
        parts += ["%s: %d seams, %.4g mm, %.4g..%.4g rad" % ((name,) + c) for name, c in self.creases.items()]
        return "; ".join(parts)


def check_seams(shape, creases=(), samples=100, smooth=SMOOTH):
    """Assert that ``shape`` is smooth where the exact cone is and creased where it is: every
    seam off the expected ``creases`` under ``smooth`` rad (no unexpected crease), every
    expected crease present (seams on it adding up to its ``length``) with angles above its
    ``min_angle``. Returns the :class:`SeamReport` (the measured angles)."""
    creases = list(creases)
    kinds = classify(shape, creases, samples)
    smooth_seams = [k.seam for k in kinds if k.kind == "smooth"]
    report = SeamReport(kinds, max((s.angle for s in smooth_seams), default=0.0), len(smooth_seams), {})
    problems = []
    bad = sorted(smooth_seams, key=lambda s: -s.angle)
    if bad and bad[0].angle >= smooth:
        problems.append("%d seams off the expected creases are not smooth: %s" % (
            sum(1 for s in bad if s.angle >= smooth),
            ", ".join("Edge%d (faces %s, %.3g mm) %.3g rad" % (s.edge + 1, s.faces, s.length, s.angle)
                      for s in bad[:6] if s.angle >= smooth)))
    for crease in creases:
        on = [k.seam for k in kinds if k.crease == crease.name]
        length = sum(s.length for s in on)
        angles = [s.angle for s in on]
        report.creases[crease.name] = (len(on), length, min(angles, default=0.0), max(angles, default=0.0))
        if not on:
            problems.append("no seam along the expected crease %s" % crease.name)
            continue
        if length < crease.length * (1 - 1e-6):
            problems.append("the seams along %s add up to %.6g mm of the %.6g expected" % (crease.name, length, crease.length))
        if min(angles) <= crease.min_angle:
            problems.append("a seam along the crease %s is nearly smooth: %.3g rad (expected above %.3g)"
                            % (crease.name, min(angles), crease.min_angle))
    assert not problems, "; ".join(problems) + " [" + str(report) + "]"
    return report
