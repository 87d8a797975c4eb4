"""The fuzz's judge: is a built solid valid? Decided without any of GenCone's own checking code.

GenCone's validity check and its guard share their triangle grid, its broad phase and its
crossing test (GenCone.core.validity); a fuzz judged by that grid could not see a bug in it. This
judge uses GenCone only to build the shape; on the Part shape it runs, in this order:

1. OCC's BRepCheck (``isValid``), and no solid with a non-positive volume (inside out: BRepCheck
   and OCC's boolean check both accept that);
2. FreeCAD's mesh kernel on a fine triangulation of the faces (:func:`triangulate`): no two
   triangles crossing (``hasSelfIntersections``, each pair it finds tested again in double
   precision, :func:`confirmed_crossings`; a few crossings are looked for again at half the
   deflection), and the mesh's volume within what its chords explain of the solid's
   (``Shape.Volume``). OCC's boolean check does not look for a face folding through itself;
   this does;
3. OCC's boolean check (``check(True)``): faces running into other faces, edges off their
   faces. It can take minutes on a fold, so it comes last. When it gives up (OperationAborted,
   or out of memory), or only finds faces running into themselves where the faces are sound by
   the mesh and OCC's section (:func:`judge`), the verdict is "valid-by-mesh", counted apart.

The triangulation is not OCC's BRepMesh (``MeshPart.meshFromShape``): on fuzz case 2 (an offset
circle along an arc) BRepMesh leaves two thirds of the lateral face out at every deflection
tried (mesh area 204-260 mm2 of 620), and on a valid circle of 0.99 R swept along an arc of
radius R its Delaunay slivers in the tube's narrow neck cross each other at deflections of
0.01 mm and below: its meshes would both miss folds and invent them. Every face of a cone is a
parameter rectangle (B-spline or other surfaces whose edges are iso-lines) or planar. The
rectangles get a grid in their parameters, its steps as dense as the faces' bending and twist
need for the deflection (:func:`_class_steps`), with the points of every edge shared by the faces
that meet there, so the mesh is closed and the kernel, which skips triangles sharing a corner,
does not compare a face's triangles with its neighbour's on their common edge; planar faces get
the polygon of their edges' points, triangulated.
"""

import math
import os
import tempfile
import time
from dataclasses import dataclass, field

import numpy as np

import FreeCAD
import Mesh
import Part

V = FreeCAD.Vector


@dataclass(frozen=True)
class JudgeSettings:
    #: the mesh's chord deflection, in Tolerances of the cone ...
    tolerances: float = 3.0
    #: ... and at least this share of the shape's diagonal (bounds the triangle count of large shapes)
    size_share: float = 1e-4
    #: no grid step longer than this share of the diagonal: keeps triangles on flat faces short
    longest_step: float = 1.0 / 64
    #: a grid whose measured chord deviation exceeds the deflection this much is made finer
    refine_above: float = 1.25
    #: the mesh's volume may differ from the solid's by this many (measured deviation x area)
    volume_slack: float = 1.0
    #: confirmed crossing pairs that make a fold without a look on a grid of half the deflection;
    #: at most this many looks, none of more than this many triangles
    enough: int = 20
    looks: int = 3
    largest_grid: int = 1200000
    #: a triangulation needing more triangles than this is the judge's failure (memory)
    grid_limit: int = 6000000


SETTINGS = JudgeSettings()


class JudgeError(Exception):
    """The judge could not triangulate the shape: its own limit, not a verdict on the solid."""


@dataclass
class Verdict:
    outcome: str  # "valid", "invalid" or "valid-by-mesh"
    reason: str  # what decided, or a note on a valid solid ("" when there is nothing to say)
    test: str = ""  # the test that failed ("brepcheck", "inside-out", "open", "mesh", "mesh-volume", "occ"),
    # or why the mesh decided alone ("occ-gave-up", "occ-self-intersection")
    seconds: float = 0.0
    triangles: int = 0


@dataclass
class Triangulation:
    points: np.ndarray  # (n, 3)
    triangles: np.ndarray  # (m, 3) indices, outward by the faces' orientation
    deviation: float  # the largest chord deviation measured (middles of the quads' sides and diagonals)
    deflection: float  # what the grid was sized for
    mismatch: float = 0.0  # the largest gap between two faces' own points of a shared edge
    open_edges: list = field(default_factory=list)  # (edge number, uses) of edges not used twice


def deflection(shape, tolerance, settings=SETTINGS):
    return max(settings.tolerances * float(tolerance), settings.size_share * shape.BoundBox.DiagonalLength)


# -- the faces' parameter rectangles ----------------------------------------------------------

def _same(a, b, eps, period):
    """a == b within eps, modulo the period of a periodic direction (None if not periodic)."""
    gap = abs(a - b)
    if period:
        gap = min(gap % period, period - gap % period)
    return gap <= eps


def _rectangle_sides(face):
    """{"u0"/"u1"/"v0"/"v1": edge} when every edge of ``face`` is an iso-line on the border of its
    parameter range (one edge a side; a seam, where the face spans a whole period, on both
    sides), else None.

    Parameters compare modulo the period: faces cut from one periodic surface share it, and OCC
    may then give the edge between them the pcurve of the other face (u = 0 for u = period). A
    surface closed in a direction without being periodic (a segment of a periodic one, whole
    round: ``Surface.segment``) has its parameter range for period there."""
    s = face.Surface
    u0, u1, v0, v1 = face.ParameterRange
    eu, ev = 1e-9 * max(1.0, abs(u1 - u0)), 1e-9 * max(1.0, abs(v1 - v0))
    bounds = s.bounds()
    pu = s.UPeriod() if s.isUPeriodic() else bounds[1] - bounds[0] if s.isUClosed() else None
    pv = s.VPeriod() if s.isVPeriodic() else bounds[3] - bounds[2] if s.isVClosed() else None
    sides = {}
    for edge in face.Edges:
        found = face.curveOnSurface(edge)
        if not found:
            return None
        curve, a, b = found
        p, q = curve.value(a), curve.value(b)
        if abs(p.x - q.x) <= eu:
            at = [n for n, x in (("u0", u0), ("u1", u1)) if _same(p.x, x, eu, pu)]
        elif abs(p.y - q.y) <= ev:
            at = [n for n, y in (("v0", v0), ("v1", v1)) if _same(p.y, y, ev, pv)]
        else:
            return None
        if not at:
            return None
        for side in at:
            if side in sides and not sides[side].isSame(edge):
                return None
            sides[side] = edge
    return sides if len(sides) == 4 else None


def _edge_needs(edge, d, longest):
    """Steps along an edge no grid face samples (planar faces on both sides): its chords within
    ``d`` of it, none longer than ``longest``; at least three around a closed edge."""
    first, last = edge.ParameterRange
    kappa = max(edge.curvatureAt(first + (last - first) * k / 16.0) for k in range(17)) if edge.Length > 0 else 0.0
    h = min(math.sqrt(8.0 * d / kappa) if kappa > 0 else math.inf, longest)
    n = max(1, int(math.ceil(edge.Length / h)))
    return max(n, 3) if edge.isClosed() else n


_ACROSS = np.linspace(0.0, 1.0, 5)


def _probe_table(face, direction, ts):
    """For each normalised parameter t in ``ts`` along ``direction`` of a face, the largest over
    five places across it of: the speed |S_t|, the normal components |n.S_tt| (bending along)
    and |n.S_tw| (twist; w across, both normalised), and the mean width |S_w| across, in mm;
    shape (len(ts), 4). Normal components only: the tangential parts of the second derivatives
    (speed changing, a face tapering) move no point off the flat triangles."""
    s = face.Surface
    u0, u1, v0, v1 = face.ParameterRange
    ru, rv = u1 - u0, v1 - v0
    out = np.empty((len(ts), 4))
    for k, t in enumerate(ts):
        speed = second = twist = width = 0.0
        for w in _ACROSS:
            if direction == "u":
                u, v, along, across, first, bend, side = u0 + t * ru, v0 + w * rv, ru, rv, (1, 0), (2, 0), (0, 1)
            else:
                u, v, along, across, first, bend, side = u0 + w * ru, v0 + t * rv, rv, ru, (0, 1), (0, 2), (1, 0)
            st, sw = s.getDN(u, v, *first) * along, s.getDN(u, v, *side) * across
            normal = st.cross(sw)
            speed = max(speed, st.Length)
            width += sw.Length / len(_ACROSS)
            if normal.Length > 1e-12 * st.Length * sw.Length > 0:
                normal = normal * (1.0 / normal.Length)
                second = max(second, abs(normal.dot(s.getDN(u, v, *bend))) * along * along)
                twist = max(twist, abs(normal.dot(s.getDN(u, v, 1, 1))) * along * across)
        out[k] = speed, second, twist, width
    return out


def _class_probes(members):
    """Normalised parameters (in the class's sense) where a class's faces are probed: evenly,
    and on both sides of every member's knots."""
    ts = [np.linspace(0.0, 1.0, 49)]
    for (face, direction), flipped in members:
        s = face.Surface
        u0, u1, v0, v1 = face.ParameterRange
        lo, hi = (u0, u1) if direction == "u" else (v0, v1)
        knots = (s.getUKnots() if direction == "u" else s.getVKnots()) if hasattr(s, "getUKnots") else []
        inner = np.array([(k - lo) / (hi - lo) for k in knots if lo < k < hi])
        if len(inner):
            near = np.concatenate([inner - 1e-6, inner, inner + 1e-6])
            ts.append(1.0 - near if flipped else near)
    return np.unique(np.clip(np.concatenate(ts), 0.0, 1.0))


def _class_steps(members, d, longest, closed=False, scale=1.0):
    """The normalised parameters (0..1, in the class's sense) of a direction class's steps: as
    many as needed where the class's faces need most (chord deviation within a third of ``d``
    for the curvature along, a third for the quads' twist, shared with the steps across so that
    both are as long in mm; no step longer than ``longest`` mm), placed by integrating that
    local density, so dense steps stay where a face bends and do not spread over slow, flat
    parts (uniform steps did: rows 7 um apart on a flat twisted face, 0.28 mm steps along them,
    fuzz case 75). ``members``: ((face, direction), reversed in the class); ``scale``: the steps
    made this many times denser (where a grid was found further off its faces than ``d``)."""
    share = d / 3.0
    ts = _class_probes(members)
    density = np.ones(len(ts))
    for (face, direction), flipped in members:
        speed, second, twist, width = _probe_table(face, direction, 1.0 - ts if flipped else ts).T
        # the twist term h k |S_tw| / 4 split so that both steps are as long in mm; a face narrower
        # than the deflection needs no twist steps across it (towards an apex)
        rho = np.maximum.reduce([np.sqrt(second / (8.0 * share)), speed / longest,
                                 np.sqrt(twist * speed / (4.0 * share * np.maximum(width, d)))])
        density = np.maximum(density, rho)
    density *= scale
    cumulative = np.r_[0.0, np.cumsum(0.5 * (density[1:] + density[:-1]) * np.diff(ts))]
    count = max(3 if closed else 1, int(math.ceil(cumulative[-1] - 1e-9)))
    steps = np.interp(np.linspace(0.0, cumulative[-1], count + 1), cumulative, ts)
    steps[0], steps[-1] = 0.0, 1.0
    return steps


class _Classes:
    """Union-find over the directions (face, "u"/"v") and lone edges that must share their steps,
    with each direction's sense relative to its class (faces may run either way along the edges
    they share)."""

    def __init__(self):
        self.parent = {}  # key -> (parent key, reversed relative to it)

    def add(self, key):
        self.parent.setdefault(key, (key, False))

    def find(self, key):
        """(root, reversed relative to the root)."""
        flip = False
        while self.parent[key][0] != key:
            key, step = self.parent[key]
            flip ^= step
        return key, flip

    def root(self, key):
        return self.find(key)[0]

    def union(self, a, b, flipped):
        (ra, fa), (rb, fb) = self.find(a), self.find(b)
        if ra != rb:
            self.parent[rb] = (ra, fa ^ fb ^ flipped)
        elif fa ^ fb != flipped:
            raise JudgeError("the faces' parameters run both ways along one class of edges")

    def members(self):
        out = {}
        for key in self.parent:
            out.setdefault(self.root(key), []).append(key)
        return out


def _side_point(face, side, t):
    u0, u1, v0, v1 = face.ParameterRange
    u = {"u0": u0, "u1": u1}.get(side, u0 + t * (u1 - u0))
    v = {"v0": v0, "v1": v1}.get(side, v0 + t * (v1 - v0))
    return face.Surface.value(u, v)


def _runs_against(face_a, side_a, face_b, side_b):
    """Whether two faces' sides along a common edge run opposite ways in their parameters."""
    same = (_side_point(face_a, side_a, 0.3) - _side_point(face_b, side_b, 0.3)).Length
    other = (_side_point(face_a, side_a, 0.3) - _side_point(face_b, side_b, 0.7)).Length
    return other < same


class _Registry:
    """Shared points: every vertex and edge of the shape gets its mesh points once."""

    def __init__(self):
        self.points = []
        self.size = 0
        self.vertices = {}  # hash -> [(vertex, index)]
        self.edges = {}  # hash -> [(edge, indices, points)]
        self.uses = {}  # hash -> [(edge, uses)]
        self.mismatch = 0.0

    def add(self, pts):
        pts = np.asarray(pts, dtype=float).reshape(-1, 3)
        first = self.size
        self.points.append(pts)
        self.size += len(pts)
        return np.arange(first, first + len(pts))

    @staticmethod
    def _lookup(table, shape):
        for item in table.get(shape.hashCode(), []):
            if item[0].isSame(shape):
                return item
        return None

    def vertex(self, vertex, point):
        item = self._lookup(self.vertices, vertex)
        if item is None:
            item = (vertex, int(self.add(point)[0]))
            self.vertices.setdefault(vertex.hashCode(), []).append(item)
        return item[1]

    def use(self, edge):
        for item in self.uses.setdefault(edge.hashCode(), []):
            if item[0].isSame(edge):
                item[1] += 1
                return
        self.uses[edge.hashCode()].append([edge, 1])

    def edge(self, edge, pts, known_only=False):
        """The indices of ``edge``'s points. ``pts`` are a face's own points along it, in their
        order: the first face to ask gives the edge its points, the others' are compared with
        them (``mismatch``); with ``known_only`` an edge that has points keeps them unchecked
        (a planar face's own sampling of an edge a grid face has sampled)."""
        if not edge.Degenerated:
            self.use(edge)
        item = self._lookup(self.edges, edge)
        if item is not None:
            _, idx, known = item
            if known_only:
                return idx
            forward = np.abs(pts - known).max()
            backward = np.abs(pts - known[::-1]).max()
            if backward < forward:
                idx, forward = idx[::-1], backward
            self.mismatch = max(self.mismatch, float(forward))
            return idx
        if edge.Degenerated:
            idx = np.full(len(pts), self.vertex(edge.Vertexes[0], pts[0]))
        else:
            ends = []
            for p in (pts[0], pts[-1]):
                vertex = min(edge.Vertexes, key=lambda vx: (vx.Point - V(*p)).Length)
                ends.append(self.vertex(vertex, p))
            idx = np.r_[ends[0], self.add(pts[1:-1]), ends[1]] if len(pts) > 2 else np.array(ends)
        self.edges.setdefault(edge.hashCode(), []).append((edge, idx, np.array(pts)))
        return idx


def _grid_face(face, sides, tu, tv, registry):
    """Triangles of a parameter-rectangle face on the grid of normalised parameters tu x tv;
    returns (triangles, deviations): the largest distances between the surface and the grid's
    chords at the middles of the quads' sides along u, along v and of their diagonals (for a
    quadratic patch, where the linear triangles are furthest off)."""
    s = face.Surface
    u0, u1, v0, v1 = face.ParameterRange
    us, vs = u0 + (u1 - u0) * np.asarray(tu), v0 + (v1 - v0) * np.asarray(tv)
    nu, nv = len(us) - 1, len(vs) - 1
    value = s.value

    def grid(uu, vv):
        return np.array([[tuple(value(u, v)) for v in vv] for u in uu]).reshape(len(uu), len(vv), 3)

    pts = grid(us, vs)
    idx = np.full((nu + 1, nv + 1), -1, dtype=np.int64)
    if nu > 1 and nv > 1:
        idx[1:-1, 1:-1] = registry.add(pts[1:-1, 1:-1]).reshape(nu - 1, nv - 1)
    for side in ("v0", "v1", "u0", "u1"):
        at = {"u0": (0, slice(None)), "u1": (-1, slice(None)), "v0": (slice(None), 0), "v1": (slice(None), -1)}[side]
        idx[at] = registry.edge(sides[side], pts[at])
    um, vm = 0.5 * (us[:-1] + us[1:]), 0.5 * (vs[:-1] + vs[1:])
    deviation = (float(np.linalg.norm(grid(um, vs) - 0.5 * (pts[:-1] + pts[1:]), axis=-1).max()),
                 float(np.linalg.norm(grid(us, vm) - 0.5 * (pts[:, :-1] + pts[:, 1:]), axis=-1).max()),
                 float(np.linalg.norm(grid(um, vm) - 0.5 * (pts[:-1, :-1] + pts[1:, 1:]), axis=-1).max()))
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
    tris = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    if face.Orientation == "Reversed":
        tris = tris[:, ::-1]
    return tris, deviation


def _planar_face(face, counts, registry, d):
    """Triangles of a planar face: the polygon of its edges' shared points, triangulated by OCC."""
    if len(face.Wires) != 1:
        raise JudgeError("a planar face with %d wires (holes are not supported)" % len(face.Wires))
    runs = []
    for edge in face.OuterWire.OrderedEdges:
        pts = np.array([tuple(p) for p in edge.discretize(Number=counts(edge) + 1)])
        runs.append(list(registry.edge(edge, pts, known_only=True)))
    chain = runs[0]
    if len(runs) > 1 and chain[0] in (runs[1][0], runs[1][-1]):
        chain = chain[::-1]
    for run in runs[1:]:
        if run[0] == chain[-1]:
            chain = chain + run[1:]
        elif run[-1] == chain[-1]:
            chain = chain + run[::-1][1:]
        else:
            raise JudgeError("the edges of a planar face do not chain")
    if chain[0] != chain[-1]:
        raise JudgeError("the edges of a planar face do not close")
    chain = chain[:-1]
    points = np.concatenate(registry.points)
    polygon = [V(*points[i]) for i in chain]
    flat = Part.Face(Part.makePolygon(polygon + polygon[:1]))
    nodes, tris = flat.tessellate(1e3 * d)
    where = {tuple(points[i]): i for i in chain}
    extra = [n for n in nodes if (n.x, n.y, n.z) not in where]
    extra_idx = iter(registry.add([tuple(n) for n in extra])) if extra else iter(())
    index = [where.get((n.x, n.y, n.z)) for n in nodes]
    index = [i if i is not None else next(extra_idx) for i in index]
    tris = np.array([[index[i] for i in t] for t in tris], dtype=np.int64)
    points = np.concatenate(registry.points)
    normal = np.array(tuple(face.normalAt(*face.Surface.parameter(face.Vertexes[0].Point))))
    own = np.cross(points[tris[:, 1]] - points[tris[:, 0]], points[tris[:, 2]] - points[tris[:, 0]]) @ normal
    return np.where((own < 0)[:, None], tris[:, ::-1], tris)


def triangulate(shape, d, settings=SETTINGS):
    """A closed triangulation of ``shape``'s faces with chord deflection about ``d``
    (:class:`Triangulation`); raises :class:`JudgeError` on faces it cannot grid."""
    longest = settings.longest_step * shape.BoundBox.DiagonalLength
    faces = shape.Faces
    rectangles, planes = {}, []
    for i, face in enumerate(faces):
        sides = _rectangle_sides(face)
        if sides is not None:
            rectangles[i] = sides
        elif face.Surface.__class__.__name__ == "Plane":
            planes.append(i)
        else:
            raise JudgeError("face %d (%s) is neither a parameter rectangle nor planar"
                             % (i + 1, face.Surface.__class__.__name__))
    classes = _Classes()
    along = {}  # edge hash -> [(edge, class key, face, side)]
    closed = set()
    for i, sides in rectangles.items():
        classes.add((i, "u"))
        classes.add((i, "v"))
        for side, edge in sides.items():
            key = (i, "v") if side[0] == "u" else (i, "u")
            if edge.isClosed() and not edge.Degenerated:
                closed.add(key)
            for other, k, face, other_side in along.get(edge.hashCode(), []):
                if other.isSame(edge):
                    if face is not None and not edge.Degenerated:
                        classes.union(k, key, _runs_against(face, other_side, faces[i], side))
                    break
            else:
                along.setdefault(edge.hashCode(), []).append((edge, key, faces[i], side))
    lone = []
    for i in planes:
        for edge in faces[i].Edges:
            if not any(other.isSame(edge) for other, *_ in along.get(edge.hashCode(), [])):
                key = ("edge", len(classes.parent))
                classes.add(key)
                lone.append((key, edge))
                along.setdefault(edge.hashCode(), []).append((edge, key, None, None))
    groups = classes.members()
    closed = {classes.root(k) for k in closed}
    scale = {root: 1.0 for root in groups}  # per class: steps this many times denser (deviation found too large)

    for _ in range(4):
        steps = {}
        for key, edge in lone:
            steps[key] = np.linspace(0.0, 1.0, _edge_needs(edge, d / scale[key] ** 2, longest / scale[key]) + 1)
        for root, keys in groups.items():
            if root[0] != "edge":
                members = [((faces[k[0]], k[1]), classes.find(k)[1]) for k in keys]
                steps[root] = _class_steps(members, d, longest, closed=root in closed, scale=scale[root])

        def params(key):
            root, flipped = classes.find(key)
            return 1.0 - steps[root][::-1] if flipped else steps[root]

        def count(edge):
            for other, key, *_ in along[edge.hashCode()]:
                if other.isSame(edge):
                    return len(steps[classes.root(key)]) - 1
            raise JudgeError("an edge of a planar face was not counted")

        planned = sum(2 * (len(params((i, "u"))) - 1) * (len(params((i, "v"))) - 1) for i in rectangles)
        if planned > settings.grid_limit:
            raise JudgeError("the grid would need %d triangles (deflection %.3g mm)" % (planned, d))
        registry = _Registry()
        parts, deviation, finer = [], 0.0, {}
        for i, sides in rectangles.items():
            tris, devs = _grid_face(faces[i], sides, params((i, "u")), params((i, "v")), registry)
            parts.append(tris)
            deviation = max(deviation, max(devs))
            for direction, dev in (("u", max(devs[0], devs[2])), ("v", max(devs[1], devs[2]))):
                if dev > settings.refine_above * d:
                    root = classes.root((i, direction))
                    finer[root] = max(finer.get(root, 1.0), math.sqrt(dev / d) * 1.1)
        for i in planes:
            parts.append(_planar_face(faces[i], count, registry, d))
        if not finer:
            break
        for root, factor in finer.items():
            scale[root] *= factor
    else:
        raise JudgeError("the grid's chord deviation stays at %.3g mm, above the deflection %.3g mm" % (deviation, d))
    tris = np.concatenate(parts)
    keep = (tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2]) & (tris[:, 0] != tris[:, 2])
    open_edges = [(n, uses) for n, (_, uses) in enumerate(x for items in registry.uses.values() for x in items)
                  if uses != 2]
    return Triangulation(np.concatenate(registry.points), tris[keep], deviation, d, registry.mismatch,
                         open_edges)


def kernel_mesh(tri):
    """FreeCAD's mesh of a :class:`Triangulation`, moved to its centre (the kernel keeps
    floats), handed over as a binary STL (a third of the time of a list of vectors; the
    reader joins the shared points again, which must give back every point)."""
    centre = 0.5 * (tri.points.min(axis=0) + tri.points.max(axis=0))
    facets = np.zeros(len(tri.triangles), dtype=[("normal", "<f4", 3), ("corners", "<f4", (3, 3)), ("extra", "<u2")])
    facets["corners"] = (tri.points - centre).astype(np.float32)[tri.triangles]
    handle, path = tempfile.mkstemp(suffix=".stl")
    try:
        with os.fdopen(handle, "wb") as out:
            out.write(b"GenCone fuzz judge".ljust(80, b" "))
            out.write(np.uint32(len(facets)).tobytes())
            out.write(facets.tobytes())
        mesh = Mesh.Mesh(path)
    finally:
        os.unlink(path)
    used = len(np.unique(tri.triangles))
    if mesh.CountFacets != len(tri.triangles) or mesh.CountPoints != used:
        raise JudgeError("the mesh kernel read %d triangles and %d points of %d and %d (points closer than a float's "
                         "precision)" % (mesh.CountFacets, mesh.CountPoints, len(tri.triangles), used))
    return mesh


def signed_volume(tri):
    p = tri.points - tri.points.mean(axis=0)
    a, b, c = p[tri.triangles[:, 0]], p[tri.triangles[:, 1]], p[tri.triangles[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


# -- the verdict ------------------------------------------------------------------------------

def _occ_problems(shape):
    """OCC's boolean check's complaints (empty when it passes); ["gave up"] when it aborts or runs
    out of memory (the fuzz caps a worker's address space)."""
    try:
        shape.check(True)
    except MemoryError:
        return ["gave up"]
    except Exception as err:  # noqa: BLE001 - Part raises ValueError/RuntimeError with OCC's list
        lines = [ln.strip() for ln in str(err).splitlines() if ln.strip()]
        found = sorted(set(lines[1:] or lines))
        if all(ln.endswith("BOPAlgo OperationAborted") or "bad_alloc" in ln for ln in found):
            return ["gave up"]
        return found
    return []


def _orient(a, b, c, p):
    return np.einsum("...i,...i->...", np.cross(b - a, c - a), p - a)


def _crossing_pairs(points, tris, first, second):
    """Which pairs (first[k], second[k]) of triangles cross properly, in double precision: an edge
    of one passes through the inside of the other (both its ends strictly on either side of the
    other's plane, the line strictly inside its three edges); touching and coplanar pairs do not."""
    out = np.zeros(len(first), dtype=bool)
    for one, other in ((first, second), (second, first)):
        a, b, c = (points[tris[other][:, k]] for k in range(3))
        size = np.maximum.reduce([np.linalg.norm(b - a, axis=1), np.linalg.norm(c - b, axis=1),
                                  np.linalg.norm(a - c, axis=1)])
        eps = 1e-9 * size ** 3
        for k in range(3):
            p, q = points[tris[one][:, k]], points[tris[one][:, (k + 1) % 3]]
            sp, sq = _orient(a, b, c, p), _orient(a, b, c, q)
            through = ((sp > eps) & (sq < -eps)) | ((sp < -eps) & (sq > eps))
            s1, s2, s3 = _orient(p, q, a, b), _orient(p, q, b, c), _orient(p, q, c, a)
            inside = ((s1 > eps) & (s2 > eps) & (s3 > eps)) | ((s1 < -eps) & (s2 < -eps) & (s3 < -eps))
            out |= through & inside
    return out


def confirmed_crossings(mesh, tri, enough=20, block=256):
    """How many of the triangle pairs FreeCAD's kernel finds crossing cross in double precision
    (:func:`_crossing_pairs`) and are not neighbours once removed (a corner of one joined to a
    corner of the other by a side of the mesh), counting up to ``enough``.

    Neighbours once removed stand for pieces of surface a triangle or two apart, below what the
    mesh resolves; where two faces meet nearly flat on an edge, their flat triangles a chord
    deviation off each face cross the other face's next-but-one triangles (fuzz case 2559: a star
    along an arc, 29 such pairs at 3.9 um, the faces 2.2 um apart a third of a step from their
    common edge; OCC finds them meeting only on it). FreeCAD's kernel itself skips only pairs
    sharing a corner.

    The kernel tests in floats and takes nearly coplanar slivers microns apart for crossing
    (fuzz case 75: rows 7 um apart on a flat twisted face, each in the plane of the other to
    0.9 um, 0.23 mm apart along it). Its pairs come from ``getSelfIntersections`` (facet numbers:
    the STL keeps the triangles' order). That returns None for every pair when the kernel could
    not intersect one of them again; then the triangles it finds in some crossing are taken from
    what ``fixSelfIntersections`` removes (four times slower on large folds), and their pairs
    among themselves tested, in random blocks, until ``enough`` are confirmed."""
    centre = 0.5 * (tri.points.min(axis=0) + tri.points.max(axis=0))
    points = tri.points - centre
    tris = tri.triangles
    n = len(points)
    sides = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    mesh_edges = np.unique(sides[:, 0] * n + sides[:, 1])

    def crossing(i, j):
        a, b = tris[i][:, :, None], tris[j][:, None, :]
        near = (a == b).any(axis=(1, 2)) | np.isin(np.minimum(a, b) * n + np.maximum(a, b), mesh_edges).any(axis=(1, 2))
        i, j = i[~near], j[~near]
        return int(_crossing_pairs(points, tris, i, j).sum()) if len(i) else 0

    listed = mesh.getSelfIntersections()
    if listed and all(item is not None for item in listed):
        i, j = np.array([item[:2] for item in listed], dtype=np.int64).reshape(-1, 2).T
        return min(enough, crossing(i, j))

    kept = mesh.copy()
    kept.fixSelfIntersections()

    def keys(corners):
        """One byte string per triangle from its corners as the kernel stores them (floats),
        whatever their order."""
        corners = np.ascontiguousarray(np.asarray(corners, dtype=np.float32).reshape(-1, 3, 3))
        each = np.sort(corners.view(np.dtype((np.void, 12))).reshape(-1, 3), axis=1)
        return np.ascontiguousarray(each).view(np.dtype((np.void, 36))).ravel()

    def facets(m):
        return np.asarray(m.Topology[0])[np.asarray(m.Topology[1])] if m.CountFacets else np.zeros((0, 3, 3))

    removed = np.setdiff1d(keys(facets(mesh)), keys(facets(kept)))
    gone = np.flatnonzero(np.isin(keys(points[tris]), removed))
    lo, hi = points[tris[gone]].min(axis=1), points[tris[gone]].max(axis=1)
    found = 0
    order = np.random.default_rng(0).permutation(len(gone))
    for start in range(0, len(order), block):
        rows = order[start:start + block]
        overlap = np.all((lo[rows, None, :] <= hi[None, :, :]) & (lo[None, :, :] <= hi[rows, None, :]), axis=2)
        i, j = np.nonzero(overlap)
        i, j = gone[rows[i]], gone[j]
        keep = i < j
        found += crossing(i[keep], j[keep])
        if found >= enough:
            return enough
    return found


def _mesh_crossings(shape, d, closed, settings):
    """(triangulation, kernel mesh, confirmed crossings up to settings.enough, whether the kernel
    found any) at deflection d."""
    tri = triangulate(shape, d, settings)
    if closed and tri.open_edges:
        return tri, None, None, None
    if tri.mismatch > 0.1 * d:
        raise JudgeError("faces meeting on an edge give points %.3g mm apart there" % tri.mismatch)
    mesh = kernel_mesh(tri)
    if closed and (not mesh.isSolid() or mesh.hasNonManifolds() or mesh.countNonUniformOrientedFacets()):
        raise JudgeError("the judge's mesh of a closed shell is not a closed, consistently oriented surface")
    kernel_found = mesh.hasSelfIntersections()
    crossings = confirmed_crossings(mesh, tri, settings.enough) if kernel_found else 0
    return tri, mesh, crossings, kernel_found


def mesh_verdict(shape, tolerance=1e-3, settings=SETTINGS, finer=1.0):
    """(test that failed or None, reason or note, triangulation) of tests 1 and 2 (BRepCheck,
    volume sign, the mesh), the mesh's deflection made ``finer`` times smaller.

    A few confirmed crossings are looked for again on grids of half the deflection: flat
    triangles of curved faces that pass closer than the deflection can cross where the faces do
    not, fewer at a finer grid (fuzz case 38, whose turns come within 2 um: 7 pairs at 7.4 um,
    none at 3.7 um); a fold stays."""
    if shape.isNull() or not shape.isValid():
        return "brepcheck", "OCC's shape check (BRepCheck) fails", None
    for solid in shape.Solids:
        if solid.Volume <= 0:
            return "inside-out", "a solid is inside out (its volume is %.6g mm3)" % solid.Volume, None
    closed = bool(shape.Solids)
    d = deflection(shape, tolerance, settings) / finer
    tri, mesh, crossings, kernel_found = _mesh_crossings(shape, d, closed, settings)
    if mesh is None:
        return "open", ("the faces do not close up: %d edges bound other than two faces (%s)"
                        % (len(tri.open_edges), ", ".join("%d uses" % u for _, u in tri.open_edges[:3]))), tri
    note = ""
    looks = ["%d at %.3g mm" % (crossings, d)]
    while 0 < crossings < settings.enough and len(looks) < settings.looks \
            and 2 * len(tri.triangles) <= settings.largest_grid:
        d /= 2.0
        tri, mesh, crossings, kernel_found = _mesh_crossings(shape, d, closed, settings)
        looks.append("%d at %.3g mm" % (crossings, d))
    if len(looks) > 1:
        note = "crossing triangle pairs confirmed: " + ", ".join(looks)
    elif crossings == 0 and kernel_found:
        note = ("FreeCAD's kernel reports crossings the double-precision test does not confirm (touching, "
                "coplanar, or neighbours once removed)")
    if crossings:
        return "mesh", ("the faces cross: %s%d triangle pairs confirmed in double precision, of %d triangles at "
                        "deflection %.3g mm%s" % ("at least " if crossings >= settings.enough else "", crossings,
                                                  len(tri.triangles), d, "; " + note if note else "")), tri
    if closed:
        volume, exact = signed_volume(tri), shape.Volume
        bound = settings.volume_slack * max(tri.deviation, 1e-3 * tri.deflection) * shape.Area
        if abs(volume - exact) > bound:
            return "mesh-volume", ("the mesh's volume %.6g mm3 differs from the solid's %.6g by more than its "
                                   "chords explain (%.3g)" % (volume, exact, bound)), tri
    return None, note, tri


def _meet_only_on_what_they_share(a, b, tol=1e-6, samples=9):
    """Whether faces a and b intersect only on the edges and vertices they share: OCC's section
    of the two (another of its algorithms than the boolean check) lies within ``tol`` of them,
    at its vertices and at ``samples`` points of each of its edges."""
    shared = [e for e in a.Edges if any(e.isSame(o) for o in b.Edges)]
    shared += [v for v in a.Vertexes if any(v.isSame(o) for o in b.Vertexes)]
    if not shared:
        return False
    where = Part.Compound(shared)
    section = a.section(b)
    points = [v.Point for v in section.Vertexes]
    for edge in section.Edges:
        t0, t1 = edge.FirstParameter, edge.LastParameter
        points += [edge.valueAt(t0 + (t1 - t0) * k / (samples - 1)) for k in range(samples)]
    return all(where.distToShape(Part.Vertex(p))[0] <= tol for p in points)


def _occ_self_intersections(shape):
    """(faces that fail OCC's boolean check alone, pairs of the others that fail it together),
    or None when some failing pair meets elsewhere than on the edges and vertices it shares.

    The other faces are first checked together, once: when they pass, no pair of them fails and
    the pairs are not checked one by one (fuzz case 73: 4.6 s instead of 200 pairs in 23 s)."""
    faces = shape.Faces
    alone = [i for i, face in enumerate(faces) if _occ_problems(face)]
    pairs = []
    others = [face for i, face in enumerate(faces) if i not in alone]
    if len(others) < 2 or not _occ_problems(Part.Compound(others)):
        return alone, pairs
    for i in range(len(faces)):
        box = faces[i].BoundBox
        box.enlarge(1e-6)
        for j in range(i + 1, len(faces)):
            if i in alone or j in alone or not box.intersect(faces[j].BoundBox):
                continue
            if _occ_problems(Part.Compound([faces[i], faces[j]])):
                if not _meet_only_on_what_they_share(faces[i], faces[j]):
                    return None
                pairs.append((i, j))
    return alone, pairs


def judge(shape, tolerance=1e-3, settings=SETTINGS):
    """The :class:`Verdict` on a built shape: tests 1-3 of the module docstring in that order.

    When OCC's boolean check's only complaints are faces running into themselves ("SelfIntersect"),
    and each is a face that fails the check alone, or a pair of faces whose section (OCC's
    other intersection algorithm) lies on the edges they share, the mesh is asked again at half
    the deflection, and if it finds no crossing the verdict is "valid-by-mesh". OCC reports both
    on sound faces: a ruled face of a star closing to an apex (fuzz case 73: the quarter of the
    face at the apex fails alone, the other quarters pass; the mesh finds no crossing down to a
    sixteenth of the deflection, 0.3 um), two faces of a star along a polyline meeting on their
    common edge (case 217: their section is that edge to 5e-16 mm). A failing pair that meets
    elsewhere is OCC's word against the mesh's: invalid."""
    t0 = time.time()
    failed, reason, tri = mesh_verdict(shape, tolerance, settings)
    count = 0 if tri is None else len(tri.triangles)

    def verdict(outcome, why, test):
        return Verdict(outcome, why, test, time.time() - t0, count)

    if failed is not None:
        return verdict("invalid", reason, failed)
    found = _occ_problems(shape)
    if not found:
        return verdict("valid", reason, "")
    if found == ["gave up"]:
        return verdict("valid-by-mesh", "OCC's boolean check gave up (OperationAborted or out of memory); the mesh "
                       "finds no crossing", "occ-gave-up")
    if all(line == "Error in Face: BOPAlgo SelfIntersect" for line in found):
        explained = _occ_self_intersections(shape)
        if explained is not None and any(explained):
            failed, again, _ = mesh_verdict(shape, tolerance, settings, finer=2.0)
            if failed is not None:
                return verdict("invalid", again, failed)
            alone, pairs = explained
            what = (["face%s %s running into %s" % ("s" if len(alone) > 1 else "", ", ".join(str(i + 1) for i in alone),
                                                    "themselves" if len(alone) > 1 else "itself")] if alone else []) + \
                   (["faces %s running into each other, their sections on the edges they share"
                     % ", ".join("%d and %d" % (i + 1, j + 1) for i, j in pairs)] if pairs else [])
            return verdict("valid-by-mesh", "OCC's boolean check finds %s; the mesh at the deflection and at half of "
                           "it finds no crossing" % " and ".join(what), "occ-self-intersection")
    return verdict("invalid", "OCC's boolean check fails (%s)" % "; ".join(found[:4]), "occ")
