"""Frames along real trajectories in FreeCAD: sharp corners (Klok-Post), inflections, closed
loops in rotation-minimizing mode, the up-vector mode and orientation keys (thesis II.1,
III.2.2.1, III.2.4, VI)."""

import math

import FreeCAD
import Part
import pytest

import GenCone
from GenCone.occ import build_shape, cone_spec
from helpers import V, XZ, lateral_faces, sketch


def build(*args, **kwargs):
    return build_shape(cone_spec(*args, **kwargs))


def check_solid(shape):
    assert shape.ShapeType == "Solid" and shape.isValid()
    shape.check(True)


def rectangle(w, h):
    pts = [V(-w, -h, 0), V(w, -h, 0), V(w, h, 0), V(-w, h, 0)]
    return Part.makePolygon(pts + pts[:1])


def planarity(face, n=12):
    """Largest distance from points of the face to their best-fitting plane (SVD)."""
    import numpy as np

    u0, u1, v0, v1 = face.ParameterRange
    pts = np.array([tuple(face.valueAt(u0 + (u1 - u0) * i / (n - 1), v0 + (v1 - v0) * j / (n - 1)))
                    for i in range(n) for j in range(n)])
    centred = pts - pts.mean(axis=0)
    normal = np.linalg.svd(centred)[2][-1]
    return float(np.abs(centred @ normal).max())


POLYLINE = [V(0, 0, 0), V(0, 0, 50), V(40, 0, 80), V(40, 60, 80), V(90, 60, 40)]


@pytest.mark.parametrize("mode", ["Frenet", "RotationMinimizing"])
def test_polyline_with_sharp_corners_has_volume_area_times_length(mode):
    """Klok-Post miters: a constant section along a polyline makes a solid of volume A L
    (Pappus), every face of a polygonal section planar (thesis II.1.1)."""
    path = Part.makePolygon(POLYLINE)
    shape, _ = build(path, rectangle(5, 3), frame=mode)
    check_solid(shape)
    assert abs(shape.Volume / (60.0 * path.Length) - 1) < 1e-6
    for face in shape.Faces:
        assert planarity(face) < 1e-9
    circle, _ = build(path, Part.makeCircle(4.0), frame=mode, tolerance=1e-6)
    check_solid(circle)
    assert abs(circle.Volume / (math.pi * 16 * path.Length) - 1) < 1e-6


def test_sketch_with_sharp_corners(doc):
    """A sketch made of lines with sharp vertices, a square section: valid, volume A L."""
    pts = [V(0, 0, 0), V(0, 60, 0), V(50, 90, 0), V(110, 90, 0)]
    path = sketch(doc, "Zigzag", [Part.LineSegment(a, b) for a, b in zip(pts, pts[1:])], XZ)
    section = sketch(doc, "Square", [Part.LineSegment(a, b) for a, b in
                                     zip([V(-4, -4, 0), V(4, -4, 0), V(4, 4, 0), V(-4, 4, 0)],
                                         [V(4, -4, 0), V(4, 4, 0), V(-4, 4, 0), V(-4, -4, 0)])])
    cone = GenCone.make_cone(path, section, doc=doc)
    check_solid(cone.Shape)
    assert abs(cone.Shape.Volume / (64.0 * path.Shape.Length) - 1) < 1e-6


def test_corner_between_an_arc_and_a_line_gives_a_valid_solid(doc):
    """A sharp vertex where an arc meets a line: the sections of the arc are sheared onto the
    miter plane towards the vertex; the solid is valid and its volume close to A L."""
    arc = Part.Arc(V(0, 0, 0), V(20, 0, 8), V(40, 0, 0)).toShape()
    line = Part.makeLine(V(40, 0, 0), V(40, 0, -30))
    shape, _ = build(Part.Wire([arc, line]), Part.makeCircle(2.0))
    check_solid(shape)
    assert abs(shape.Volume / (math.pi * 4 * (arc.Length + 30)) - 1) < 1e-2


def s_curve():
    pts = [V(0, 0, 0), V(20, 15, 0), V(40, 0, 0), V(60, -15, 0), V(80, 0, 0)]
    curve = Part.BSplineCurve()
    curve.interpolate(pts)
    return curve.toShape()


def test_rectangle_never_flips_along_a_planar_s_curve():
    """The S-curve inflects: the Frenet normal flips there, the section does not (thesis
    III.2.4.2 sign parity). The rectangle's long axis (local y, the binormal: the plane normal
    here) keeps one side of the curve's plane at every one of 2001 samples along the cone."""
    import numpy as np
    from GenCone.core.cone import ConeSampler, prepare_section

    spec = cone_spec(s_curve(), rectangle(1, 4), frame="Frenet")
    shape, _ = build_shape(spec)
    check_solid(shape)
    sampler = ConeSampler(spec, prepare_section(spec.section, 1e-3))
    _, maps = sampler.placement(np.linspace(0, 1, 2001))
    long_axis_z = maps[:, 2, 1]  # z of the image of local y
    assert np.all(long_axis_z > 0.999) or np.all(long_axis_z < -0.999)
    frenet_z = []
    path = spec.trajectory
    d = path.evaluate(np.linspace(0, path.length, 2001), 2)
    frenet_z = np.cross(d[1], d[2])[:, 2]  # the Frenet binormal's side changes at the inflection
    assert frenet_z.min() < 0 < frenet_z.max()


def test_straight_curve_straight_sketch_is_one_continuous_tube(doc):
    """Line, tangent arc, line in one sketch: frames continuous at both joints, so the tube is
    valid and its volume is A L (Pappus for a circle centred on the path)."""
    line1 = Part.LineSegment(V(0, 0, 0), V(0, 40, 0))
    arc = Part.ArcOfCircle(Part.Circle(V(20, 40, 0), V(0, 0, -1), 20), 0, math.pi / 2)
    arc = Part.Arc(V(0, 40, 0), V(20 - 20 * math.cos(math.pi / 4), 40 + 20 * math.sin(math.pi / 4), 0), V(20, 60, 0))
    line2 = Part.LineSegment(V(20, 60, 0), V(70, 60, 0))
    path = sketch(doc, "Bend", [line1, arc, line2], XZ)
    cone = GenCone.make_cone(path, Part.makeCircle(3.0), tolerance=1e-6, doc=doc)
    check_solid(cone.Shape)
    assert abs(cone.Shape.Volume / (math.pi * 9 * path.Shape.Length) - 1) < 1e-6


def closed_knot():
    """A closed non-planar B-spline (once round, three times about a torus): its RMF does not
    close by itself."""
    pts = []
    for k in range(60):
        u = 2 * math.pi * k / 60
        r = 20 + 10 * math.cos(3 * u)
        pts.append(V(r * math.cos(u), r * math.sin(u), 10 * math.sin(3 * u)))
    curve = Part.BSplineCurve()
    curve.interpolate(pts, PeriodicFlag=True)
    return curve.toShape()


def test_closed_trajectory_in_rmf_mode_closes_into_a_ring():
    shape, geometry = build(closed_knot(), rectangle(1.5, 3), frame="RotationMinimizing")
    check_solid(shape)
    assert geometry.ring and geometry.start_cap == "none"
    assert not [f for f in shape.Faces if f.Surface.__class__.__name__ == "Plane"]
    assert abs(shape.Volume / (18.0 * closed_knot().Length) - 1) < 1e-3


def test_closed_rmf_kept_raw_does_not_close():
    with pytest.raises(GenCone.GenConeError, match="ends where it starts"):
        build(closed_knot(), rectangle(1.5, 3), frame="RotationMinimizing", spread_closing_twist=False)


def test_up_vector_mode_keeps_the_section_upright(doc):
    """A handrail: along a helix, FrameMode UpVector with up = +Z keeps the rectangle's long side
    (local y, the binormal) as vertical as the tangent allows."""
    helix = Part.makeHelix(40, 80, 30)
    cone = GenCone.make_cone(helix, rectangle(1, 4), frame="UpVector", up=(0, 0, 1), doc=doc)
    check_solid(cone.Shape)
    spec = cone_spec(helix, rectangle(1, 4), frame="UpVector", up=(0, 0, 1))
    from GenCone.core.frames import make_frames
    import numpy as np

    frames = make_frames(spec.trajectory, "UpVector", (0, 0, 1)).at(np.linspace(0, spec.trajectory.length, 50))
    slope = 40 / math.hypot(2 * math.pi * 30, 40)  # sin of the helix angle: the tangent's z
    np.testing.assert_allclose(frames[:, 2, 1], math.sqrt(1 - slope ** 2), atol=1e-6)


def test_orientation_key_tilts_the_end_section(doc):
    """A key of 30 degrees about N at the end of a straight cone: the end cap is tilted by 30
    degrees from the trajectory's normal plane."""
    axis = Part.makeLine(V(0, 0, 0), V(0, 0, 100))
    cone = GenCone.make_cone(axis, rectangle(5, 5), orientation=[(0, 0, 0, 0), (1, 30, 0, 0)], doc=doc)
    check_solid(cone.Shape)
    caps = [f for f in cone.Shape.Faces if f.Surface.__class__.__name__ == "Plane" and f.CenterOfMass.z > 50]
    assert len(caps) == 1
    normal = caps[0].Surface.Axis
    assert math.degrees(math.acos(abs(normal.z))) == pytest.approx(30.0, abs=1e-6)
    assert cone.OrientationKeys == ["0, 0, 0, 0", "1, 30, 0, 0"]


def test_keys_that_only_roll_a_circle_stay_in_the_document(doc):
    """The spec drops orientation keys that only turn a centred circle about the tangent (the
    tube is the same); the document keeps them, so a section changed later is still rolled."""
    axis = Part.makeLine(V(0, 0, 0), V(0, 0, 100))
    cone = GenCone.make_cone(axis, Part.makeCircle(3.0), orientation=[(0, 0, 0, 0), (1, 0, 0, 45)], doc=doc)
    assert cone.OrientationKeys == ["0, 0, 0, 0", "1, 0, 0, 45"]
    square = doc.addObject("Part::Feature", "Square")
    square.Shape = rectangle(5, 5)
    cone.Section = square
    doc.recompute()
    assert cone.Status == "OK"
    far = [v for v in cone.Shape.Vertexes if v.Point.z > 99]
    # the square turned by 45 degrees about the axis: its corners on the x and y axes
    assert min(abs(v.Point.x) for v in far) < 1e-6 and min(abs(v.Point.y) for v in far) < 1e-6


def test_old_objects_gain_the_new_frame_properties(doc):
    """A cone saved before the frames issue (schema 1: FrameMode Frenet/Fixed, no UpVector,
    SpreadClosingTwist, OrientationKeys) is migrated on restore and still recomputes."""
    cone = GenCone.make_cone(Part.makeLine(V(0, 0, 0), V(0, 0, 20)), Part.makeCircle(2.0), doc=doc)
    for name in ("UpVector", "SpreadClosingTwist", "OrientationKeys"):
        cone.removeProperty(name)
    cone.FrameMode = ["Frenet", "Fixed"]
    cone.FrameMode = "Fixed"
    cone.Schema = 1
    cone.Proxy.onDocumentRestored(cone)
    assert cone.getEnumerationsOfProperty("FrameMode") == ["Frenet", "RotationMinimizing", "Fixed", "UpVector"]
    from GenCone.objects.cone import SCHEMA

    assert cone.FrameMode == "Fixed" and cone.Schema == SCHEMA
    assert cone.UpVector == V(0, 0, 1) and cone.SpreadClosingTwist and cone.OrientationKeys == []
    cone.touch()
    doc.recompute()
    assert cone.Status == "OK"


def uniform_bspline(points):
    """A clamped uniform cubic B-spline edge through FreeCAD with the given poles."""
    n = len(points)
    curve = Part.BSplineCurve()
    curve.buildFromPolesMultsKnots([V(*p) for p in points], [4] + [1] * (n - 4) + [4],
                                   [float(k) for k in range(n - 2)], False, 3)
    return curve.toShape()


def test_tripled_control_point_is_mitred():
    """A tripled control point: straight runs on both sides and a corner (thesis III.2.4.3),
    carried across by Klok-Post: a valid solid whose tube has the right volume."""
    edge = uniform_bspline([(0, 0, 0), (0, 30, 0), (15, 60, 0), (45, 60, 0), (45, 60, 0), (45, 60, 0),
                            (75, 75, 15), (105, 60, 30)])
    shape, geometry = build(edge, Part.makeCircle(3.0))
    check_solid(shape)
    assert len(geometry.segments) >= 2
    assert abs(shape.Volume / (math.pi * 9 * edge.Length) - 1) < 1e-3


def test_doubled_control_point_keeps_a_smooth_tube():
    edge = uniform_bspline([(0, 0, 0), (30, 15, 0), (60, 0, 12), (60, 0, 12), (90, 18, 24), (120, 0, 30)])
    shape, _ = build(edge, rectangle(2, 4), frame="Frenet")
    check_solid(shape)
    assert abs(shape.Volume / (32.0 * edge.Length) - 1) < 1e-3
