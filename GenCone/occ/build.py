"""Core surfaces to Part: B-spline faces cut to OCC's own integration, planar caps, shells, solids.

The shape is made to pass OCC's checks and to give exact mass properties by construction: every
rule below is decided from GenCone's own geometry before OCC sees the shape, and says why.

* **Parametrisation** (:func:`patch_surface`): a core patch runs u along the cone (p) and v along
  the section; its Part surface is the transpose, u along the section and v along the cone,
  because OCC's mass properties take their number of Gauss points from the v direction (next rule).
* **Face size** (:func:`face_ranges`): OCC integrates a face's volume, area and centre of mass
  (BRepGProp_Gauss, the non-adaptive rule behind ``Shape.Volume``) with ONE Gauss rule per
  direction over the whole face, of N = min(61, max(8, 2 (d_v + 1) n_v)) points in both
  directions (BRepGProp_Face::VIntegrationOrder; n_v the surface's v knot spans, d_v its v
  degree; the u order is not used for volumes). A piecewise polynomial needs about
  :data:`POINTS_PER_SPAN` of those points per knot span, so every face holds at most
  N / POINTS_PER_SPAN spans in either direction, and a surface whose N is too small for its
  spans across gets knots inserted along v (exact: nothing moves).
* **Joins**: faces are cut at every multiple knot along the cone (a C1 join of one surface:
  the Gauss rule converges slowly across it).
* **Shared edges**: the faces of one patch are cut from the same surface (``toShape`` with
  parameter ranges, never separate fits): neighbouring faces then lie on one geometry and OCC's
  boolean check does not intersect them near their common edge. A patch closed round the section
  gives faces that share their edges without sewing (:func:`_tube_shape`); a long one is cut into
  segments of its surface first (:data:`CHUNK_FACES`: exact copies of its parts).
* **Apex** (:func:`refine_apex`): a face whose last span ends in a point gets one more knot in
  that span.
"""

import math

import numpy as np

import FreeCAD
import Part

from ..core.cone import net_volume
from ..core.errors import ValidityError
from ..core.linalg import cross

#: Gauss points OCC uses at most in one direction of a face (math::GaussPointsMax()).
GAUSS_POINTS_MAX = 61
#: Gauss points per knot span a face must get for OCC's volume to hold far below 1e-6. Measured
#: on a 2x6 rectangle swept (RotationMinimizing) around a closed 3D B-spline, quintic along the
#: cone, one 61-point rule over a face of n spans: n = 15 (4 points a span) 1.5e-11 relative,
#: 20 (3 points) 1.8e-10, 30 (2) 9.8e-8, 61 (1) 9.0e-7, and with the first samples as sparse as
#: the Tolerance allows 3.9e-10, 1.7e-10, 1.3e-7, 4.3e-6 (tests/freecad/test_fc_mass.py). 3
#: rather than 4 halves the faces of bench_tube's B-spline tube (16 -> 9), and with them what
#: the build's OCC part and BRepCheck cost (the figures are in the README); the volume there
#: does not move (1.5e-8 against Pappus either way: the sampling's own error).
POINTS_PER_SPAN = 3
#: the same across a direction only C2 at its knots (a cubic's simple knots: sections drawn as
#: cubic splines): one rule over C2 joins converges slower. A cubic periodic B-spline section of
#: 24 spans along a quarter circle, Shape.Volume against Pappus: 3.1e-5 at 4 points a span (6
#: spans a face), 2.0e-6 at 12, 8.8e-7 at 16, 2.5e-9 at 30 (2 spans a face); the cube node of
#: six such shapes 7.6e-6 at 4, 6e-11 at 30 (tests/freecad/test_fc_mass.py, test_fc_branched.py)
POINTS_PER_C2_SPAN = 30
#: Sewing tolerance and the tolerance every edge of the shell is limited to (mm): OCC's own
#: sewing default, far below any Tolerance GenCone is given.
SEW_TOLERANCE = 1e-6


def knots_and_mults(flat):
    """Distinct knots and their multiplicities from a flat knot vector."""
    knots, mults = [], []
    for k in np.asarray(flat, dtype=float).tolist():  # Python floats: numpy scalars cost 10x here
        if knots and abs(k - knots[-1]) <= 1e-14 * max(1.0, abs(k)):
            mults[-1] += 1
        else:
            knots.append(float(k))
            mults.append(1)
    return knots, mults


def _direction(flat, degree, periodic, count):
    """Knots and multiplicities of one direction, and the number of poles OCC takes."""
    if periodic:
        n = count - degree
        window = np.asarray(flat[degree : n + degree + 1], dtype=float)
        if np.all(np.diff(window) > 0):  # simple knots (circles, rings): the common case, fast
            return window.tolist(), [1] * (n + 1), n
        # a knot of higher multiplicity (a closed spline of FreeCAD's has a double knot where it
        # closes): each distinct knot of the period with its multiplicity in the whole vector,
        # the two ends alike (OCC's periodic form)
        knots, _ = knots_and_mults(window)
        whole = np.asarray(flat, dtype=float)
        mults = [int(np.sum(np.abs(whole - k) <= 1e-14 * max(1.0, abs(k)))) for k in knots]
        return knots, mults, n
    knots, mults = knots_and_mults(flat)
    return knots, mults, count


def patch_surface(patch):
    """The :class:`Part.BSplineSurface` of a core :class:`SurfacePatch`, transposed: u along the
    section (the patch's v), v along the cone (the patch's u); see the module's rules."""
    pknots, pmults, n_p = _direction(patch.u_knots, patch.u_degree, patch.u_periodic, patch.poles.shape[0])
    sknots, smults, n_s = _direction(patch.v_knots, patch.v_degree, patch.v_periodic, patch.poles.shape[1])
    # nested lists of float triples: Part converts them itself, ~10x faster than making Vectors
    grid = np.ascontiguousarray(np.swapaxes(patch.poles[:n_p, :n_s], 0, 1), dtype=float).tolist()
    surface = Part.BSplineSurface()
    surface.buildFromPolesMultsKnots(
        grid, smults, pmults, sknots, pknots, patch.v_periodic, patch.u_periodic, patch.v_degree, patch.u_degree
    )
    return surface


def gauss_points(surface):
    """The Gauss points OCC's mass properties use in each direction of a face of ``surface``
    (BRepGProp_Face::VIntegrationOrder, capped at math::GaussPointsMax())."""
    spans = surface.NbVKnots - 1
    return min(GAUSS_POINTS_MAX, max(8, 2 * max(4, (surface.VDegree + 1) * spans)))


def _cuts(knots, mults, max_spans, at_joins):
    """Where one direction is cut into faces: at every interior knot of multiplicity
    ``at_joins`` or more (None: none), then into runs of at most ``max_spans`` knot spans of
    about equal size."""
    joins = [0] + ([i for i in range(1, len(knots) - 1) if mults[i] >= at_joins] if at_joins else []) + \
        [len(knots) - 1]
    cuts = [knots[0]]
    for lo, hi in zip(joins[:-1], joins[1:]):
        count = -(-(hi - lo) // max_spans)
        cuts += [knots[lo + round(i * (hi - lo) / count)] for i in range(1, count + 1)]
    return cuts


def _raise_gauss_points(surface, spans_across, per_span=POINTS_PER_SPAN):
    """Insert knots along v (exact: nothing moves, and simple knots of a cubic or higher degree
    keep the surface C2) until OCC's rule has ``per_span`` points for each of the
    ``spans_across`` u spans of a face, or its maximum."""
    need = min(GAUSS_POINTS_MAX, per_span * spans_across)
    if gauss_points(surface) >= need:
        return
    if surface.VDegree < 3:  # a ruled cap: simple knots of degree 1 would be C0, which OCC's boolean check rejects
        surface.increaseDegree(surface.UDegree, 3)
        if gauss_points(surface) >= need:
            return
    spans = surface.NbVKnots - 1
    target = math.ceil(need / (2 * (surface.VDegree + 1)))
    per = math.ceil(target / spans)  # pieces each span is cut into
    v0, v1 = surface.bounds()[2:]
    knots = _in_domain(surface.getVKnots(), surface.getVMultiplicities(), v0, v1)[0]
    for a, b in zip(knots[:-1], knots[1:]):
        for k in range(1, per):
            surface.insertVKnot(a + (b - a) * k / per, 1, 0.0)


def _in_domain(knots, mults, lo, hi):
    """The knots (and multiplicities) inside the domain [lo, hi], with its ends: a closed section
    interpolated unclamped has knots outside it."""
    tol = 1e-12 * max(1.0, abs(lo), abs(hi))
    inner = [(k, m) for k, m in zip(knots, mults) if lo + tol < k < hi - tol]
    return [lo] + [k for k, _ in inner] + [hi], [1] + [m for _, m in inner] + [1]


#: Longest a closed (section-periodic) face of a curved cone may be, in girths (its length along
#: the cone over its perimeter, both from its control net). OCC's mesher (BRepMesh: FreeCAD's 3D
#: view, STL export, the Mesh workbench) leaves the middle of a longer one untriangulated: a
#: circle r 0.5 along a 30 mm arc as one face (9.8 girths) lost 20-38 % of its area at
#: deflections 0.1-0.005 mm, 6.5 girths 3 %, 4.9 girths and less 0.8 % (the deflection's own
#: deficit); a straight tube meshes at any length (tests/freecad/test_fc_mesh.py). That is OCC
#: 7.6's mesher (FreeCAD 0.20, 0.21); 7.8's (FreeCAD 1.0) meshes the long face whole too.
MESH_GIRTHS = 4.0
#: at most this many faces along one patch for the mesher's sake (a 10 m path of a 1.5 mm tube
#: needs 270)
MESH_PIECES_MAX = 1000


def mesh_pieces(patch):
    """How many faces along the cone a patch must be cut into for OCC's mesher (MESH_GIRTHS):
    1 unless the patch is closed around the section and its cone is curved."""
    if not patch.v_periodic:
        return 1
    ring = patch.poles[:, :patch.poles.shape[1] - patch.v_degree]  # (nu, n, 3): each row once round
    centres = ring.mean(axis=1)
    length = float(np.sum(np.linalg.norm(np.diff(centres, axis=0), axis=1)))
    chord = centres[-1] - centres[0]
    span = float(np.linalg.norm(chord))
    if length <= 0.0 or span <= 0.0:
        return 1
    bent = float(np.max(np.linalg.norm(cross(centres - centres[0], chord[None, :] / span), axis=1)))
    if bent <= 1e-9 * length:  # straight: OCC meshes it whatever its length
        return 1
    rows = ring[[0, len(ring) // 2, -1]]
    # the largest of its girths (a cone closing to a point has none at its apex)
    girth = float(np.max(np.sum(np.linalg.norm(np.concatenate([rows[:, 1:], rows[:, :1]], axis=1) - rows, axis=2),
                                axis=1)))
    if girth <= 1e-9 * length:
        return 1
    return max(1, min(MESH_PIECES_MAX, int(math.ceil(length / (MESH_GIRTHS * girth)))))


def face_ranges(surface, along=1, u_joins=False):
    """Parameter ranges (u0, u1, v0, v1) of the faces ``surface`` is cut into (the face-size and
    join rules of this module; ``along``: at least this many faces along the cone, for OCC's
    mesher, see :func:`mesh_pieces`; ``u_joins``: cut at u's knots where the surface is only
    C1 too, see occ/branched.py's _bridge_faces). May insert knots along v into ``surface``
    first."""
    u0, u1, v0, v1 = surface.bounds()
    uknots, umults = _in_domain(surface.getUKnots(), surface.getUMultiplicities(), u0, u1)
    joined = [m for m in umults[1:-1] if not (u_joins and m >= surface.UDegree - 1)]
    per_span = POINTS_PER_C2_SPAN if joined and surface.UDegree - max(joined) <= 2 else POINTS_PER_SPAN
    ucuts = _cuts(uknots, umults, GAUSS_POINTS_MAX // per_span,
                  at_joins=max(2, surface.UDegree - 1) if u_joins else None)
    across = max(sum(1 for k in uknots if a < k <= b) for a, b in zip(ucuts[:-1], ucuts[1:]))
    _raise_gauss_points(surface, across, per_span)
    vknots, vmults = _in_domain(surface.getVKnots(), surface.getVMultiplicities(), v0, v1)
    spans = len(vknots) - 1
    if spans < along:  # knots inserted (nothing moves) so that the faces can be cut there
        for k in range(1, along):
            v = v0 + (v1 - v0) * k / along
            if min(abs(v - x) for x in vknots) > 1e-9 * (v1 - v0):
                surface.insertVKnot(v, 1, 0.0)
        vknots, vmults = _in_domain(surface.getVKnots(), surface.getVMultiplicities(), v0, v1)
        spans = len(vknots) - 1
    limit = gauss_points(surface) // POINTS_PER_SPAN
    if along > 1:
        limit = min(limit, max(1, -(-spans // along)))
    vcuts = _cuts(vknots, vmults, limit, at_joins=2)
    return [(a, b, c, d) for c, d in zip(vcuts[:-1], vcuts[1:]) for a, b in zip(ucuts[:-1], ucuts[1:])]


def refine_apex(surface, end):
    """Insert a knot in the middle of the span that touches a collapsed end (a cone's apex).

    OCC's self-intersection checker (BOPAlgo_CheckerSI, behind Shape.check(True)) misjudges
    faces whose last span ends in a singular point: over 62 apex cones it reported 2 false
    self-intersections and aborted on the horn example; with this extra knot, which moves
    nothing, all 62 pass.
    """
    knots = surface.getVKnots()
    v = 0.5 * (knots[0] + knots[1]) if end == 0 else 0.5 * (knots[-2] + knots[-1])
    surface.insertVKnot(v, 1, 0.0)


def _faces(surface, along=1, paced=None):
    """The faces of ``surface`` (:func:`face_ranges`); ``paced``: {end (0: its first v, 1: its
    last): [(x, splits) of each arc there walked at a pace]} (see :func:`_paced_end`)."""
    faces = []
    v_lo, v_hi = surface.bounds()[2:]
    for r in face_ranges(surface, along):
        ends = {end: paced[end] for end, at in ((0, r[2] == v_lo), (1, r[3] == v_hi))
                if at and paced and paced.get(end)}
        faces += _paced_end(surface, r, ends) if ends else [surface.toShape(*r)]
    return faces


def _paced_end(surface, ranges, paced):
    """The face ``ranges`` (u0, u1, v0, v1) of a u-periodic ``surface`` ending at a junction
    where the bridges walk some arcs of its end iso-line at a pace (the junction without
    parametric correspondence, GenCone.core.g1.correspond); ``paced``: {end (0: at v0, 1: at
    v1): ``arcs``}, both ends when the face runs from one junction to the next, each arc
    ``(x, splits)``. The bridge's edge is the arc at the pace, parametrized by the bridge's s, so
    this face holds it by the pcurve (x(s), v_end), x (an arc: a scalar Nurbs of s on [0, 1]) a
    polynomial: the edge is exact on both faces and the sewing has nothing to approximate (as
    one face's iso-line it would not be: sewing made a pcurve within 2e-6 mm, which OCC's
    boolean check refused). ``splits``: the s where the bridge is cut into faces (OCC's mass
    integration, :func:`face_ranges`); the edge is cut there too, so that the sewing joins edge
    to edge (left to split the paced edge itself, it made pcurves 7e-8 mm off, and the seams
    3e-8 rad). The face is cut across at the arcs' ends; the pieces without an arc are trimmed
    as usual."""
    u0, u1, v0, v1 = ranges
    period = surface.bounds()[1] - surface.bounds()[0]
    pieces = {end: [] for end in paced}  # per end: (x(s), shift by whole periods, lo, hi, splits) inside [u0, u1]
    for end, arcs in paced.items():
        for x, splits in arcs:
            a, b = sorted(float(t) for t in x(np.array([0.0, 1.0]))[:, 0])
            for k in (-1, 0, 1):
                lo, hi = max(a + k * period, u0), min(b + k * period, u1)
                if hi - lo > 1e-9 * period:
                    pieces[end].append((x, k * period, lo, hi, splits))
    # the cuts, one of each within 1e-9 of the period (an arc ending at the range's end by a
    # rounding apart would leave a face of no width: FreeCAD 1.0's BRepCheck refuses its wire)
    cuts = [u0]
    for c in sorted({c for found in pieces.values() for _, _, lo, hi, _ in found for c in (lo, hi)} | {u1}):
        if c - cuts[-1] > 1e-9 * period:
            cuts.append(c)
    cuts[-1] = u1
    faces = []
    for c, d in zip(cuts[:-1], cuts[1:]):
        inside = {end: [q for q in found if q[2] <= c + 1e-9 * period and d <= q[3] + 1e-9 * period]
                  for end, found in pieces.items()}
        if not any(inside.values()):
            faces.append(surface.toShape(c, d, v0, v1))
            continue
        edges = _side_edges(surface, c, d, v0, inside.get(0)) + [_line_edge(surface, (d, v0), (d, v1))] + \
            _side_edges(surface, c, d, v1, inside.get(1))[::-1] + [_line_edge(surface, (c, v1), (c, v0))]
        faces.append(Part.Face(surface, Part.Wire(edges)))
    return faces


def _line_edge(surface, a, b):
    line = Part.Geom2d.Line2dSegment(FreeCAD.Base.Vector2d(*a), FreeCAD.Base.Vector2d(*b))
    return line.toShape(surface)


def _side_edges(surface, c, d, v, pieces):
    """The edges, in order from u = c to d, of a face cut across at u = c and d along its
    iso-line v: the pcurve (x(s) + shift, v) of the paced arc there (``pieces``:
    :func:`_paced_end`'s, the arc's first), cut at its splits, or the straight line when none is."""
    from ..core.g1.correspond import inverse

    if not pieces:
        return [_line_edge(surface, (c, v), (d, v))]
    x, shift, _, _, splits = pieces[0]
    first, last = x(np.array([0.0, 1.0]))[:, 0]
    rising = last > first
    # s where x(s) + shift = c and = d (x monotone: its pace is)
    phi = x if rising else type(x)(x.degree, x.knots, -x.poles)
    s_c, s_d = (float(t) for t in inverse(phi, np.array([c - shift, d - shift]) * (1.0 if rising else -1.0)))
    pcurve = Part.Geom2d.BSplineCurve2d()
    knots, mults = knots_and_mults(x.knots)
    pcurve.buildFromPolesMultsKnots([FreeCAD.Base.Vector2d(float(u) + shift, v) for u in x.poles[:, 0]],
                                    mults, knots, False, x.degree)
    lo, hi = sorted((s_c, s_d))
    gap = 1e-9 * (hi - lo)
    stops = [s_c] + [float(t) for t in (splits if rising else splits[::-1]) if lo + gap < t < hi - gap] + [s_d]
    return [pcurve.toShape(surface, *sorted(pair)) for pair in zip(stops[:-1], stops[1:])]


def _cap(surfaces, v_value):
    """A planar face closing the cone at one end, bounded by the end iso-curves (v = v_value) of
    its lateral surfaces, one edge per face the lateral surface is cut into across."""
    edges = []
    for surface in surfaces:
        ranges = face_ranges(surface)
        u_cuts = sorted({r[0] for r in ranges} | {r[1] for r in ranges})
        curve = surface.vIso(v_value)
        edges += [Part.Edge(curve, a, b) for a, b in zip(u_cuts[:-1], u_cuts[1:])]
    return Part.Face(Part.Wire(Part.__sortEdges__(edges)))


def _sewn_shell(faces, count=None):
    """(shell, number of shells): the faces sewn into one shell, or None when they do not make
    exactly one with all of them (sewing a compound is cheaper than Part.Shell, which checks
    the loose faces and sews). ``faces`` may hold compounds of faces; ``count`` is then how
    many faces there are in all."""
    sewn = Part.Compound(faces)
    sewn.sewShape()
    shells = sewn.Shells
    count = len(faces) if count is None else count
    if len(shells) != 1 or shells[0].countElement("Face") != count:  # (no list of named faces)
        return None, len(shells)
    return shells[0], 1


def _oriented_like(new, old):
    """``new`` with the orientation ``old`` has, for replaceShape (which composes them)."""
    return new if new.Orientation == old.Orientation else new.reversed()


def _cone_iso_edges(face):
    """(edge at the first v, edge at the last v) of a face of a u-periodic surface cut along v,
    told by their lines in the parameter plane (v = const: direction (+-1, 0)). Sub-shapes are
    asked for as little as possible: FreeCAD 1.0 names every sub-shape it hands out, which
    costs far more than reading a pcurve. ``surface.toShape(u0, u1, v0, v1)`` of a u-periodic
    surface puts the seam first and the two v = const edges after it: those two are asked for
    alone (two named edges instead of three: 43 -> 30 us a face under FreeCAD 1.0), checked, and
    only when they are not what they should be is every edge read."""
    try:
        pair = [face.Edge2, face.Edge3]
    except (AttributeError, IndexError, Part.OCCError):  # fewer edges: read them all below
        pair = []
    iso = []
    for e in pair:
        line = face.curveOnSurface(e)[0]
        if abs(line.Direction.y) < 1e-12:
            iso.append((line.Location.y, e))
    if len(iso) == 2 and iso[0][0] != iso[1][0]:
        iso.sort(key=lambda item: item[0])
        return iso[0][1], iso[-1][1]
    iso = []
    for e in face.Edges:
        line = face.curveOnSurface(e)[0]
        if abs(line.Direction.y) < 1e-12:
            iso.append((line.Location.y, e))
    iso.sort(key=lambda item: item[0])
    return iso[0][1], iso[-1][1]


def _shared_pieces(surface, ranges):
    """The faces ``ranges`` (:func:`face_ranges`) of a surface closed round the section (u),
    sharing their cut edges: each face is cut from the same surface, so the edge of one at a
    cut is also the other's (its v = const or u = const line in the parameter plane lies on
    both); ``replaceShape`` puts it, and its vertices, in the other face's place, with the
    orientation the replaced one had (cheaper than sewing them). Returns (faces, first face,
    first edges, last edges): ``faces`` a list of one compound of the faces when there are
    several (asking it for its faces would name each one under FreeCAD 1.0), ``first face`` the
    first of them as the compound holds it, and the edges of the two end iso-lines of the
    ranges, in the order they run round the section as the faces hold them (one closed edge
    when the surface is not cut across: see :func:`_grid_pieces` for the other case)."""
    u0, u1 = surface.bounds()[:2]
    if any(r[0] != u0 or r[1] != u1 for r in ranges):
        return _grid_pieces(surface, ranges)
    faces = [surface.toShape(*r) for r in ranges]
    if len(faces) == 1:
        first, last = _cone_iso_edges(faces[0])
        return faces, faces[0], [first], [last]
    ends = [_cone_iso_edges(f) for f in faces]
    swaps = []
    for (_, left), (right, _) in zip(ends[:-1], ends[1:]):
        swaps.append((right, _oriented_like(left, right)))
        vertex = right.firstVertex()  # (the one vertex of a closed edge; not a list of named ones)
        swaps.append((vertex, _oriented_like(left.firstVertex(), vertex)))
    shared = Part.Compound(faces).replaceShape(swaps)
    # the first face's start edge and the last one's end edge were not replaced: they are the
    # same edges in the new faces, and the first face is unchanged (none of its sub-shapes is)
    return [shared], faces[0], [ends[0][0]], [ends[-1][1]]


def _nearest(values, x):
    """Index of the value of the sorted list ``values`` nearest to ``x``."""
    return min(range(len(values)), key=lambda i: abs(values[i] - x))


def _grid_pieces(surface, ranges):
    """:func:`_shared_pieces` of a surface closed round the section and cut across too (a
    section drawn as a cubic spline: :data:`POINTS_PER_C2_SPAN`), into a grid of faces k round
    by m along. Neighbours share their cut edges and every corner shares one vertex, by two
    ``replaceShape`` passes (the vertices first, so that the edges put in the second pass end at
    the shared vertices). Where the grid closes round the section, the last column's edge at
    u1 and the first column's at u0 (the same points: the surface is periodic, or closed as a
    segment of a periodic one) are one edge with the two pcurves of a seam: the seam edge of the
    full-width face of the same row (``toShape(u0, u1, ...)``), which OCC makes with the pcurve
    at u1 for its forward use and at u0 for its reversed one, as the last and the first columns
    hold it. No sewing: on a cubic rounded square along an arc, the same valid solid and
    volume as the sewing of the same faces gives, at a fraction of its cost."""
    ucuts = sorted({r[0] for r in ranges} | {r[1] for r in ranges})
    vcuts = sorted({r[2] for r in ranges} | {r[3] for r in ranges})
    k, m = len(ucuts) - 1, len(vcuts) - 1
    faces = [surface.toShape(*r) for r in ranges]
    seams = [surface.toShape(ucuts[0], ucuts[-1], vcuts[j], vcuts[j + 1]) for j in range(m)]

    def lines(face):
        """(edge, key of its grid line, (node of its first vertex, node of its last)) of each
        edge of ``face``: ('u', i, j) the v = v_j edge from u_i to u_i+1, ('v', i, j) the
        u = u_i edge (i round modulo k) from v_j to v_j+1; nodes (i mod k, j)."""
        out = []
        for e in face.Edges:
            line = face.curveOnSurface(e)[0]  # (its parameters are the edge's: made same-parameter)
            a, b = line.value(e.FirstParameter), line.value(e.LastParameter)
            ends = tuple((_nearest(ucuts, p.x) % k, _nearest(vcuts, p.y)) for p in (a, b))
            if abs(line.Direction.y) < 1e-12:
                key = ("u", _nearest(ucuts, min(a.x, b.x)), _nearest(vcuts, a.y))
            else:
                key = ("v", _nearest(ucuts, a.x) % k, _nearest(vcuts, min(a.y, b.y)))
            out.append((e, key, ends))
        return out

    # pass 1: one vertex per node, the first met
    nodes, swaps = {}, []
    for face in faces + seams:
        for e, _, ends in lines(face):
            for vertex, node in zip((e.firstVertex(), e.lastVertex()), ends):
                kept = nodes.setdefault(node, vertex)
                if not kept.isSame(vertex):
                    swaps.append((vertex, _oriented_like(kept, vertex)))
    shapes = Part.Compound(faces + seams).replaceShape(swaps).childShapes()
    faces, seams = shapes[:len(faces)], shapes[len(faces):]
    # pass 2: one edge per grid line, the first met; round the seam, the seam faces' own
    shared = {}
    for j, face in enumerate(seams):
        for e, key, _ in lines(face):
            if key[0] == "v":
                shared[("v", 0, j)] = e
    swaps, held = [], {}
    for face in faces:
        for e, key, _ in lines(face):
            kept = shared.setdefault(key, e)
            held.setdefault(key, e)
            if not kept.isSame(e):
                swaps.append((e, _oriented_like(kept, e)))
    grid = Part.Compound(faces).replaceShape(swaps)
    # the end iso-lines' edges (none was replaced: each bounds one face), as the faces hold them,
    # in the order they run round the section
    ends = []
    for j in (0, m):
        edges = [held[("u", i, j)] for i in range(k)]
        ends.append(edges if _runs_with_section(edges[0], faces[0]) else edges[::-1])
    return [grid], grid.childShapes()[0], ends[0], ends[1]


def _runs_with_section(edge, face):
    """Whether a v = const edge, as ``face`` holds it, runs the way u (the section) increases."""
    increasing = face.curveOnSurface(edge)[0].Direction.x > 0
    return increasing == (edge.Orientation == "Forward")


def _plane_cap(edges, row, forward):
    """A planar face bounded by ``edges`` (the lateral faces' end iso-line, one closed edge or
    several in the order they run round it, kept shared), on the plane of the end row of poles
    ``row`` (Newell's normal, which the row turns positively about when the section parameter
    increases). The wire must turn positively about the plane's normal: ``forward`` says
    whether the edges, as the faces hold them, run with the section parameter."""
    normal = np.sum(cross(row, np.concatenate([row[1:], row[:1]])), axis=0)  # (np.roll: 5x slower)
    normal /= np.linalg.norm(normal)
    if not forward:
        normal = -normal
    plane = Part.Plane(FreeCAD.Vector(*row.mean(axis=0)), FreeCAD.Vector(*normal))
    return Part.Face(plane, [Part.Wire(edges)])


#: Faces along the cone that share one Part surface at most: a patch of more is cut along into
#: segments of its surface (``Surface.segment``: nothing moves) of this many faces each, sewn where
#: they meet. Making a face of a surface (``toShape``: its seam edge is an iso-line of the whole
#: surface) and BRepCheck on it (which copies the face's surface for each of its edges) cost in
#: proportion to the surface's poles, so one surface for all the faces of a long cone costs its
#: length squared. Chosen on the 32-turn helix of bench_scale.py (96 faces, 84 of them on one
#: surface of 1094 poles along), where segments of 12 faces halve BRepCheck against whole
#: surfaces and 8, 16 and 24 measured close to 12 (the figures: commit ba92199, README Speed).
CHUNK_FACES = 12


def _tube_shape(geometry, patches, solid):
    """The shell or solid of a cone whose ``patches`` are each closed round the section, one a
    stretch along the cone, with planar caps (a round tube, a closed section drawn as one
    curve): each patch's surface cut into faces that share their edges (:func:`_shared_pieces`;
    a long one in segments of :data:`CHUNK_FACES` faces) and caps on the end edges themselves,
    so only the edges where two stretches or segments meet are left to the sewing (and none
    when there is one: the sewing of a compound of faces that already share every edge only
    gathers them into a shell). None when the faces do not close."""
    pieces, sizes, along = [], [], []
    for patch in patches:
        surface = patch_surface(patch)
        ranges = face_ranges(surface, mesh_pieces(patch))
        rows = sorted({r[2] for r in ranges} | {r[3] for r in ranges})
        chunks = [rows[i:i + CHUNK_FACES + 1] for i in range(0, len(rows) - 1, CHUNK_FACES)]
        u0, u1 = surface.bounds()[:2]
        for cut in chunks:
            piece = surface
            if len(chunks) > 1:
                piece = surface.copy()
                piece.segment(u0, u1, cut[0], cut[-1])
            mine = [r for r in ranges if cut[0] <= r[2] and r[3] <= cut[-1]]
            pieces.append(_shared_pieces(piece, mine))
            sizes.append(len(mine))
            along.append(len(cut) - 1)
    (_, lateral, first, _), (_, on_last, _, last) = pieces[0], pieces[-1]  # (a face of the last piece's surface)
    start, end = patches[0], patches[-1]
    caps = [_plane_cap(first, start.poles[0, :-start.v_degree], _runs_with_section(first[0], lateral)),
            _plane_cap(last, end.poles[-1, :-end.v_degree], _runs_with_section(last[0], on_last))]
    shell, _ = _sewn_shell([f for faces, *_ in pieces for f in faces] + caps, sum(sizes) + 2)
    if shell is None or not shell.isClosed():
        return None
    shell.limitTolerance(SEW_TOLERANCE)
    if not solid:
        return shell
    # the first face is as the sewing leaves it when it meets no other segment or stretch (the
    # only piece, or one of several faces along): it tells the shell's orientation alone
    untouched = len(pieces) == 1 or along[0] > 1
    return oriented_solid(shell, geometry, lateral=lateral if untouched else None)


def _round_patches(geometry):
    """The patches of a cone :func:`_tube_shape` can make, or None: each patch closed round the
    section and the only one of its stretch along the cone, a trajectory that is not a ring,
    planar caps and no other cap patches."""
    patches = geometry.patches
    if geometry.cap_patches or geometry.start_cap != "planar" or geometry.end_cap != "planar" \
            or len(patches) != len(geometry.segments):
        return None
    if any(p.u_periodic or not p.v_periodic or p.u_range != tuple(seg) for p, seg in zip(patches, geometry.segments)):
        return None
    return patches


def cone_shape(geometry, solid=True, paced=None):
    """The Part shape of ``geometry`` (a :class:`ConeGeometry`): a Solid when the cone closes
    (caps, points or a ring) and ``solid``, else a Shell or a single Face. ``paced``: {end (0 at
    the start, 1 at the end): section parameters x(s) of the arcs a junction's bridges walk at a
    pace there} (:func:`_paced_end`; a branched cone's)."""
    patches = None if paced else _round_patches(geometry)
    if patches is not None:
        try:
            shape = _tube_shape(geometry, patches, solid)
        except (AttributeError, IndexError, KeyError, Part.OCCError):  # edges OCC made otherwise: sew as below
            shape = None
        if shape is not None:
            return shape
    surfaces = [patch_surface(p) for p in geometry.patches]
    for surface, patch in zip(surfaces, geometry.patches):
        if geometry.start_cap == "point" and patch.u_range == geometry.segments[0]:
            refine_apex(surface, 0)
        if geometry.end_cap == "point" and patch.u_range == geometry.segments[-1]:
            refine_apex(surface, 1)
    faces = []
    for surface, patch in zip(surfaces, geometry.patches):
        ends = {}
        if paced and patch.u_range == geometry.segments[0]:
            ends[0] = paced.get(0)
        if paced and patch.u_range == geometry.segments[-1]:
            ends[1] = paced.get(1)
        faces += _faces(surface, mesh_pieces(patch), ends)
    faces += [f for s in (patch_surface(p) for p in geometry.cap_patches) for f in _faces(s)]
    for cap, segment, end in ((geometry.start_cap, geometry.segments[0], 0),
                              (geometry.end_cap, geometry.segments[-1], 1)):
        if cap == "planar":
            ends = [s for s, p in zip(surfaces, geometry.patches) if p.u_range == segment]
            faces.append(_cap(ends, ends[0].bounds()[2 + end]))
    if len(faces) == 1 and not solid:
        return faces[0]
    if len(faces) == 1:
        shell = Part.Shell(faces)
    else:
        shell, pieces = _sewn_shell(faces)
        if shell is None:
            raise ValidityError("GenCone defect: the cone's faces did not sew into one shell (%d pieces)" % pieces)
    # sewing leaves OCC's default 1e-7 mm on the shared edges; faces meeting tangentially on a
    # common edge (a G1 join where the trajectory's curvature jumps) intersect, as OCC's
    # boolean check computes it, within about 1e-6 mm of that edge
    shell.limitTolerance(SEW_TOLERANCE)
    closed = geometry.ring or geometry.start_cap != "none" and geometry.end_cap != "none"
    if not (solid and closed):
        return shell
    return oriented_solid(shell, geometry)


def _box():
    """(a unit box, its shell): the solid whose shell :func:`oriented_solid` replaces, made once
    (replaceShape makes a new shape and leaves it as it is)."""
    global _BOX
    if _BOX is None:
        box = Part.makeBox(1.0, 1.0, 1.0)
        _BOX = (box, box.Shells[0])
    return _BOX


_BOX = None

# Below this |volume| / sum of |terms| of the control nets (net_volume), the sign is not trusted.
_NET_SIGN_TRUST = 1e-4


def oriented_solid(shell, geometry, lateral=None):
    """The solid of a closed ``shell`` of the cone's faces, its faces pointing out.

    ``Part.Solid`` orients the shell by classifying a point against every face (OCC's
    BRepLib::OrientClosedSolid), which costs more than the rest of the build. GenCone
    knows the answer from its own nets (:func:`GenCone.core.cone.net_volume`): the core
    patches' natural normals S_p x S_section point out when the signed volume is positive, and
    the Part surfaces, transposed, have the opposite natural normal. The sewn shell's faces are
    consistent, so one B-spline face's orientation in it tells which way the shell points; the
    solid is then made by putting the shell into a solid (``replaceShape`` on a box).
    Where the sign cannot be trusted (ruled caps, a nearly flat cone, lateral faces of both
    orientations), ``Part.Solid`` decides. ``lateral``: a lateral face of a shell whose lateral
    faces are pieces of one surface sharing their edges (:func:`shared_pieces`), so they agree:
    that face, as the shell holds it, tells (without asking every face for its surface, which
    copies it).
    """
    measured = net_volume(geometry)
    if lateral is not None:  # the shell's own faces, unnamed (FreeCAD 1.0 names each of shell.Faces)
        count = shell.countElement("Face")
        # the sewing keeps the faces in their order, so the first is looked at alone (one named
        # face instead of a list of them under FreeCAD 1.0), the others only if it is not it
        first = shell.Face1
        lateral = [first] if first.isSame(lateral) else [f for f in shell.childShapes() if f.isSame(lateral)][:1]
    else:
        faces = shell.Faces
        count = len(faces)
        lateral = [f for f in faces if isinstance(f.Surface, Part.BSplineSurface)]
    orientations = {f.Orientation for f in lateral}
    if measured is None or abs(measured[0]) < _NET_SIGN_TRUST * measured[1] \
            or orientations not in ({"Forward"}, {"Reversed"}):
        return Part.Solid(shell)
    natural_out = measured[0] < 0  # the Part surfaces are the core patches transposed
    forward = lateral[0].Orientation == "Forward"
    if natural_out != forward:
        shell = shell.reversed()  # the same faces, turned (no copy)
    box, box_shell = _box()
    solid = box.replaceShape([(box_shell, shell)])
    if solid.ShapeType != "Solid" or solid.countElement("Face") != count:
        return Part.Solid(shell)
    return solid
