"""Second and third profiles, section morphing and the junction of two cones, in FreeCAD
(thesis III.2.1-III.2.3)."""

import math

import FreeCAD
import Part
import pytest

import GenCone
from GenCone.core.errors import NonPlanarSectionError, ProfileError
from helpers import V, circle_sketch, lateral_faces, line_sketch, sketch


def check_solid(shape, tolerance=1e-3):
    """A valid solid by OCC's checks (BRepCheck, then the boolean check, which includes its
    self-intersection test). Where OCC's boolean check gives up (OperationAborted: OCC 7.8,
    FreeCAD 1.0, on the oval vase's face closing to its apex at some samplings; booleans with
    the solid still work) and finds nothing else, the fuzz's independent judge (FreeCAD's mesh
    kernel, no GenCone code) must find it valid."""
    assert shape.ShapeType == "Solid" and shape.isValid()
    try:
        shape.check(True)
    except ValueError as err:
        problems = [line for line in str(err).splitlines()[1:] if line.strip()]
        if not problems or any("OperationAborted" not in p for p in problems):
            raise
        import fuzz_judge

        verdict = fuzz_judge.judge(shape, tolerance)
        assert verdict.outcome == "valid-by-mesh" and verdict.test == "occ-gave-up", verdict


def square(half):
    pts = [V(-half, -half, 0), V(half, -half, 0), V(half, half, 0), V(-half, half, 0)]
    return Part.makePolygon(pts + pts[:1])


def test_ellipse_tube_volume(doc):
    """P1 = 1, P2 = 0.5 on a circle of radius 10 along 100 mm: an elliptic tube, V = pi r^2 0.5 L."""
    cone = GenCone.make_cone(line_sketch(doc), circle_sketch(doc), profile2=0.5, tolerance=1e-6, doc=doc)
    check_solid(cone.Shape)
    assert abs(cone.Shape.Volume / (math.pi * 100 * 0.5 * 100) - 1) < 1e-6
    assert cone.Profile2Mode == "Scale" and cone.Profile2Scale == 0.5


def test_second_profile_points_make_an_oval_vase(doc):
    vase = [(0, 0.55), (0.15, 0.75), (0.4, 1.0), (0.7, 0.65), (0.88, 0.6), (0.96, 0.68), (0.985, 0.64),
            (0.95, 0.58), (0.85, 0.53), (0.68, 0.57), (0.4, 0.9), (0.2, 0.62), (0.11, 0.35), (0.1, 0)]
    oval = [(x, 0.6 * y) for x, y in vase]
    cone = GenCone.make_cone(line_sketch(doc, 160), circle_sketch(doc, 45), profile=vase, profile2=oval, doc=doc)
    check_solid(cone.Shape)
    # every horizontal cut is made of ellipses with semi-axes in the ratio 1 : 0.6
    for wire in cone.Shape.slice(V(0, 0, 1), 0.4 * 160):
        pts = [e.valueAt(e.FirstParameter + (e.LastParameter - e.FirstParameter) * k / 2000) for e in wire.Edges
               for k in range(2001)]
        width = max(p.x for p in pts) - min(p.x for p in pts)
        depth = max(p.y for p in pts) - min(p.y for p in pts)
        assert depth / width == pytest.approx(0.6, abs=2e-4)


def test_second_profile_points_at_other_abscissas_give_the_exact_volume(doc):
    """P1 = 1 and a second profile through (0.3, 0.8), a point the first profile does not have
    (thesis III.2.1.2 inserts it; GenCone reads P2 at the same abscissa): a circle of radius 10
    along 100 mm sweeps V = pi r^2 L * integral of P2 dx, the integral taken on P2's own curve."""
    import numpy as np
    from GenCone.core.laws import PointsProfile

    p2 = [(0, 0.5), (0.3, 0.8), (1, 0.5)]
    cone = GenCone.make_cone(line_sketch(doc), circle_sketch(doc), profile=[(0, 1), (1, 1)], profile2=p2,
                             tolerance=1e-5, doc=doc)
    check_solid(cone.Shape)
    q = np.linspace(0, 1, 200001)
    x, y = PointsProfile(p2).evaluate(q)
    integral = float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))
    expected = math.pi * 100 * 100 * integral
    assert abs(cone.Shape.Volume - expected) <= cone.Shape.Area * cone.ErrorBound.Value + 1e-9 * expected
    # the inserted point is honoured: the cut at x = 0.3 is an ellipse of semi-axes 10 and 8
    wire = cone.Shape.slice(V(0, 0, 1), 30.0)[0]
    pts = [e.valueAt(e.FirstParameter + (e.LastParameter - e.FirstParameter) * k / 400) for e in wire.Edges for k in range(401)]
    assert max(p.y for p in pts) == pytest.approx(8.0, abs=1e-4)
    assert max(p.x for p in pts) == pytest.approx(10.0, abs=1e-4)


@pytest.mark.parametrize("profile2, words", [
    ([(0.05, 1), (1, 1)], "must start at the same abscissa as the profile"),
    ([(0, 1), (1.0 - 1e-3, 0.5)], "must end at the same abscissa as the profile (thesis III.2.1.1): x=1 there, not x=0.999"),
    ([(0, 1), (0.7, 1), (0.5, 1), (1, 1)], "turns back (vertical tangent or cusp) at x=0.7"),
])
def test_second_profile_breaking_a_rule_is_refused(doc, profile2, words):
    with pytest.raises(ProfileError) as info:
        GenCone.make_cone(line_sketch(doc), circle_sketch(doc), profile=[(0, 1), (1, 0.5)], profile2=profile2, doc=doc)
    assert words in str(info.value)
    assert not [o for o in doc.Objects if o.TypeId == "Part::FeaturePython"]


def test_second_profile_sketch_turning_back_elsewhere_is_refused(doc):
    """A non-monotone profile sketch whose second profile turns back at another abscissa: the
    error names both abscissas."""
    main = sketch(doc, "Main", [Part.LineSegment(V(0, 1, 0), V(0.9, 0.8, 0)), Part.LineSegment(V(0.9, 0.8, 0), V(0.5, 0.2, 0))])
    other = sketch(doc, "Other", [Part.LineSegment(V(0, 0.6, 0), V(0.8, 0.5, 0)), Part.LineSegment(V(0.8, 0.5, 0), V(0.5, 0.1, 0))])
    with pytest.raises(ProfileError, match="turns back at x=0.9 but the profile 2 at x=0.8"):
        GenCone.make_cone(line_sketch(doc), circle_sketch(doc), profile=main, profile2=other, doc=doc)


def wavy_section():
    pts = [V(10 * math.cos(a), 10 * math.sin(a), 2 * math.cos(2 * a)) for a in (2 * math.pi * k / 32 for k in range(32))]
    curve = Part.BSplineCurve()
    curve.interpolate(pts, PeriodicFlag=True)
    return curve.toShape()


def test_third_profile_sweeps_a_3d_section(doc):
    axis = Part.makeLine(V(0, 0, 0), V(0, 0, 120))
    with pytest.raises(NonPlanarSectionError, match="third profile"):
        GenCone.make_cone(axis, wavy_section(), doc=doc)
    cone = GenCone.make_cone(axis, wavy_section(), profile3=[(0, 1), (1, 0.25)], doc=doc)
    check_solid(cone.Shape)
    assert cone.Profile3Mode == "Points"
    # the section's out-of-plane wave (4 mm high) is scaled by the third profile: 4 at the start,
    # 1 at the end; measured on the free edges of the lateral face's two ends
    lateral = max(cone.Shape.Faces, key=lambda f: f.Area).Surface  # v runs along the cone
    u0, u1, v0, v1 = lateral.bounds()
    for v, height in ((v0, 4.0), (v1, 1.0)):
        zs = [lateral.value(u0 + (u1 - u0) * k / 200, v).z for k in range(201)]
        assert max(zs) - min(zs) == pytest.approx(height, abs=5e-3)


def test_morph_square_to_circle(doc):
    """The start cap is the square, the end cap the circle (every end point at the radius within
    Tolerance), the surface valid and not self-intersecting, and the corner tracks turn
    monotonically about the axis (no twist)."""
    axis = line_sketch(doc, 100.0)
    start = sketch(doc, "Square", [Part.LineSegment(a, b) for a, b in
                                   zip([V(-10, -10, 0), V(10, -10, 0), V(10, 10, 0), V(-10, 10, 0)],
                                       [V(10, -10, 0), V(10, 10, 0), V(-10, 10, 0), V(-10, -10, 0)])])
    end = circle_sketch(doc, 12.0, "Circle")
    cone = GenCone.make_cone(axis, start, sections=[(1.0, end)], doc=doc)
    check_solid(cone.Shape)
    caps = sorted((f for f in cone.Shape.Faces if f.Surface.__class__.__name__ == "Plane"), key=lambda f: f.CenterOfMass.z)
    assert len(caps) == 2
    assert caps[0].Area == pytest.approx(400.0, rel=1e-12)
    for edge in caps[1].Edges:
        for k in range(21):
            p = edge.valueAt(edge.FirstParameter + (edge.LastParameter - edge.FirstParameter) * k / 20)
            assert abs(math.hypot(p.x, p.y) - 12.0) <= cone.Tolerance.Value
    longitudinal = [e for e in cone.Shape.Edges if e.BoundBox.ZLength > 99]
    assert len(longitudinal) == 4
    for edge in longitudinal:
        angles = []
        for k in range(41):
            p = edge.valueAt(edge.FirstParameter + (edge.LastParameter - edge.FirstParameter) * k / 40)
            angles.append((p.z, math.atan2(p.y, p.x)))
        angles.sort()
        steps = [b[1] - a[1] for a, b in zip(angles, angles[1:])]
        assert all(s >= -1e-9 for s in steps) or all(s <= 1e-9 for s in steps)
    assert list(cone.SectionPositions) == [1.0] and cone.Sections == [end]


def test_morph_circle_to_star_and_rectangle_to_ellipse_with_twist(doc):
    axis = Part.makeLine(V(0, 0, 0), V(0, 0, 120))
    star = []
    for k in range(10):
        r, a = (14 if k % 2 == 0 else 6), 2 * math.pi * k / 10
        star.append(V(r * math.cos(a), r * math.sin(a), 0))
    to_star = GenCone.make_cone(axis, Part.makeCircle(10.0), sections=[(1.0, Part.makePolygon(star + star[:1]))], doc=doc)
    check_solid(to_star.Shape)
    rect = Part.makePolygon([V(-15, -5, 0), V(15, -5, 0), V(15, 5, 0), V(-15, 5, 0), V(-15, -5, 0)])
    ellipse = Part.Ellipse(V(0, 0, 0), 12, 6).toShape()
    twisted = GenCone.make_cone(axis, rect, sections=[(1.0, ellipse)], twist=90, doc=doc)
    check_solid(twisted.Shape)


def test_morph_through_an_intermediate_section(doc):
    """Three key sections: square at p=0, circle at p=0.5, smaller square at p=1: faces split at
    the middle key and the middle section is the circle."""
    axis = Part.makeLine(V(0, 0, 0), V(0, 0, 100))
    cone = GenCone.make_cone(axis, square(10), sections=[(0.5, Part.makeCircle(11.0)), (1.0, square(6))], doc=doc)
    check_solid(cone.Shape)
    mid = cone.Shape.slice(V(0, 0, 1), 50.0)
    for wire in mid:
        for edge in wire.Edges:
            p = edge.valueAt(0.5 * (edge.FirstParameter + edge.LastParameter))
            assert abs(math.hypot(p.x, p.y) - 11.0) < 1e-3


def test_junction_of_two_cones(doc):
    """One C2 surface joins the end of the first cone to the start of the second (thesis
    III.2.3.1): one lateral surface, second derivatives continuous across the former boundary, a valid
    solid; both cones become the junction's children."""
    first = GenCone.make_cone(Part.makeLine(V(0, 0, 0), V(0, 0, 50)), Part.makeCircle(5.0), doc=doc)
    second = GenCone.make_cone(Part.makeLine(V(20, 0, 80), V(40, 0, 130)), Part.makeCircle(5.0),
                               profile=[(0, 1), (1, 0.6)], doc=doc)
    junction = GenCone.make_junction(first, second, method="Concatenation")
    assert junction.Status == "OK"
    shape = junction.Shape
    check_solid(shape)
    faces = lateral_faces(shape)
    # one surface (cut into faces OCC integrates exactly, see GenCone.occ.build), v along the cone
    assert len({(f.Surface.NbUPoles, f.Surface.NbVPoles, tuple(f.Surface.getVKnots())) for f in faces}) == 1
    surface = faces[0].Surface
    knots = surface.getVKnots()
    worst, largest = 0.0, 0.0
    u0, u1 = surface.bounds()[:2]
    for v in knots[1:-1]:
        for u in (u0 + 0.1 * (u1 - u0), u0 + 0.6 * (u1 - u0)):
            left = surface.getDN(u, v - 1e-7, 0, 2)
            right = surface.getDN(u, v + 1e-7, 0, 2)
            worst = max(worst, (left - right).Length)
            largest = max(largest, left.Length)
    # against the largest second derivative: on the straight pipes it is ~0 (the surface stays
    # on the cones), where a ratio at the point would be rounding over rounding
    assert worst < 1e-4 * largest
    assert junction.First == first and junction.Second == second


def test_old_objects_gain_the_sweep_rule_properties(doc):
    """A cone saved before the sweep rules (schema 2) is migrated on restore: a second profile
    the same as the first, no third profile, no morph; it still recomputes the same."""
    from GenCone.objects.cone import SCHEMA

    cone = GenCone.make_cone(Part.makeLine(V(0, 0, 0), V(0, 0, 20)), Part.makeCircle(2.0), doc=doc)
    volume = cone.Shape.Volume
    names = ["Profile2Mode", "Profile2", "Profile2Points", "Profile2Scale", "Profile3Mode", "Profile3",
             "Profile3Points", "Profile3Scale", "Sections", "SectionPositions"]
    for name in names:
        cone.removeProperty(name)
    cone.Schema = 2
    cone.Proxy.onDocumentRestored(cone)
    assert all(name in cone.PropertiesList for name in names) and cone.Schema == SCHEMA
    assert cone.Profile2Mode == "Same as profile" and cone.Profile3Mode == "None" and cone.Sections == []
    cone.touch()
    doc.recompute()
    assert cone.Status == "OK" and cone.Shape.Volume == pytest.approx(volume, rel=1e-12)


def test_sections_without_positions_are_refused(doc):
    cone = GenCone.make_cone(Part.makeLine(V(0, 0, 0), V(0, 0, 20)), Part.makeCircle(2.0), doc=doc)
    good = cone.Shape.Volume
    extra = doc.addObject("Part::Feature", "Extra")
    extra.Shape = Part.makeCircle(1.0)
    cone.Sections = [extra]
    doc.recompute()
    assert "SectionPositions" in cone.Status and cone.Shape.Volume == pytest.approx(good)
    cone.SectionPositions = [1.0]
    doc.recompute()
    assert cone.Status == "OK" and cone.Shape.Volume < good


def c2_square_wire(half=4.0):
    """A periodic cubic Part B-spline with every corner of a square tripled: C2 in its
    parameter, geometrically the square (thesis III.2.3.2.2, a section "C2 but not G2")."""
    corners = [V(half, half, 0), V(-half, half, 0), V(-half, -half, 0), V(half, -half, 0)]
    poles = [c for c in corners for _ in range(3)]
    curve = Part.BSplineCurve()
    curve.buildFromPolesMultsKnots(poles, [1] * (len(poles) + 1), list(range(len(poles) + 1)), True, 3)
    return Part.Wire(curve.toShape())


def test_a_c2_section_that_is_not_g2_gets_its_corners(doc):
    """Swept plainly, the tripled control points become edges of the solid (four planar
    sides, volume A L exactly); morphed from a circle, the end cap is the square."""
    line = Part.makeLine(V(0, 0, 0), V(0, 0, 60))
    plain = GenCone.make_cone(line, c2_square_wire(), doc=doc)
    assert plain.Shape.isValid() and plain.Shape.Volume == pytest.approx(64.0 * 60.0, rel=1e-9)
    sides = [f for f in plain.Shape.Faces if abs(f.normalAt(0.5, 0.5).z) < 1e-9]
    assert sum(f.Area for f in sides) == pytest.approx(32.0 * 60.0, rel=1e-9)
    for face in sides:  # every side is flat: its normal is the same everywhere
        u0, u1, v0, v1 = face.ParameterRange
        normals = [face.normalAt(u0 + (u1 - u0) * a, v0 + (v1 - v0) * b) for a in (0.1, 0.5, 0.9) for b in (0.1, 0.9)]
        assert max((n - normals[0]).Length for n in normals) < 1e-9
    morph = GenCone.make_cone(line, Part.Wire(Part.makeCircle(5.0)), sections=[(1.0, c2_square_wire())], doc=doc)
    assert morph.Shape.isValid()
    top = [f for f in morph.Shape.Faces if abs(f.CenterOfMass.z - 60.0) < 1e-6]
    assert len(top) == 1 and top[0].Area == pytest.approx(64.0, rel=1e-9)
    assert {(round(v.X, 6), round(v.Y, 6)) for v in top[0].Vertexes} >= {(4.0, 4.0), (-4.0, 4.0), (-4.0, -4.0), (4.0, -4.0)}


def test_old_objects_gain_the_angular_tolerance(doc):
    """A cone saved before AngularTolerance (schema 4) gets it (1e-4 rad) and AngleErrorBound
    on restore, and recomputes with normals within it."""
    from GenCone.objects.cone import SCHEMA

    cone = GenCone.make_cone(Part.makeLine(V(0, 0, 0), V(0, 0, 20)), Part.makeCircle(2.0), doc=doc)
    for name in ("AngularTolerance", "AngleErrorBound"):
        cone.removeProperty(name)
    cone.Schema = 4
    cone.Proxy.onDocumentRestored(cone)
    assert cone.Schema == SCHEMA and cone.AngularTolerance == 1e-4
    cone.touch()
    doc.recompute()
    assert cone.Status == "OK" and 0 < cone.AngleErrorBound <= 1e-4
