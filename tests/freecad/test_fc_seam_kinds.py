"""Smooth where the exact cone is smooth, creased where it is creased (issue 17).

Every seam between faces of a built cone is measured by OCC alone (tests/freecad/seams.py,
>= 100 points a seam, the normal of both faces) and told from the exact cone's own creases,
which each test describes from its INPUT geometry only (cap planes at the trajectory's ends,
the tracks of a polygon's vertices at their distance from the trajectory, the mitre plane of a
trajectory corner, the section plane at a profile vertex or where a Frenet frame's torsion
jumps under a non-round section), never from GenCone's construction. A seam off those creases
must be G1 to 1e-6 rad; each expected crease must be there, well above it.
"""

import importlib
import math

import FreeCAD
import Part
import pytest

import seams
from helpers import EXAMPLES
from GenCone.core.cone import prepare
from GenCone.core.frames import FRAME_MODES
from GenCone.occ import build_shape, cone_spec

V = FreeCAD.Vector
SAMPLES = 100


def _report(label, report):
    print("\n[seams] %s: %s" % (label, report))


# --- inputs --------------------------------------------------------------------------------

def bspline_path():
    """A 3D cubic B-spline through 8 points (6 interior knots, where its torsion jumps)."""
    curve = Part.BSplineCurve()
    curve.interpolate([V(12 * i, 6 * math.sin(0.9 * i), 4 * math.cos(0.7 * i)) for i in range(8)])
    return curve.toShape()


def line_arc_path():
    """A line and a tangent arc of 60 degrees in the XY plane (C1: the curvature jumps at the
    joint; a Fixed frame's section, kept normal to the line, still crosses the arc's end)."""
    r = 30.0
    line = Part.makeLine(V(0, 0, 0), V(40, 0, 0))
    a = math.pi / 3
    arc = Part.Arc(V(40, 0, 0), V(40 + r * math.sin(a / 2), r - r * math.cos(a / 2), 0),
                   V(40 + r * math.sin(a), r - r * math.cos(a), 0)).toShape()
    return Part.Wire([line, arc])


def rectangle(a, b):
    pts = [V(-a, -b, 0), V(a, -b, 0), V(a, b, 0), V(-a, b, 0)]
    return Part.makePolygon(pts + pts[:1])


def ellipse(a, b):
    return Part.Ellipse(V(0, 0, 0), a, b).toShape()


SECTIONS = {"circle": lambda: Part.makeCircle(2.0), "rectangle": lambda: rectangle(2.0, 1.0),
            "ellipse": lambda: ellipse(2.5, 1.2)}


def _edges(path):
    return list(path.OrderedEdges) if path.ShapeType == "Wire" else [path]


def _ends(path):
    """((start point, start tangent), (end point, end tangent)) of a path, by OCC."""
    edges = _edges(path)
    first, last = edges[0], edges[-1]
    return ((first.valueAt(first.FirstParameter), first.tangentAt(first.FirstParameter)),
            (last.valueAt(last.LastParameter), last.tangentAt(last.LastParameter)))


def cap_creases(path, perimeter=0.0, fixed=False):
    """The creases where the planar caps meet the lateral faces: the section planes at the
    path's ends (normal to the tangent there; a Fixed frame keeps the first one)."""
    (p0, t0), (p1, t1) = _ends(path)
    return [seams.plane_crease("start cap", p0, t0, length=perimeter),
            seams.plane_crease("end cap", p1, t0 if fixed else t1, length=perimeter)]


def knot_planes(path):
    """The section planes at the interior knots of a one-edge B-spline path (OCC's knots)."""
    edge = path
    curve = edge.Curve
    return [seams.plane_crease("knot %d" % i, curve.value(k), curve.tangent(k)[0])
            for i, k in enumerate(curve.getKnots()[1:-1])]


def _start_frame(path):
    """(N, B) of the first frame of a path, Frenet (README, Frames): the principal normal of
    the first curve that bends (OCC's ``normal``; a straight start takes its neighbour's)."""
    (p0, t0), _ = _ends(path)
    for e in _edges(path):
        curve, t = e.Curve, e.FirstParameter
        try:
            n = curve.normal(t)
        except (Part.OCCError, RuntimeError):  # a line has no curvature
            continue
        n = n - t0 * n.dot(t0)
        if n.Length > 1e-9:
            n.normalize()
            return n, t0.cross(n)
    raise ValueError("a straight path has no Frenet frame")


def corner_creases(path, section, fixed):
    """The tracks of a polygon section's vertices. In a turning frame they stay at their
    distance from the trajectory; a Fixed frame translates its first frame (Frenet), so they
    are the trajectory moved by the vertices' offsets in that frame."""
    radii = sorted({round(v.Point.Length, 12) for v in section.Vertexes})
    if not fixed:
        return [seams.tube_crease("vertex tracks", _edges(path), radii, length=len(radii) and 4 * path.Length)]
    n, b = _start_frame(path)
    moved = []
    for v in section.Vertexes:
        offset = n * v.Point.x + b * v.Point.y
        edges = []
        for e in _edges(path):
            curve = e.Curve.copy()
            curve.translate(offset)
            edges.append(Part.Edge(curve, e.FirstParameter, e.LastParameter))
        moved.append(edges)
    return [seams.Crease("vertex tracks", lambda q: min(seams.nearest_on_edges(m, q)[0] for m in moved),
                         length=len(moved) * path.Length)]


def _lateral(shape):
    return [f for f in shape.Faces if isinstance(f.Surface, Part.BSplineSurface)]


# --- the classifier can fail ---------------------------------------------------------------

def test_the_classifier_flags_a_box_s_edges_and_passes_a_cylinder_s_seam():
    box = Part.makeBox(1, 2, 3)
    with pytest.raises(AssertionError, match="not smooth"):
        seams.check_seams(box, samples=10)
    edges = [seams.line_crease("edge %d" % i, e.Vertexes[0].Point, e.Vertexes[1].Point, [0.0], length=e.Length)
             for i, e in enumerate(box.Edges)]
    report = seams.check_seams(box, edges, samples=10)
    assert all(abs(c[2] - math.pi / 2) < 1e-12 for c in report.creases.values())
    cylinder = Part.makeCylinder(2, 5)
    caps = [seams.plane_crease("bottom", (0, 0, 0), (0, 0, 1)), seams.plane_crease("top", (0, 0, 5), (0, 0, 1))]
    report = seams.check_seams(cylinder, caps, samples=10)
    assert report.smooth_count == 1 and report.smooth_max < 1e-12
    # an expected crease that is not there, and a crease where there is none, both fail
    with pytest.raises(AssertionError, match="no seam along"):
        seams.check_seams(cylinder, caps + [seams.plane_crease("middle", (0, 0, 2.5), (0, 0, 1))], samples=10)
    with pytest.raises(AssertionError, match="nearly smooth"):
        seams.check_seams(cylinder, caps + [seams.tube_crease("wall", [Part.makeLine(V(0, 0, -1), V(0, 0, 6))], [2.0])],
                          samples=10)


def test_a_face_cut_into_two_with_a_small_tilt_is_not_smooth():
    """Two planar faces meeting at 1e-5 rad: not smooth to 1e-6, so the check fails."""
    t = 1e-5
    a = Part.makePolygon([V(0, 0, 0), V(1, 0, 0), V(1, 1, 0), V(0, 1, 0), V(0, 0, 0)])
    b = Part.makePolygon([V(1, 0, 0), V(2, 0, t), V(2, 1, t), V(1, 1, 0), V(1, 0, 0)])
    shell = Part.Shell([Part.Face(a), Part.Face(b)])
    with pytest.raises(AssertionError, match="not smooth"):
        seams.check_seams(shell, samples=SAMPLES)


# --- the examples --------------------------------------------------------------------------

def _example_creases(name):
    """The exact creases of the examples drawn with plain coordinates."""
    z = (0, 0, 1)
    if name == "vase":
        return [seams.plane_crease("bottom", (0, 0, 0), z, length=2 * math.pi * 45 * 0.55)]
    if name == "oval_vase":
        return [seams.plane_crease("bottom", (0, 0, 0), z)]
    if name == "twisted_bar":
        axis = [Part.makeLine(V(0, 0, 0), V(0, 0, 120))]
        return [seams.tube_crease("corners", axis, [10 * math.sqrt(2)], length=4 * 120),
                seams.plane_crease("bottom", (0, 0, 0), z, length=80), seams.plane_crease("top", (0, 0, 120), z, length=80)]
    if name == "ring":
        return []
    if name == "pipe_junction":
        return [seams.plane_crease("start", (0, 0, 0), z, length=2 * math.pi * 10),
                seams.plane_crease("end", (90, 0, 160), (50, 0, 60), length=2 * math.pi * 14 * 0.6)]
    raise KeyError(name)


def _path_of(doc, label):
    obj = doc.getObjectsByLabel(label)[0]
    return obj.Shape


def _creases_from_document(name, doc):
    """The exact creases of each example, from what its file draws (the helices and the horn's
    arc read from the document: Part::Helix and the sketch make them)."""
    if name == "tapered_spring":
        path = _path_of(doc, "SpringHelix")
        return cap_creases(Part.Wire(path.Edges), 2 * math.pi * 4 * 0.35)
    if name == "handrail":
        from handrail import PROFILE
        path = Part.Wire(_path_of(doc, "StairHelix").Edges)
        radii = sorted({round(math.hypot(x, y), 12) for x, y, _ in PROFILE})
        return cap_creases(path) + [seams.tube_crease("vertex tracks", _edges(path), radii)]
    if name == "horn":
        path = Part.Wire(_path_of(doc, "HornPath").Edges)
        (p0, t0), _ = _ends(path)
        edge = _edges(path)[0]
        half = edge.getParameterByLength(0.5 * edge.Length)
        return [seams.plane_crease("start", p0, t0, length=2 * math.pi * 20),
                seams.plane_crease("profile vertex", edge.valueAt(half), edge.tangentAt(half),
                                   length=2 * math.pi * 20 * 0.6)]
    if name == "picture_frame":
        from picture_frame import MOULDING
        corners = [V(0, 0, 0), V(160, 0, 0), V(160, 110, 0), V(0, 110, 0)]
        radii = sorted({round(math.hypot(x, y), 12) for x, y, _ in MOULDING})
        tracks = [seams.line_crease("", a, b, radii) for a, b in zip(corners, corners[1:] + corners[:1])]
        flat = sorted({abs(y) for _, y, _ in MOULDING})  # the horizontal faces run on across a mitre
        mitres = []
        for i, c in enumerate(corners):
            d_in = corners[i] - corners[i - 1]
            d_out = corners[(i + 1) % 4] - corners[i]
            d_in.normalize()
            d_out.normalize()
            mitres.append(seams.plane_crease("", c, d_in + d_out))

        def mitre(p):
            if min(abs(abs(p.z) - y) for y in flat) < 1e-7:
                return math.inf
            return min(m.distance(p) for m in mitres)
        # lengths: a vertex at x along the frame's normal runs 540 - 8 x round the mitred
        # rectangle (or + 8 x, as the normal points in or out; the x sum to -3: at least
        # 7 x 540 - 24 in all); in a mitre
        # plane a section edge keeps its extent along the binormal and gains sqrt 2 along the
        # normal (the vertical edges 5, 5, 4 and the 3 x 4 bevel)
        return [seams.any_crease("vertex tracks", tracks, length=len(MOULDING) * 540 - 8 * 3),
                seams.Crease("mitres", mitre, length=4 * (5 + 5 + 4 + math.sqrt(2 * 9 + 16)))]
    if name == "duct_transition":
        # the path: 40 up Z, then a quarter arc of radius 60 to (60, 0, 100); the square's
        # corners (25 sqrt 2 from the path) morph to the circle's points (22) with a norm
        # linear in p = the fraction of the path (no profile)
        r = 60.0
        spine = [Part.makeLine(V(0, 0, 0), V(0, 0, 40)),
                 Part.Arc(V(0, 0, 40), V(r - r * math.sqrt(0.5), 0, 40 + r * math.sqrt(0.5)), V(r, 0, 100)).toShape()]
        corner = seams.tube_crease("corners", spine, [lambda f: 25 * math.sqrt(2) * (1 - f) + 22 * f])
        # where the curvature jumps, a changing section makes the exact cone crease: the
        # section's own motion across the cone is the same on both sides, the path's is not
        joint = seams.plane_crease("line-arc joint under the morph", (0, 0, 40), (0, 0, 1), min_angle=1e-3)
        # (the caps first: the round cap's edge is at the corners' distance too)
        return [seams.plane_crease("square cap", (0, 0, 0), (0, 0, 1), length=200),
                seams.plane_crease("round cap", (60, 0, 100), (1, 0, 0), length=2 * math.pi * 22), corner, joint]
    return _example_creases(name)




@pytest.mark.parametrize("name", EXAMPLES)
def test_example_is_smooth_off_its_exact_creases(doc, name):
    cone = importlib.import_module(name).build(doc)
    assert cone.Status == "OK"
    report = seams.check_seams(cone.Shape, _creases_from_document(name, doc), SAMPLES)
    _report(name, report)


# --- every frame mode, on round and non-round sections, along knots and C1 joins -----------

@pytest.mark.parametrize("frame", FRAME_MODES)
@pytest.mark.parametrize("kind", sorted(SECTIONS))
@pytest.mark.parametrize("along", ["bspline", "line_arc"])
def test_frame_mode_seams(frame, kind, along):
    path = bspline_path() if along == "bspline" else line_arc_path()
    section = SECTIONS[kind]()
    shape, _ = build_shape(cone_spec(path, section, frame=frame))
    fixed = frame == "Fixed"
    creases = cap_creases(path, fixed=fixed)
    if kind == "rectangle":
        creases += corner_creases(path, section, fixed)
    if frame == "Frenet" and kind != "circle" and along == "bspline":
        # a non-round section turned by the Frenet frame creases where the torsion jumps
        creases += [seams.Crease(c.name, c.distance, min_angle=1e-5) for c in knot_planes(path)]
    report = seams.check_seams(shape, creases, SAMPLES)
    _report("%s %s %s" % (frame, kind, along), report)


def two_arcs_path():
    """A quarter arc of radius 30 in XY, then a quarter arc of radius 20 rising from its end
    in the plane of its end tangent and Z: a G1 joint where the curvature plane turns by 90
    degrees (the Frenet frame turns there)."""
    r1, r2 = 30.0, 20.0
    s = math.sqrt(0.5)
    a1 = Part.Arc(V(0, 0, 0), V(r1 * s, r1 - r1 * s, 0), V(r1, r1, 0)).toShape()
    a2 = Part.Arc(V(r1, r1, 0), V(r1, r1 + r2 * s, r2 - r2 * s), V(r1, r1 + r2, r2)).toShape()
    return Part.Wire([a1, a2])


def test_a_round_tube_is_smooth_where_the_frenet_frame_turns_at_a_g1_joint():
    """A circle in a Frenet frame along two arcs whose curvature planes differ: the exact tube
    is G1 at the joint, and the Frenet frame turns there by 90 degrees; a round tube is swept
    in the rotation-minimizing frame instead (the same tube, no turn), so its faces meet G1
    (1.3e-11 rad measured; 2e-6 while the Frenet frame's turn was smoothed by a roll)."""
    path = two_arcs_path()
    spec = cone_spec(path, Part.makeCircle(2.0), frame="Frenet")
    assert prepare(spec).frames.mode == "RotationMinimizing"
    shape, _ = build_shape(spec)
    report = seams.check_seams(shape, cap_creases(path), SAMPLES)
    _report("round tube across a G1 joint of two arcs", report)


@pytest.mark.parametrize("frame", FRAME_MODES)
def test_a_circle_rolled_by_orientation_keys_is_smooth_at_the_keys(frame):
    """Orientation keys that only turn a centred circle about the tangent leave the tube as it
    is: no seam at the keys (there the polynomial circle, turned two ways, met at 3-5e-6 rad
    when the keys were applied), and the same faces and volume as without them; keys that also
    tilt the circle are kept (they move the tube)."""
    path = bspline_path()
    rolled = [(0, 0, 0, 0), (0.5, 0, 0, 90), (1, 0, 0, 30)]
    spec = cone_spec(path, Part.makeCircle(2.0), frame=frame, orientation=rolled)
    assert spec.orientation is None
    shape, _ = build_shape(spec)
    plain, _ = build_shape(cone_spec(path, Part.makeCircle(2.0), frame=frame))
    assert len(shape.Faces) == len(plain.Faces)
    assert abs(shape.Volume - plain.Volume) <= 1e-9 * plain.Volume
    report = seams.check_seams(shape, cap_creases(path, fixed=frame == "Fixed"), SAMPLES)
    _report("circle rolled by orientation keys, %s" % frame, report)
    tilted = cone_spec(path, Part.makeCircle(2.0), frame=frame, orientation=[(0, 0, 0, 0), (0.5, 10, 0, 90)])
    assert tilted.orientation is not None


# --- face-size cuts: one surface cut into faces ---------------------------------------------

def test_a_long_round_tube_cut_into_faces_is_smooth_across_the_cuts():
    """A circle along a 6-turn helix: more knot spans than a face may hold (occ/build.py's face
    size), so the one surface is cut into several faces."""
    helix = Part.makeHelix(8, 48, 20)
    shape, _ = build_shape(cone_spec(helix, Part.makeCircle(2.0), frame="RotationMinimizing"))
    assert len(_lateral(shape)) >= 3
    report = seams.check_seams(shape, cap_creases(Part.Wire(helix.Edges)), SAMPLES)
    _report("round tube on a long helix", report)


def test_a_long_rectangle_bar_cut_into_faces_is_smooth_across_the_cuts():
    curve = Part.BSplineCurve()
    curve.interpolate([V(10 * i, 8 * math.sin(0.6 * i), 5 * math.cos(0.45 * i)) for i in range(30)])
    path = curve.toShape()
    section = rectangle(2.0, 1.0)
    shape, _ = build_shape(cone_spec(path, section, frame="RotationMinimizing"))
    assert len(_lateral(shape)) > 4 * 2  # each side cut along the cone
    creases = cap_creases(path) + corner_creases(path, section, False)
    report = seams.check_seams(shape, creases, SAMPLES)
    _report("rectangle on a long B-spline", report)


# --- the exact cone's own creases, with their angles in closed form -------------------------

@pytest.mark.parametrize("frame", ["Frenet", "RotationMinimizing"])
def test_a_trajectory_corner_is_a_crease_of_the_turning_angle(frame):
    """A circle along two segments meeting at 50 degrees: the mitre plane is a crease whose
    largest angle is the turning angle (where the section's plane holds the bend)."""
    a, b, c = V(0, 0, 0), V(0, 0, 40), V(40 * math.sin(math.radians(50)), 0, 40 + 40 * math.cos(math.radians(50)))
    path = Part.makePolygon([a, b, c])
    shape, _ = build_shape(cone_spec(path, Part.makeCircle(3.0), frame=frame))
    d_in, d_out = b - a, c - b
    d_in.normalize()
    d_out.normalize()
    mitre = seams.plane_crease("mitre", b, d_in + d_out)
    report = seams.check_seams(shape, cap_creases(path) + [mitre], SAMPLES)
    _report("corner %s" % frame, report)
    assert abs(report.creases["mitre"][3] - math.radians(50)) < 1e-3


def test_a_section_s_corners_are_creases_of_their_exterior_angles():
    """A triangle of angles 90, 60 and 30 degrees along a straight line (as the prism of
    test_fc_seams): creases of 90, 120 and 150 degrees along its vertices' lines."""
    h = math.sqrt(3)
    pts = [V(0, 0, 0), V(1, 0, 0), V(0, h, 0)]
    triangle = Part.makePolygon(pts + pts[:1])
    path = Part.makeLine(V(0, 0, 0), V(0, 0, 30))
    shape, _ = build_shape(cone_spec(path, triangle, frame="RotationMinimizing"))
    creases = cap_creases(path) + [seams.line_crease("vertex at %.3g" % p.Length, (0, 0, 0), (0, 0, 1), [p.Length], length=30)
                                   for p in pts[1:]]
    creases.append(seams.line_crease("vertex at the origin", (0, 0, 0), (0, 0, 1), [0.0], length=30))
    report = seams.check_seams(shape, creases, SAMPLES)
    _report("triangle", report)
    got = sorted(round(math.degrees(c[3]), 6) for name, c in report.creases.items() if name.startswith("vertex"))
    assert got == [90.0, 120.0, 150.0]


def test_a_profile_vertex_is_a_crease_of_the_two_slopes():
    """A circle of radius 10 along 100 mm of Z scaled by a profile of two segments (1 -> 0.6 ->
    0.8 with a vertex at x = 0.5): two frustums, whose normals turn by atan(0.08) + atan(0.04)."""
    path = Part.makeLine(V(0, 0, 0), V(0, 0, 100))
    profile = Part.Wire([Part.makeLine(V(0, 1, 0), V(0.5, 0.6, 0)), Part.makeLine(V(0.5, 0.6, 0), V(1, 0.8, 0))])
    shape, _ = build_shape(cone_spec(path, Part.makeCircle(10.0), profile=profile))
    vertex = seams.plane_crease("profile vertex", (0, 0, 50), (0, 0, 1), length=2 * math.pi * 6)
    report = seams.check_seams(shape, cap_creases(path) + [vertex], SAMPLES)
    _report("profile vertex", report)
    assert abs(report.creases["profile vertex"][3] - (math.atan(0.08) + math.atan(0.04))) < 1e-6


def test_a_c1_join_is_smooth_under_a_constant_section_and_creased_under_a_changing_one():
    """Along a line and a tangent arc (radius 30) the exact cone is G1 at the joint only while
    the section keeps its size: a frustum's radius growing by k per mm tilts its normal by
    atan(k) on the line and atan(k / (1 - kappa x)) on the arc (x the offset towards the
    arc's centre), so the joint is a crease of the largest difference, at x = +-r."""
    path = line_arc_path()
    flat, _ = build_shape(cone_spec(path, Part.makeCircle(3.0)))
    _report("constant circle on line + arc", seams.check_seams(flat, cap_creases(path), SAMPLES))
    # profile y from 1 to 1.5 over the whole length L: r = 3 (1 + 0.5 s / L), k = 1.5 / L
    k = 1.5 / path.Length
    shape, _ = build_shape(cone_spec(path, Part.makeCircle(3.0), profile=[(0, 1), (1, 1.5)]))
    joint = seams.plane_crease("joint", (40, 0, 0), (1, 0, 0))
    report = seams.check_seams(shape, cap_creases(path) + [joint], SAMPLES)
    _report("growing circle on line + arc", report)
    r = 3.0 * (1 + 0.5 * 40 / path.Length)
    expected = max(abs(math.atan(k) - math.atan(k / (1 - x / 30.0))) for x in (r, -r))
    # (the seam's samples leave out its ends, one of which may sit at x = r: 2 pi / 101 off it,
    # the angle is 2e-3 lower)
    assert abs(report.creases["joint"][3] - expected) < 5e-3 * expected


# --- morphs and junctions ------------------------------------------------------------------

def test_a_square_to_circle_morph_is_creased_only_at_the_square_s_corners():
    path = Part.makeLine(V(0, 0, 0), V(0, 0, 80))
    square = rectangle(5.0, 5.0)
    shape, _ = build_shape(cone_spec(path, square, sections=[(1.0, Part.makeCircle(4.0))]))
    corners = seams.tube_crease("corners", [path], [lambda f: 5 * math.sqrt(2) * (1 - f) + 4 * f])
    creases = [seams.plane_crease("square cap", (0, 0, 0), (0, 0, 1), length=40),
               seams.plane_crease("round cap", (0, 0, 80), (0, 0, 1), length=2 * math.pi * 4), corners]
    report = seams.check_seams(shape, creases, SAMPLES)
    _report("square to circle", report)


def test_a_circle_to_ellipse_morph_along_a_3d_spline_is_smooth():
    path = bspline_path()
    shape, _ = build_shape(cone_spec(path, Part.makeCircle(2.0), frame="RotationMinimizing",
                                     sections=[(1.0, ellipse(3.0, 1.5))]))
    report = seams.check_seams(shape, cap_creases(path), SAMPLES)
    _report("circle to ellipse", report)


def test_a_junction_of_two_curved_cones_is_smooth(doc):
    import GenCone
    a = Part.BSplineCurve()
    a.interpolate([V(0, 0, 0), V(6, 3, 20), V(4, 7, 40), V(0, 5, 60)])
    b = Part.BSplineCurve()
    b.interpolate([V(0, 8, 100), V(8, 10, 120), V(16, 6, 140)])
    first = GenCone.make_cone(a.toShape(), Part.makeCircle(6.0), frame="RotationMinimizing", doc=doc)
    second = GenCone.make_cone(b.toShape(), ellipse(8.0, 5.0), frame="RotationMinimizing", profile=[(0, 1), (1, 0.7)],
                               doc=doc)
    junction = GenCone.make_junction(first, second)
    assert junction.Status == "OK"
    (p0, t0), _ = _ends(a.toShape())
    _, (p1, t1) = _ends(b.toShape())
    creases = [seams.plane_crease("start", p0, t0), seams.plane_crease("end", p1, t1)]
    report = seams.check_seams(junction.Shape, creases, SAMPLES)
    _report("junction", report)


@pytest.mark.parametrize("kind", ["circle", "ellipse"])
def test_a_ring_round_a_stadium_closes_smoothly_at_its_c1_start(kind):
    """A stadium (two lines, two half circles, tangent) starts at a line-arc joint: the ring
    is sampled in several faces (one between two joints), and where the last meets the first
    the exact cone is as G1 as at its other joints."""
    r = 20
    path = Part.Wire([Part.makeLine(V(0, 0, 0), V(60, 0, 0)),
                      Part.Arc(V(60, 0, 0), V(60 + r, r, 0), V(60, 2 * r, 0)).toShape(),
                      Part.makeLine(V(60, 2 * r, 0), V(0, 2 * r, 0)),
                      Part.Arc(V(0, 2 * r, 0), V(-r, r, 0), V(0, 0, 0)).toShape()])
    shape, geometry = build_shape(cone_spec(path, SECTIONS[kind](), frame="RotationMinimizing"))
    assert geometry.ring and len(geometry.segments) > 1
    report = seams.check_seams(shape, [], SAMPLES)
    _report("stadium ring %s" % kind, report)
