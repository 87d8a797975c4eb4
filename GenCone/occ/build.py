"""Core surfaces to Part: B-spline faces, planar caps, sewn shells and solids."""

import numpy as np

import FreeCAD
import Part

from ..core.cone import net_volume
from ..core.linalg import cross
from ..core.errors import ValidityError


def knots_and_mults(flat):
    """Distinct knots and their multiplicities from a flat knot vector."""
    flat = np.asarray(flat, dtype=float)
    knots, mults = [], []
    for k in flat:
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
        return [float(k) for k in flat[degree : n + degree + 1]], [1] * (n + 1), n
    knots, mults = knots_and_mults(flat)
    return knots, mults, count


def patch_surface(patch):
    """A :class:`Part.BSplineSurface` from a core :class:`SurfacePatch`."""
    uknots, umults, nu = _direction(patch.u_knots, patch.u_degree, patch.u_periodic, patch.poles.shape[0])
    vknots, vmults, nv = _direction(patch.v_knots, patch.v_degree, patch.v_periodic, patch.poles.shape[1])
    # nested lists of float triples: Part converts them itself, ~10x faster than making Vectors
    grid = np.asarray(patch.poles[:nu, :nv], dtype=float).tolist()
    surface = Part.BSplineSurface()
    surface.buildFromPolesMultsKnots(
        grid, umults, vmults, uknots, vknots, patch.u_periodic, patch.v_periodic, patch.u_degree, patch.v_degree
    )
    return surface


# OCC's mass properties (BRepGProp) lose accuracy on faces with many knot spans: a tube face of
# 498 spans measured 1e-4 off in volume, the same surface cut into faces of <= 64 spans 7e-7
# (its true geometric error); a vase face of 114 spans 2.7e-3 off, cut in two 2e-5. Long faces
# are therefore cut at knots; the pieces are the same surface, joined G2, so nothing moves.
MAX_U_SPANS = 64


def _u_cuts(surface, max_spans=MAX_U_SPANS, at_joins=True):
    """Where a surface is cut into faces along u: with ``at_joins`` at every multiple knot (C1
    joins, see the note above :func:`shared_pieces`), then into runs of at most ``max_spans``
    knot spans."""
    knots = surface.getUKnots()
    mults = surface.getUMultiplicities() if at_joins else [1] * len(knots)
    joins = [0] + [i for i in range(1, len(knots) - 1) if mults[i] > 1] + [len(knots) - 1]
    cuts = [knots[0]]
    for lo, hi in zip(joins[:-1], joins[1:]):
        count = -(-(hi - lo) // max_spans)
        cuts += [knots[lo + round(i * (hi - lo) / count)] for i in range(1, count + 1)]
    return cuts


def split_long(surface):
    """The surface as one or more faces of at most MAX_U_SPANS knot spans in u.

    Not cut at its C1 knots, unlike :func:`shared_pieces`: these faces are separate copies,
    and separate faces meeting tangentially there made OCC's boolean check see false
    self-intersections (fuzz seed 73, a star along FreeCAD's helix)."""
    cuts = _u_cuts(surface, at_joins=False)
    if len(cuts) == 2:
        return [surface.toShape()]
    v0, v1 = surface.bounds()[2:]
    faces = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        piece = surface.copy()
        piece.segment(a, b, v0, v1)
        faces.append(piece.toShape())
    return faces


def refine_apex(surface, end):
    """Insert a knot in the middle of the span that touches a collapsed end (a cone's apex).

    OCC's self-intersection checker (BOPAlgo_CheckerSI, behind Shape.check(True)) misjudges
    faces whose last span ends in a singular point: over 62 apex cones it reported 2 false
    self-intersections and aborted on the horn example; with this extra knot, which moves
    nothing, all 62 pass.
    """
    knots = surface.getUKnots()
    u = 0.5 * (knots[0] + knots[1]) if end == 0 else 0.5 * (knots[-2] + knots[-1])
    surface.insertUKnot(u, 1, 0.0)


def _cap(faces_at_end, u_value, sew_tol):
    """A planar face closing the cone at one end, bounded by the end iso-curves of its faces."""
    edges = []
    for surface in faces_at_end:
        curve = surface.uIso(u_value)
        edges.append(curve.toShape())
    wire = Part.Wire(Part.__sortEdges__(edges))
    return Part.Face(wire)


def _sewn_shell(faces):
    """(shell, number of shells): the faces sewn into one shell, or None when they do not make
    exactly one with all of them (sewing a compound is cheaper than Part.Shell, which checks
    the loose faces and sews)."""
    sewn = Part.Compound(faces)
    sewn.sewShape()
    shells = sewn.Shells
    if len(shells) != 1 or shells[0].countElement("Face") != len(faces):  # (no list of named faces)
        return None, len(shells)
    return shells[0], 1


# OCC integrates a face's mass properties with one Gauss rule of at most 61 points per direction
# (BRepGProp_Face::UIntegrationOrder, math::GaussPointsMax), which converges slowly across a
# knot where the surface is only C1: the B-spline tube of bench_tube (one surface joined C1 at
# its 6 joins, 138 spans) as 3 faces cut every 46 spans measured 6.3e-6 off in volume, cut at
# its joins 4.1e-7 (its geometric error is 2e-7). Faces cut from one surface are therefore cut
# at every multiple knot, then at most every MAX_U_SPANS spans.


def _oriented_like(new, old):
    """``new`` with the orientation ``old`` has, for replaceShape (which composes them)."""
    return new if new.Orientation == old.Orientation else new.reversed()


def _u_iso_edges(face):
    """(edge at the first u, edge at the last u) of a face of a v-periodic surface cut by u,
    told by their lines in the parameter plane (u = const: direction (0, +-1)). Sub-shapes are
    asked for as little as possible: FreeCAD 1.0 names them (0.06 ms for ``face.Edges``, 0.02
    for ``edge.Vertexes``, 15x and 8x FreeCAD 0.20's), a pcurve costs 0.002 ms."""
    iso = []
    for e in face.Edges:
        line = face.curveOnSurface(e)[0]
        if abs(line.Direction.x) < 1e-12:
            iso.append((line.Location.x, e))
    iso.sort(key=lambda item: item[0])
    return iso[0][1], iso[-1][1]


def shared_pieces(surface, max_spans=MAX_U_SPANS):
    """A v-periodic surface as faces of at most ``max_spans`` u knot spans that share their cut
    edges: each face is cut from the same surface, so the edge of one at a cut is also the
    other's (its u = const line in the parameter plane lies on both); ``replaceShape`` puts
    it, and its vertex, in the second face's place, with the orientation the replaced one had
    (0.3 ms for 7 faces; sewing them measured 0.8 ms a cut). Returns (faces, first edge, last edge)."""
    v0, v1 = surface.bounds()[2:]
    cuts = _u_cuts(surface, max_spans)  # at every multiple knot (see above), then every max_spans spans
    faces = [surface.toShape(a, b, v0, v1) for a, b in zip(cuts[:-1], cuts[1:])]
    if len(faces) == 1:
        return faces, *_u_iso_edges(faces[0])
    ends = [_u_iso_edges(f) for f in faces]
    swaps = []
    for (_, left), (right, _) in zip(ends[:-1], ends[1:]):
        swaps.append((right, _oriented_like(left, right)))
        vertex = right.firstVertex()  # (the one vertex of a closed edge; not a list of named ones)
        swaps.append((vertex, _oriented_like(left.firstVertex(), vertex)))
    faces = Part.Compound(faces).replaceShape(swaps).Faces
    # the first face's start edge and the last one's end edge were not replaced: they are the
    # same edges in the new faces
    return faces, ends[0][0], ends[-1][1]


def _runs_with_v(edge, face):
    """Whether a u = const edge, as ``face`` holds it, runs the way v increases."""
    increasing = face.curveOnSurface(edge)[0].Direction.y > 0
    return increasing == (edge.Orientation == "Forward")


def _plane_cap(edge, row, forward):
    """A planar face bounded by the closed ``edge`` (a lateral face's end iso-line, kept
    shared), on the plane of the end row of poles ``row`` (Newell's normal, which the row
    turns positively about when v increases). The wire must turn positively about the plane's
    normal: ``forward`` says whether the edge, as the face holds it, runs with v."""
    normal = np.sum(cross(row, np.roll(row, -1, axis=0)), axis=0)
    normal /= np.linalg.norm(normal)
    if not forward:
        normal = -normal
    plane = Part.Plane(FreeCAD.Vector(*row.mean(axis=0)), FreeCAD.Vector(*normal))
    return Part.Face(plane, [Part.Wire(edge)])


def _single_tube_shape(geometry, solid, sew_tol):
    """The shell or solid of a cone that is one v-periodic patch with planar caps (a round
    tube joined C1 into one surface, :func:`GenCone.core.cone.build_cone`): the surface cut
    into faces that share their edges (:func:`shared_pieces`) and caps on the end edges
    themselves, so nothing needs sewing (the sewing of a compound of faces that already share
    every edge only gathers them into a shell: 0.2 ms). None when the faces do not close."""
    patch = geometry.patches[0]
    surface = patch_surface(patch)
    faces, first, last = shared_pieces(surface)
    caps = [_plane_cap(first, patch.poles[0, :-patch.v_degree], _runs_with_v(first, faces[0])),
            _plane_cap(last, patch.poles[-1, :-patch.v_degree], _runs_with_v(last, faces[-1]))]
    shell, _ = _sewn_shell(faces + caps)
    if shell is None or not shell.isClosed():
        return None
    shell.limitTolerance(sew_tol)
    return oriented_solid(shell, geometry, lateral=faces[0]) if solid else shell


def cone_shape(geometry, solid=True, sew_tol=1e-6):
    """Faces of ``geometry`` (a :class:`ConeGeometry`) sewn into a shell, then a solid.

    Returns a Part shape: a Solid when the cone closes (caps, points or a ring), else a Shell
    or a single Face.
    """
    if len(geometry.patches) == 1 and geometry.patches[0].v_periodic and not geometry.patches[0].u_periodic \
            and geometry.start_cap == geometry.end_cap == "planar" and not geometry.cap_patches:
        try:
            shape = _single_tube_shape(geometry, solid, sew_tol)
        except (AttributeError, IndexError, Part.OCCError):  # an edge OCC made otherwise: sew as below
            shape = None
        if shape is not None:
            return shape
    surfaces = [patch_surface(p) for p in geometry.patches]
    for surface, patch in zip(surfaces, geometry.patches):
        if geometry.start_cap == "point" and patch.u_range == geometry.segments[0]:
            refine_apex(surface, 0)
        if geometry.end_cap == "point" and patch.u_range == geometry.segments[-1]:
            refine_apex(surface, 1)
    faces = [f for s in surfaces for f in split_long(s)]
    first_segment = [s for s, p in zip(surfaces, geometry.patches) if p.u_range == geometry.segments[0]]
    last_segment = [s for s, p in zip(surfaces, geometry.patches) if p.u_range == geometry.segments[-1]]
    faces += [f for s in (patch_surface(p) for p in geometry.cap_patches) for f in split_long(s)]
    if geometry.start_cap == "planar":
        faces.append(_cap(first_segment, geometry.segments[0][0], sew_tol))
    if geometry.end_cap == "planar":
        faces.append(_cap(last_segment, geometry.segments[-1][1], sew_tol))
    if len(faces) == 1 and not solid:
        return faces[0]
    if len(faces) == 1:
        shell = Part.Shell(faces)
    else:
        shell, pieces = _sewn_shell(faces)
        if shell is None:
            raise ValidityError("GenCone defect: the cone's faces did not sew into one shell (%d pieces)" % pieces)
    # Sewing leaves OCC's default 1e-7 mm on the shared edges. OCC's boolean check then reports
    # false self-intersections between faces that meet tangentially (a G1 join where the
    # trajectory's curvature jumps, as in FreeCAD's helix): it computes their intersection near
    # the common edge to about 1e-7..1e-6 mm. 1e-6 mm, OCC's own sewing tolerance, is far below
    # Tolerance and removes them (measured on helices: BOP fails at 1e-7, passes at 1e-6).
    shell.limitTolerance(sew_tol)
    closed = geometry.ring or geometry.start_cap != "none" and geometry.end_cap != "none"
    if not (solid and closed):
        return shell
    return oriented_solid(shell, geometry)


# Below this |volume| / sum of |terms| of the control nets (net_volume), the sign is not trusted.
_NET_SIGN_TRUST = 1e-4


def oriented_solid(shell, geometry, lateral=None):
    """The solid of a closed ``shell`` of the cone's faces, its faces pointing out.

    ``Part.Solid`` orients the shell by classifying a point against every face (OCC's
    BRepLib::OrientClosedSolid), which measured 12.5 ms on the 9 faces of the B-spline tube of
    bench_tube, more than 1.5x Part Sweep's whole build. GenCone knows the answer from its
    own nets (:func:`GenCone.core.cone.net_volume`): the lateral faces' natural normals point
    out when the signed volume is positive. The sewn shell's faces are consistent, so one
    B-spline face's orientation in it tells which way the shell points. The solid is then made
    by putting the shell into a solid (``replaceShape`` on a box, 0.07 ms). Where the sign
    cannot be trusted (ruled caps, a nearly flat cone, lateral faces of both orientations),
    ``Part.Solid`` decides as before. ``lateral``: a lateral face of a shell whose lateral faces
    are pieces of one surface sharing their edges (:func:`shared_pieces`), so they agree: that
    face, as the shell holds it, tells (without asking every face for its surface, which
    copies it: 0.03 ms a face, 0.1 under FreeCAD 1.0).
    """
    measured = net_volume(geometry)
    if lateral is not None:  # the shell's own faces, unnamed (FreeCAD 1.0 names each of shell.Faces)
        count = shell.countElement("Face")
        lateral = [f for f in shell.childShapes() if f.isSame(lateral)][:1]
    else:
        faces = shell.Faces
        count = len(faces)
        lateral = [f for f in faces if isinstance(f.Surface, Part.BSplineSurface)]
    orientations = {f.Orientation for f in lateral}
    if measured is None or abs(measured[0]) < _NET_SIGN_TRUST * measured[1] \
            or orientations not in ({"Forward"}, {"Reversed"}):
        return Part.Solid(shell)
    natural_out = measured[0] > 0
    forward = lateral[0].Orientation == "Forward"
    if natural_out != forward:
        shell = shell.reversed()  # the same faces, turned (a copy took 0.4 ms on a 9-face tube)
    box = Part.makeBox(1.0, 1.0, 1.0)
    solid = box.replaceShape([(box.Shells[0], shell)])
    if solid.ShapeType != "Solid" or solid.countElement("Face") != count:
        return Part.Solid(shell)
    return solid


def _check_ok(shape):
    try:
        shape.check(True)
    except Exception:  # noqa: BLE001 - Part raises ValueError/RuntimeError with OCC's list
        return False
    return True


def _meets_only_on(a, b, allowed, tol=1e-6, samples=16):
    """Whether faces a and b intersect only on the ``allowed`` edges and vertices (those they
    share): every vertex of their section, and ``samples`` points along each of its edges,
    lie within ``tol`` (plus the edge's own tolerance) of them.

    Points, not lengths: OCC's section of two faces meeting along an iso-line near a cone's
    apex is that iso-line to 4e-15 mm, yet its Length came out 1.8e-5 mm longer than the
    iso-line's (fuzz case 3576), which a length comparison took for a crossing."""
    common = a.section(b)
    if not common.Vertexes and not common.Edges:
        return True
    if not allowed:
        return False
    where = Part.Compound(list(allowed))

    def near(point, slack=0.0):
        return where.distToShape(Part.Vertex(point))[0] <= tol + slack

    if not all(near(v.Point, v.Tolerance) for v in common.Vertexes):
        return False
    for edge in common.Edges:
        t0, t1 = edge.FirstParameter, edge.LastParameter
        if not all(near(edge.valueAt(t0 + (t1 - t0) * (k + 0.5) / samples), edge.Tolerance) for k in range(samples)):
            return False
    return True


def _face_ok_by_halves(face, depth=3):
    """OCC's boolean check of one face, double-checked: the face cut in two halves along u; each
    half must pass (or, recursively, its halves), and the halves must meet only along their
    common iso-line. OCC's check gives false self-intersections on long faces that run into a
    point (seen on a helix closing to an apex: the whole face fails, every part of it passes
    and the parts meet only on their common lines)."""
    surface = face.Surface
    u0, u1, v0, v1 = face.ParameterRange
    um = 0.5 * (u0 + u1)
    halves = [surface.toShape(u0, um, v0, v1), surface.toShape(um, u1, v0, v1)]
    for half in halves:
        if not _check_ok(half) and (depth == 0 or not _face_ok_by_halves(half, depth - 1)):
            return False
    iso = Part.Edge(surface.uIso(um), v0, v1)
    return _meets_only_on(halves[0], halves[1], [iso])


def _faces_meet_only_at_their_edges(shape, patches=None):
    """The second look behind :func:`final_guard` when OCC's boolean check reports only faces
    running into themselves: the faces that fail alone must pass :func:`_face_ok_by_halves`,
    meet every other face only on the edges they share, and the other faces together must pass
    OCC's check. When the B-spline ``patches`` of the shape are given, GenCone's grid of the
    built faces (:func:`GenCone.core.validity.surface_crossings`, which compares every face with
    itself and with every other) stands for those last two OCC tests: they sectioned each failing
    face with each other face, 22 s on a star swept along an arc (fuzz case 2009), the grid
    0.2 s."""
    faces = shape.Faces
    failing = [i for i, f in enumerate(faces) if not _check_ok(f)]
    if not failing:
        return False  # the faces are fine alone: what OCC saw is between faces
    if not all(_face_ok_by_halves(faces[i]) for i in failing):
        return False
    if patches is not None:
        from ..core.validity import surface_crossings

        return surface_crossings(patches) == 0
    for i in failing:
        box = faces[i].BoundBox
        box.enlarge(1e-6)
        for j, other in enumerate(faces):
            if j == i or not box.intersect(other.BoundBox):
                continue
            shared = [e for e in faces[i].Edges if any(e.isSame(o) for o in other.Edges)]
            shared += [v for v in faces[i].Vertexes if any(v.isSame(o) for o in other.Vertexes)]
            if not _meets_only_on(faces[i], other, shared):
                return False
    others = [f for i, f in enumerate(faces) if i not in failing]
    return not others or _check_ok(Part.Compound(others))


def _sound_pieces(face, depth=3):
    """The face cut in halves along u, and the halves that still fail OCC's check alone cut again
    (as :func:`_face_ok_by_halves` looks at them), until every piece passes; None if some piece
    still fails ``depth`` cuts down."""
    if _check_ok(face):
        return [face]
    if depth == 0:
        return None
    u0, u1, v0, v1 = face.ParameterRange
    um = 0.5 * (u0 + u1)
    out = []
    for a, b in ((u0, um), (um, u1)):
        piece = face.Surface.copy()
        piece.segment(a, b, v0, v1)
        pieces = _sound_pieces(piece.toShape(), depth - 1)
        if pieces is None:
            return None
        out += pieces
    return out


def halved_faces(shape, sew_tol=1e-6):
    """``shape`` with every B-spline face that fails OCC's boolean check on its own cut in two
    along u (the same surface, segmented at the middle of its u range; halves that still fail
    are cut again, :func:`_sound_pieces`), sewn again; or None
    when no face fails alone, or the result is not a clean solid (shell) that passes OCC's
    checks with the same volume.

    For the faces the final guard's second look found sound (:func:`_face_ok_by_halves`): OCC's
    false self-intersections depend on the 13th digit of the poles (the oval vase example's inner
    face failed after a change of 6e-13 mm and passes with any extra knot), and a solid handed
    to the user should pass FreeCAD's Check geometry, not only GenCone's second look."""
    faces = shape.Faces
    out = []
    for face in faces:
        if isinstance(face.Surface, Part.BSplineSurface) and not _check_ok(face):
            pieces = _sound_pieces(face)
            if pieces is None:
                return None
            out += pieces
        else:
            out.append(face)
    if len(out) == len(faces):
        return None
    shell, _ = _sewn_shell(out)
    if shell is None:
        return None
    shell.limitTolerance(sew_tol)
    result = shell
    if shape.ShapeType == "Solid":
        result = Part.Solid(shell)  # rare: OCC's point classification orients it
        if result.Volume < 0:
            result.reverse()
        # the same surfaces: only OCC's volume estimate moves (1e-5 on the oval vase)
        if abs(result.Volume - shape.Volume) > 1e-3 * abs(shape.Volume):
            return None
    if not result.isValid() or not _check_ok(result):
        return None
    return result


#: The edge tolerance :func:`relaxed_tolerance` may give a solid (mm).
RELAXED_TOLERANCE = 1e-5


def relaxed_tolerance(shape, patches, tol=RELAXED_TOLERANCE):
    """``shape`` with its edges' tolerance raised to ``tol``, or None, when that is what OCC's
    boolean check needs: every face passes it alone, GenCone's grid of the built faces
    (``patches``) finds no crossing, and the copy at ``tol`` passes OCC's checks.

    For faces that meet tangentially on their common edge (a G1 join where the trajectory's
    curvature jumps, as at FreeCAD's helix knots): OCC computes their intersection near the
    edge to about 1e-6 mm and then reports the faces running into each other. The cone's
    sewing tolerance, 1e-6 mm, covers that on most helices; a helix of turns 0.29 mm apart
    (bench_validity's close spring) needed 2e-6 after a 1e-13 change of its poles. 1e-5 mm,
    far below any Tolerance that matters and common in STEP files, still lets the check see
    anything larger."""
    if patches is None or not shape.Faces or not all(_check_ok(f) for f in shape.Faces):
        return None
    from ..core.validity import surface_crossings

    if surface_crossings(patches):
        return None
    relaxed = shape.copy()
    relaxed.limitTolerance(tol)
    if not relaxed.isValid() or not _check_ok(relaxed):
        return None
    return relaxed


def final_guard(shape, what=None, patches=None):
    """The built shape must pass OCC's own checks, or GenCone has a defect: BRepCheck
    (``isValid``) and the boolean operations' argument check (``check(True)``: self-
    intersections, small edges, curves off their surfaces), which booleans, fillets and STEP
    export rely on. Raises :class:`ValidityError` naming what OCC found; ``what`` describes the
    shape when a failure is the input's fault rather than a defect (a junction's bridge).

    OCC's boolean check sometimes gives up on a face ("BOPAlgo OperationAborted"; seen on a
    face closing to a point, where a change in the 16th digit of a pole decides it): that is
    no finding. When it is OCC's only complaint and the B-spline ``patches`` of the shape are
    given, GenCone's grid of the built faces (:func:`GenCone.core.validity.surface_crossings`)
    decides instead. When OCC's only complaints are faces running into themselves, a second
    look (:func:`_faces_meet_only_at_their_edges`) decides. Either way the returned note says
    so; otherwise returns None."""
    problem = None
    note = None
    if shape.isNull() or not shape.isValid():
        problem = "OCC's shape check (BRepCheck) fails"
    elif any(solid.Volume <= 0 for solid in shape.Solids):
        # BRepCheck accepts a solid whose faces point in; booleans and STEP readers do not
        problem = "a solid is inside out (its volume is negative)"
    else:
        try:
            shape.check(True)
        except Exception as err:  # Part raises ValueError/RuntimeError with OCC's list of errors
            lines = [ln.strip() for ln in str(err).splitlines() if ln.strip()]
            found = sorted(set(lines[1:] or lines))
            problem = "OCC's boolean check fails (%s)" % "; ".join(found[:4])
            if found and all(ln == "Error in Face: BOPAlgo SelfIntersect" for ln in found) \
                    and _faces_meet_only_at_their_edges(shape, patches):
                problem = None
                note = ("OCC's boolean check reported a face running into itself; a second look (the face cut "
                        "in halves: each passes and they meet only on their common line; and %s) finds none, so "
                        "the solid is kept" % ("GenCone's grid of the built faces finds no crossing" if patches is not None
                                               else "the face meets the others only on its edges"))
            elif patches is not None and found and all(ln.endswith("BOPAlgo OperationAborted") for ln in found):
                from ..core.validity import crossings_text, surface_crossings

                crossings = surface_crossings(patches)
                if crossings:
                    problem = ("OCC's boolean check gave up (BOPAlgo OperationAborted) and GenCone's grid of the "
                               "built faces finds %s" % crossings_text(crossings))
                else:
                    problem = None
                    note = ("OCC's boolean check gave up on this solid (BOPAlgo OperationAborted); GenCone's grid "
                            "of the built faces finds no crossing, so the solid is kept")
    if problem is not None:
        if what is not None:
            raise ValidityError("final-guard: %s on %s" % (problem, what))
        raise ValidityError("final-guard: %s on the built solid although the validity check passed: this is a "
                            "GenCone defect, the last good shape is kept; please report it with this file" % problem)
    return note

