"""Shapes built through FreeCAD and OCC, measured against analytic truth.

Volumes come from OCC (Shape.Volume); GenCone's faces are polynomial B-splines, on which OCC's
integration is accurate (it is not on rational faces: OCC's own rational cylinder from
toNurbs() measures 0.9 % off), so the analytic figures below test the geometry itself.
"""

import math

import numpy as np

import FreeCAD
import Part
import pytest

import GenCone
from GenCone.occ import build_shape, cone_spec
from GenCone.occ import build as build_module
import seams
from helpers import (V, circle_sketch, distance_to_curve, frustum_volume, lateral_faces, line_sketch,
                     square_wire, surface_samples)


def build(*args, **kwargs):
    shape, geometry = build_shape(cone_spec(*args, **kwargs))
    return shape, geometry


def check_solid(shape):
    assert shape.ShapeType == "Solid"
    assert shape.isValid()
    shape.check(True)  # OCC's BOP check raises on any fault (C0 faces, self-intersection, ...)


def test_frustum_volume_matches_analytic_value(doc):
    """Linear profile 1 -> 0.5 on a circle of radius 10 along 100 mm: a frustum (1e-6 relative)."""
    axis, section = line_sketch(doc, 100.0), circle_sketch(doc, 10.0)
    cone = GenCone.make_cone(axis, section, profile=[(0, 1), (1, 0.5)], tolerance=1e-6, doc=doc)
    check_solid(cone.Shape)
    expected = frustum_volume(100.0, 10.0, 5.0)
    assert abs(cone.Shape.Volume / expected - 1) < 1e-6


def test_frustum_at_default_tolerance_stays_within_its_error_bound(doc):
    """At Tolerance=1 um the volume error is bounded by lateral area x ErrorBound."""
    cone = GenCone.make_cone(line_sketch(doc), circle_sketch(doc), profile=[(0, 1), (1, 0.5)], doc=doc)
    area = sum(f.Area for f in lateral_faces(cone.Shape))
    expected = frustum_volume(100.0, 10.0, 5.0)
    assert cone.ErrorBound.Value <= cone.Tolerance.Value
    assert abs(cone.Shape.Volume - expected) <= area * cone.ErrorBound.Value


@pytest.mark.parametrize("tolerance", [1e-3, 1e-6])
def test_ring_on_a_circle_has_the_torus_volume(tolerance):
    """A circle r=5 swept around a circle R=30 closes into a ring: V = 2 pi^2 R r^2 (Pappus)."""
    shape, geometry = build(Part.makeCircle(30.0), Part.makeCircle(5.0), tolerance=tolerance)
    check_solid(shape)
    assert geometry.ring and geometry.start_cap == geometry.end_cap == "none"
    assert not [f for f in shape.Faces if f.Surface.__class__.__name__ == "Plane"]
    expected = 2 * math.pi ** 2 * 30.0 * 25.0
    area = sum(f.Area for f in shape.Faces)
    assert abs(shape.Volume - expected) <= area * tolerance


def spine_3d():
    """A non-planar B-spline without straight parts or inflections (a widening helix)."""
    pts = [V((30 + 2 * k) * math.cos(0.6 * k), (30 + 2 * k) * math.sin(0.6 * k), 6.0 * k) for k in range(9)]
    curve = Part.BSplineCurve()
    curve.interpolate(pts)
    return curve.toShape()


@pytest.mark.parametrize("tolerance", [1e-3, 1e-4])
def test_tube_along_3d_bspline_stays_at_radius_within_tolerance(tolerance):
    """Every surface sample of a tube of radius 3 lies at distance 3 from the spine, within Tolerance."""
    spine = spine_3d()
    shape, geometry = build(spine, Part.makeCircle(3.0), tolerance=tolerance)
    check_solid(shape)
    worst = 0.0
    for face in lateral_faces(shape):
        for p in surface_samples(face, 40):
            worst = max(worst, abs(distance_to_curve(spine, p) - 3.0))
    print("tube error %.3g mm at Tolerance %g mm (bound %.3g)" % (worst, tolerance, geometry.error_bound))
    assert worst <= tolerance
    assert geometry.error_bound <= tolerance


def test_round_tube_is_one_c1_surface_cut_into_faces_that_share_their_edges():
    """The tube along the cubic spine is one surface joined C1 at the spine's 7 knots (see
    tests/core/test_round_tube.py), handed out as faces cut at those knots (and into faces OCC integrates exactly): every face lies
    on that one C1 surface (OCC's BOP check rejects C0 ones), every cut edge is held by the
    two faces on either side of it (nothing was left to sew), and the tube is where it should
    be: samples at radius 3 from the spine, area 2 pi r L."""
    spine = spine_3d()
    shape, geometry = build(spine, Part.makeCircle(3.0), tolerance=1e-5)
    check_solid(shape)
    assert len(geometry.patches) == 1
    lateral = lateral_faces(shape)
    # cut at the 7 C1 knots, and each of the 8 stretches into faces of at most 61 // 3 = 20 knot
    # spans (61 Gauss points, 3 a span: GenCone.occ.build's face-size rule)
    knots, mults = np.unique(np.round(geometry.patches[0].u_knots, 12), return_counts=True)
    joins = [0] + [i for i in range(1, len(knots) - 1) if mults[i] > 1] + [len(knots) - 1]
    assert len(joins) == 9
    stretches = np.diff(joins)
    most = 61 // build_module.POINTS_PER_SPAN
    assert most == 20
    assert len(lateral) == sum(-(-n // most) for n in stretches)
    assert {f.Surface.Continuity for f in lateral} == {"C1"}
    assert len({(f.Surface.NbUPoles, f.Surface.NbVPoles) for f in lateral}) == 1
    for face in lateral:
        v0, v1 = face.ParameterRange[2:]
        assert sum(1 for k in face.Surface.getVKnots() if v0 < k <= v1 + 1e-12) <= most
    cuts = [e for e in shape.Edges if len(shape.ancestorsOfType(e, Part.Face)) == 2
            and all(f.Surface.__class__.__name__ == "BSplineSurface" for f in shape.ancestorsOfType(e, Part.Face))
            and e.isClosed() and not any(e.isSeam(f) for f in shape.ancestorsOfType(e, Part.Face))]
    assert len(cuts) == len(lateral) - 1
    for face in lateral:
        assert face.isValid()
        for e in face.Edges:  # a cut or a cap's edge is in two faces, a seam twice in its own
            holders = shape.ancestorsOfType(e, Part.Face)
            assert len(holders) == 2 or (len(holders) == 1 and e.isSeam(face))
    worst = max(abs(distance_to_curve(spine, p) - 3.0) for f in lateral for p in surface_samples(f, 12))
    assert worst <= 1e-5
    # the radius is within the tolerance, so the area within tolerance / r relative
    assert abs(sum(f.Area for f in lateral) / (2 * math.pi * 3.0 * spine.Length) - 1) < 1e-5 / 3.0


def test_tube_area_is_circumference_times_length():
    """Weyl's tube formula: a tube of radius r around a curve of length L has area 2 pi r L.

    Its volume pi r^2 L is checked too: it depends on GenCone cutting long faces, without which
    OCC's volume integration over this spiral is only good to 1e-4 relative.
    """
    spine = spine_3d()
    shape, _ = build(spine, Part.makeCircle(3.0), tolerance=1e-6)
    expected = 2 * math.pi * 3.0 * spine.Length
    assert abs(sum(f.Area for f in lateral_faces(shape)) / expected - 1) < 1e-7
    assert abs(shape.Volume / (math.pi * 9.0 * spine.Length) - 1) < 1e-6


# the profile of a vase: the section climbs to the rim (x ~ 1) and comes back down inside
VASE = [(0, 0.55), (0.15, 0.75), (0.4, 1.0), (0.7, 0.65), (0.88, 0.6), (0.96, 0.68), (0.985, 0.64),
        (0.95, 0.58), (0.85, 0.53), (0.68, 0.57), (0.4, 0.9), (0.2, 0.62), (0.11, 0.35), (0.1, 0)]


def profile_volume(points, length, radius, n=20000):
    """pi r^2 L times the integral of y^2 dx along the profile (region between walls, Pappus)."""
    from GenCone.core.laws import PointsProfile

    law = PointsProfile(points)
    import numpy as np

    p = np.linspace(0.0, 1.0, n + 1)
    x, y = law.evaluate(p)
    integral = np.sum(0.5 * (y[1:] ** 2 + y[:-1] ** 2) * np.diff(x))
    return math.pi * radius ** 2 * length * integral


def test_non_monotone_profile_gives_a_valid_hollow_solid(doc):
    """A profile going up and back down (thesis III.1.2.2): one valid solid, with a cavity."""
    cone = GenCone.make_cone(line_sketch(doc, 160.0), circle_sketch(doc, 45.0), profile=VASE, doc=doc)
    shape = cone.Shape
    check_solid(shape)
    expected = profile_volume(VASE, 160.0, 45.0)
    area = sum(f.Area for f in lateral_faces(shape))
    assert abs(shape.Volume - expected) <= area * cone.ErrorBound.Value
    # the cavity: a point on the axis above the inner bottom (x = 0.1) is outside the solid
    assert not shape.isInside(V(0, 0, 0.5 * 160.0), 1e-6, True)
    assert shape.isInside(V(0, 0, 0.05 * 160.0), 1e-6, True)


def test_twist_of_90_degrees_turns_the_end_section_by_90_degrees():
    """Each longitudinal edge of a twisted square bar (the corners' tracks, in as many pieces as
    the faces are cut along the bar) starts where its start corner turned by the twist at its
    height, and ends where it turned by the twist at its end: 90 degrees at the far end."""
    shape, geometry = build(Part.makeLine(V(0, 0, 0), V(0, 0, 80)), square_wire(10.0), twist=90)
    check_solid(shape)
    longitudinal = [e for e in shape.Edges if abs(e.Vertexes[0].Z - e.Vertexes[-1].Z) > 1]
    corners = [V(10, 10, 0), V(-10, 10, 0), V(-10, -10, 0), V(10, -10, 0)]
    reached = set()
    for e in longitudinal:
        ends = sorted((e.Vertexes[0].Point, e.Vertexes[-1].Point), key=lambda p: p.z)
        corner = []
        for point in ends:  # the start corner this point is on, turned back by the twist at its height
            back = FreeCAD.Rotation(V(0, 0, 1), -90 * point.z / 80).multVec(V(point.x, point.y, 0))
            corner.append(min(range(4), key=lambda k: (corners[k] - back).Length))
            assert (corners[corner[-1]] - back).Length < 1e-9
        assert corner[0] == corner[1]
        reached.update((corner[0], round(p.z, 9)) for p in ends)
    assert {(k, 0.0) for k in range(4)} | {(k, 80.0) for k in range(4)} <= reached
    # a twisted prism keeps its cross-section area: V = A L (Cavalieri)
    area = sum(f.Area for f in lateral_faces(shape))
    assert abs(shape.Volume - 400.0 * 80.0) <= area * geometry.error_bound


def test_profile_reaching_zero_closes_the_cone_to_a_point():
    shape, geometry = build(Part.makeLine(V(0, 0, 0), V(0, 0, 60)), Part.makeCircle(10.0),
                            profile=[(0, 1), (1, 0)], tolerance=1e-6)
    check_solid(shape)
    assert geometry.end_cap == "point" and geometry.start_cap == "planar"
    assert len([f for f in shape.Faces if f.Surface.__class__.__name__ == "Plane"]) == 1
    assert abs(shape.Volume / (math.pi * 100 * 60 / 3) - 1) < 1e-6


def test_profile_sketch_with_a_corner_splits_the_surface(doc):
    """A profile drawn as two lines: two rings of faces meeting at the crease, C0 there only."""
    profile = doc.addObject("Sketcher::SketchObject", "Profile")
    profile.addGeometry(Part.LineSegment(V(0, 1, 0), V(0.5, 1, 0)))
    profile.addGeometry(Part.LineSegment(V(0.5, 1, 0), V(1, 0.5, 0)))
    doc.recompute()
    cone = GenCone.make_cone(line_sketch(doc, 100.0), circle_sketch(doc, 10.0), profile=profile,
                             tolerance=1e-6, doc=doc)
    check_solid(cone.Shape)
    # two surfaces (the faces each is cut into for OCC's integration share it), meeting at z = 50
    lateral = lateral_faces(cone.Shape)
    assert len({(f.Surface.NbVPoles, tuple(f.Surface.getVKnots())) for f in lateral}) == 2
    assert all(f.BoundBox.ZMax <= 50 + 1e-6 or f.BoundBox.ZMin >= 50 - 1e-6 for f in lateral)
    expected = math.pi * 100 * 50 + frustum_volume(50.0, 10.0, 5.0)
    assert abs(cone.Shape.Volume / expected - 1) < 1e-6


def test_open_section_or_solid_false_gives_a_shell():
    arc = Part.ArcOfCircle(Part.Circle(V(0, 0, 0), V(0, 0, 1), 10), 0, math.pi).toShape()
    shape, geometry = build(Part.makeLine(V(0, 0, 0), V(0, 0, 50)), arc, solid=False)
    assert shape.ShapeType in ("Face", "Shell") and shape.isValid()
    assert abs(shape.Area - math.pi * 10 * 50) < 1e-2
    closed, _ = build(Part.makeLine(V(0, 0, 0), V(0, 0, 50)), Part.makeCircle(10.0), solid=False)
    assert closed.ShapeType in ("Face", "Shell") and not closed.Solids


def test_fixed_frame_keeps_sections_parallel():
    """FrameMode Fixed: along a quarter arc every section stays in the first section's plane
    orientation, so the end cap is parallel to the start cap."""
    arc = Part.ArcOfCircle(Part.Circle(V(0, 0, 0), V(0, 0, 1), 50), 0, math.pi / 2).toShape()
    shape, _ = build(arc, Part.makeCircle(5.0), frame="Fixed")
    check_solid(shape)
    caps = [f for f in shape.Faces if f.Surface.__class__.__name__ == "Plane"]
    assert len(caps) == 2
    n0, n1 = (c.Surface.Axis for c in caps)
    assert abs(abs(n0.dot(n1)) - 1) < 1e-9


def test_multi_edge_tangent_trajectory_is_one_smooth_tube():
    """Line + tangent arc + line as one wire: faces split at the joints, no gap (valid solid)."""
    wire = Part.Wire([
        Part.makeLine(V(0, 0, 0), V(0, 0, 40)),
        Part.Arc(V(0, 0, 40), V(30 - 30 * math.sqrt(0.5), 0, 40 + 30 * math.sqrt(0.5)), V(30, 0, 70)).toShape(),
        Part.makeLine(V(30, 0, 70), V(70, 0, 70)),
    ])
    shape, geometry = build(wire, Part.makeCircle(4.0), tolerance=1e-5)
    check_solid(shape)
    assert len(geometry.segments) == 3
    expected = math.pi * 16 * wire.Length
    assert abs(shape.Volume / expected - 1) < 1e-5


def _sewn_as_before(geometry, monkeypatch):
    """The solid of ``geometry`` as every cone is made when its faces cannot share their edges:
    cut and sewn (the tube path, ``_round_patches``, turned off)."""
    with monkeypatch.context() as patch:
        patch.setattr(build_module, "_round_patches", lambda geometry: None)
        return build_module.cone_shape(geometry)


def _no_cutting_for_the_sewing(monkeypatch):
    def unexpected(*args, **kwargs):
        raise AssertionError("the faces were cut to be sewn")

    monkeypatch.setattr(build_module, "_faces", unexpected)


def test_a_tube_of_several_stretches_shares_its_edges_within_each(monkeypatch):
    """Line + tangent arc + line: three stretches along the cone (the curvature jumps at the
    joints), each one surface whose faces share their edges; only the two joints are left to
    the sewing, not every face (the general path, which cuts the faces and sews them all, is
    not taken). The same valid solid as sewn: faces, volume, OCC's boolean check."""
    wire = Part.Wire([
        Part.makeLine(V(0, 0, 0), V(0, 0, 40)),
        Part.Arc(V(0, 0, 40), V(30 - 30 * math.sqrt(0.5), 0, 40 + 30 * math.sqrt(0.5)), V(30, 0, 70)).toShape(),
        Part.makeLine(V(30, 0, 70), V(70, 0, 70)),
    ])
    _, geometry = build(wire, Part.makeCircle(4.0), tolerance=1e-5)
    assert len(geometry.patches) == 3
    sewn = _sewn_as_before(geometry, monkeypatch)
    _no_cutting_for_the_sewing(monkeypatch)
    shape = build_module.cone_shape(geometry)
    check_solid(shape)
    assert len(shape.Faces) == len(sewn.Faces) and len(shape.Edges) == len(sewn.Edges)
    assert abs(shape.Volume - sewn.Volume) < 1e-8 * sewn.Volume  # (OCC integrates the caps a little apart)
    assert abs(shape.Volume / (math.pi * 16 * wire.Length) - 1) < 1e-6


def test_a_long_tube_lies_on_segments_of_its_surface(monkeypatch):
    """An 8-turn helix: its 24 lateral faces along one surface lie on segments of it of at most
    CHUNK_FACES faces (exact copies of its parts: a face and its check cost in proportion to
    the surface's size), which share their edges within each segment and are sewn where they
    meet. A valid solid, Pappus' volume, and its seams (the segments' joints among them) G1."""
    spine = Part.makeHelix(12.0, 96.0, 20.0).Edges[0]
    _, geometry = build(spine, Part.makeCircle(2.0))
    assert len(geometry.patches) == 1
    whole = build_module.patch_surface(geometry.patches[0]).NbVPoles
    sewn = _sewn_as_before(geometry, monkeypatch)
    _no_cutting_for_the_sewing(monkeypatch)
    shape = build_module.cone_shape(geometry)
    check_solid(shape)
    lateral = lateral_faces(shape)
    groups = {}
    for face in lateral:
        groups.setdefault(tuple(round(b, 9) for b in face.Surface.bounds()), []).append(face)
    assert len(lateral) == 24 and len(groups) == 2
    assert all(len(faces) <= build_module.CHUNK_FACES for faces in groups.values())
    assert max(f.Surface.NbVPoles for f in lateral) < 0.6 * whole
    assert abs(shape.Volume - sewn.Volume) < 1e-8 * sewn.Volume  # (OCC integrates the caps a little apart)
    assert abs(shape.Volume / (math.pi * 4 * spine.Length) - 1) < 1e-6
    faces = shape.Faces
    worst = max(seam.angle for seam in seams.seam_angles(shape)
                if all(isinstance(faces[i].Surface, Part.BSplineSurface) for i in seam.faces))
    assert worst < 1e-6


class _CountingPart:
    """Part as GenCone.occ.build sees it, counting Part.Solid calls (OCC's orientation by
    point classification, the fallback of oriented_solid)."""

    def __init__(self):
        self.solid_calls = 0

    def __getattr__(self, name):
        return getattr(Part, name)

    def Solid(self, *args):  # noqa: N802 - Part's name
        self.solid_calls += 1
        return Part.Solid(*args)


@pytest.mark.parametrize("case", ["forward", "clockwise", "backward", "ring", "apex", "square"])
def test_solids_point_out_without_occ_classifying_a_point(case, monkeypatch):
    """GenCone orients the shell from the signed volume of its own control nets: whichever way
    the section runs and the profile goes, the solid's volume is positive, equals the one of
    Part.Solid (OCC's classification) and the analytic one, and Part.Solid was not called."""
    import GenCone.occ.build as build_module

    spy = _CountingPart()
    monkeypatch.setattr(build_module, "Part", spy)
    r, L = 3.0, 40.0
    line = Part.makeLine(V(0, 0, 0), V(0, 0, L))
    circle = Part.makeCircle(r)
    expected = math.pi * r * r * L
    kwargs = {"tolerance": 1e-5}
    if case == "forward":
        args = (line, circle)
    elif case == "clockwise":
        args = (line, Part.makeCircle(r, V(0, 0, 0), V(0, 0, -1)))
    elif case == "backward":
        args = (line, circle)
        kwargs["profile"] = [(1, 1), (0, 1)]
    elif case == "ring":
        args = (Part.makeCircle(20.0), circle)
        expected = 2 * math.pi ** 2 * 20.0 * r * r
    elif case == "apex":
        args = (line, circle)
        kwargs["profile"] = [(0, 1), (1, 0)]
        expected /= 3
    else:
        args = (line, Part.makePolygon([V(-2, -2, 0), V(2, -2, 0), V(2, 2, 0), V(-2, 2, 0), V(-2, -2, 0)]))
        expected = 16.0 * L
    shape, geometry = build(*args, **kwargs)
    assert spy.solid_calls == 0
    check_solid(shape)
    assert shape.Volume > 0
    assert shape.Volume == pytest.approx(expected, rel=1e-5)
    assert shape.Volume == pytest.approx(Part.Solid(shape.Shells[0]).Volume, rel=1e-12)


def test_round_tube_enters_solid_modelling():
    """The tube of one C1 surface cut into faces (above) in booleans, a fillet and a thickness:
    valid results whose volumes add up (V(A - B) + V(A & B) = V(A), V(A | B) = V(A) + V(B) -
    V(A & B)), a fillet of the cap edges that removes a little, a hollow tube."""
    spine = spine_3d()
    shape, _ = build(spine, Part.makeCircle(3.0), tolerance=1e-4)
    box = Part.makeBox(40, 40, 30, V(0, 0, 0))
    cut, common, fuse = shape.cut(box), shape.common(box), shape.fuse(box)
    for result in (cut, common, fuse):
        assert result.isValid() and result.Volume > 0
    # the results' faces are trimmed by the box: OCC integrates them along the intersection
    # curves it made itself (measured 1.1e-6 and 6e-7 here; the tube alone is exact to 8e-8)
    assert abs(cut.Volume + common.Volume - shape.Volume) < 3e-6 * shape.Volume
    assert abs(fuse.Volume - (shape.Volume + box.Volume - common.Volume)) < 3e-6 * fuse.Volume
    rims = [e for e in shape.Edges
            if any(f.Surface.__class__.__name__ == "Plane" for f in shape.ancestorsOfType(e, Part.Face))]
    assert len(rims) == 2
    rounded = shape.makeFillet(0.5, rims)
    assert rounded.isValid() and 0 < shape.Volume - rounded.Volume < 0.01 * shape.Volume
    cap = [f for f in shape.Faces if f.Surface.__class__.__name__ == "Plane"][0]
    hollow = shape.makeThickness([cap], -0.5, 1e-3)
    assert hollow.isValid()
    # a wall of 0.5 inside a tube of radius 3: the ring's area times the length, within a few %
    assert abs(hollow.Volume / (math.pi * (9 - 6.25) * spine.Length) - 1) < 0.05


def test_round_tube_falls_back_to_sewing_when_its_faces_cannot_share_edges(monkeypatch):
    """Should OCC hand out the faces of one surface with edges the shortcut does not expect,
    the faces are sewn as for any other cone: the same valid solid, the same faces."""
    import GenCone.occ.build as build_module

    spine = spine_3d()
    shape, geometry = build(spine, Part.makeCircle(3.0), tolerance=1e-4)

    def unexpected(face):
        raise AttributeError("no Direction on this pcurve")

    monkeypatch.setattr(build_module, "_cone_iso_edges", unexpected)
    sewn = build_module.cone_shape(geometry)
    check_solid(sewn)
    assert abs(sewn.Volume - shape.Volume) < 1e-9 * shape.Volume
    assert len(sewn.Faces) == len(shape.Faces)


@pytest.mark.parametrize("make", [
    lambda: Part.makeCircle(2.5),
    lambda: Part.makeCircle(1.5, V(3, -2, 1), V(1, 2, 2)),
    lambda: Part.makeCircle(4.0, V(0, 0, 0), V(0, 0, 1), 30, 250),
    lambda: Part.Wire(Part.makeCircle(4.0, V(1, 1, 0), V(0, 0, 1), 30, 250).Edges[0].reversed()),
    lambda: Part.Wire([Part.makeCircle(3.0, V(0, 0, 0), V(0, 0, 1), 0, 90),
                       Part.LineSegment(V(0, 3, 0), V(3, 0, 0)).toShape()]),
], ids=["circle", "tilted-circle", "arc", "reversed-arc", "arc-and-chord"])
def test_circles_known_from_occ_are_the_arcs_the_curves_are(make):
    """The OCC adapter marks circles and arcs as such from their OCC type (no sampling): the
    marked arc is the one CircularArc's own test finds on the same NURBS (centre, start and
    turning directions, radius, angle), and its points by arc length lie on the curve."""
    from GenCone.core.path import CircularArc
    from GenCone.occ.convert import planar_local_curves

    curves = planar_local_curves(make(), "section", allow_3d=True)
    marked = [c for c in curves if c.__dict__.get("_circular_arc", (None,))[0] == "exact"]
    assert len(marked) == 1
    curve = marked[0]
    known = CircularArc.of(curve)
    found = CircularArc._find(curve, 1e-12)
    assert found is not None
    for name in ("center", "e1", "e2"):
        np.testing.assert_allclose(getattr(known, name), getattr(found, name), atol=1e-12 * max(1.0, known.radius))
    assert known.radius == pytest.approx(found.radius, rel=1e-12)
    assert known.angle == pytest.approx(found.angle, rel=1e-12)
    s = np.linspace(0.0, known.length, 7)
    t = np.linspace(*curve.domain, 20001)
    dense = curve.evaluate(t)[0]
    gaps = np.min(np.linalg.norm(known.point(s)[:, None, :] - dense[None, :, :], axis=-1), axis=1)
    assert gaps.max() < 1e-3 * known.radius  # on the curve (to the spacing of its samples)
    np.testing.assert_allclose(known.point(s[[0, -1]]), curve.ends(), atol=1e-9)


def test_a_curve_that_does_not_match_the_circle_occ_names_is_not_marked():
    """CircularArc.known checks what it is told: a NURBS that is not on the given circle
    (here: told a wrong radius or centre) is left for the sampled test."""
    from GenCone.core.path import CircularArc
    from GenCone.occ.convert import planar_local_curves

    curve = planar_local_curves(Part.makeCircle(2.0), "section")[0]
    assert CircularArc.known(curve, np.zeros(3), np.array([0, 0, 1.0]), 2.1, 2 * math.pi) is None
    assert CircularArc.known(curve, np.array([0.1, 0, 0]), np.array([0, 0, 1.0]), 2.0, 2 * math.pi) is None
    assert CircularArc.known(curve, np.zeros(3), np.array([1.0, 0, 0]), 2.0, 2 * math.pi) is None


@pytest.mark.parametrize("make", [
    lambda: Part.makeCircle(2.5).Edges[0],
    lambda: Part.makeCircle(1.5, V(3, -2, 1), V(1, 2, 2), 30, 250).Edges[0],
    lambda: Part.Ellipse(V(0, 0, 0), 4.0, 1.5).toShape(),
    lambda: Part.makeHelix(15.0, 30.0, 15.0).Edges[0],
    lambda: Part.makeLine(V(0, 0, 0), V(1, 2, 3)),
], ids=["circle", "arc", "ellipse", "helix", "line"])
def test_edges_convert_to_clamped_nurbs_on_the_edge(make):
    """edge_to_nurbs gives the edge exactly, clamped: its end poles are the edge's end points
    (a periodic circle made not periodic keeps a knot outside each end, which is moved onto
    the end: it does not act inside the domain), and its points at 201 parameters lie on the
    edge (distance by OCC)."""
    from GenCone.occ.convert import edge_to_nurbs

    edge = make()
    nurbs = edge_to_nurbs(edge)
    p = nurbs.degree
    assert nurbs.knots[0] == nurbs.knots[p] and nurbs.knots[-1] == nurbs.knots[-p - 1]
    ends = sorted([tuple(nurbs.poles[0]), tuple(nurbs.poles[-1])])
    vertices = sorted([tuple(edge.valueAt(edge.FirstParameter)), tuple(edge.valueAt(edge.LastParameter))])
    np.testing.assert_allclose(ends, vertices, atol=1e-9)
    np.testing.assert_allclose(nurbs.evaluate(np.array(nurbs.domain))[0], nurbs.poles[[0, -1]], atol=1e-12)
    points = nurbs.evaluate(np.linspace(*nurbs.domain, 201))[0]
    gap = max(edge.distToShape(Part.Vertex(V(*q)))[0] for q in points)
    assert gap < 1e-9
