"""Long and imported trajectories (issue 22): faces by need, not one per knot.

A circle swept along a B-spline interpolated through points 1 mm apart with a gentle 3D wave
(what a path imported from a measurement or a DXF looks like: a knot per mm). The exact tube is
smooth along the whole path, so the lateral surface is cut only where OCC's integration needs
it, and the faces' seams are G1; the tube is measured by OCC alone: its points at distance r
from the spine (OCC's projection), its normals along the radial direction, its volume by
``Shape.Volume`` against Pappus (pi r^2 L).
"""

import math

import FreeCAD
import Part
import pytest

import GenCone
import seams
from helpers import distance_to_curve, lateral_faces, surface_samples

V = FreeCAD.Vector
RADIUS = 1.5


def imported_path(n):
    """A cubic interpolating n points 1 mm apart in x with a gentle 3D wave, starting at the
    origin (where the circle's centre is)."""
    curve = Part.BSplineCurve()
    curve.interpolate([V(i, 2.0 * math.sin(0.05 * i), 1.5 * (math.cos(0.031 * i) - 1.0)) for i in range(n)])
    return curve.toShape()


def radial_error(shape, edge, radius, n):
    """Largest | distance to the spine - radius | over an n x n grid of each lateral face
    (OCC's evaluation and projection)."""
    return max(abs(distance_to_curve(edge, point) - radius)
               for face in lateral_faces(shape) for point in surface_samples(face, n))


@pytest.fixture(scope="module")
def tube():
    """(spine edge, cone object) for 200 points, built through a document as a user does."""
    doc = FreeCAD.newDocument("LongPaths")
    spine = doc.addObject("Part::Feature", "Spine")
    spine.Shape = imported_path(200)
    circle = doc.addObject("Part::Feature", "Circle")
    circle.Shape = Part.Wire(Part.makeCircle(RADIUS))
    cone = GenCone.make_cone(spine, circle, doc=doc)
    yield spine.Shape.Edges[0], cone
    FreeCAD.closeDocument(doc.Name)


def test_a_path_with_a_knot_per_mm_gets_a_face_per_16_spans_or_fewer(tube):
    edge, cone = tube
    spans = len(edge.Curve.getKnots()) - 1
    assert spans == 199
    faces = lateral_faces(cone.Shape)
    assert 1 <= len(faces) <= spans / 16
    assert cone.Shape.isValid() and len(cone.Shape.Solids) == 1


def test_its_seams_are_smooth_and_only_the_caps_are_creases(tube):
    edge, cone = tube
    p0, t0 = edge.valueAt(edge.FirstParameter), edge.tangentAt(edge.FirstParameter)
    p1, t1 = edge.valueAt(edge.LastParameter), edge.tangentAt(edge.LastParameter)
    perimeter = 2 * math.pi * RADIUS
    report = seams.check_seams(cone.Shape, [seams.plane_crease("start cap", p0, t0, length=perimeter),
                                            seams.plane_crease("end cap", p1, t1, length=perimeter)])
    assert report.smooth_count >= len(lateral_faces(cone.Shape)) - 1


def test_the_tube_is_at_distance_r_from_the_spine_with_radial_normals(tube):
    edge, cone = tube
    assert radial_error(cone.Shape, edge, RADIUS, 13) <= cone.Tolerance
    assert seams.tube_normal_error(cone.Shape, edge, grid=12) <= cone.AngularTolerance


def test_its_volume_is_pappus_as_freecad_reads_it(tube):
    edge, cone = tube
    exact = math.pi * RADIUS ** 2 * edge.Length
    assert abs(cone.Shape.Volume / exact - 1) < 1e-6


def test_a_circle_along_freecad_s_64_turn_helix_builds_within_its_tolerances():
    """FreeCAD's makeHelix beyond 32 turns is no helix: 392 poles of degree 14, C1 knots every
    13.5 parameter units, then one span over the last 7.5 turns, which bends down to a radius
    of 2.2 mm (the tube's 2 mm is 0.9 of it). Its round tube was refused ("cannot reach
    AngularTolerance") where the rotation-minimizing frame, carried from one node only, had its
    second derivative jump at a node, and where a segment's end landed on the next curve's
    point; both are smooth now. The tube: one valid solid, at distance 2 from the spine within
    Tolerance, normals radial within AngularTolerance, Pappus' volume to 1e-6."""
    doc = FreeCAD.newDocument("Helix64")
    try:
        spine = doc.addObject("Part::Feature", "Spine")
        spine.Shape = Part.makeHelix(12, 12 * 64, 20)
        circle = doc.addObject("Part::Feature", "Circle")
        circle.Shape = Part.Wire(Part.makeCircle(2.0))
        cone = GenCone.make_cone(spine, circle, doc=doc)
        edge = spine.Shape.Edges[0]
        assert edge.Curve.Degree == 14 and edge.Curve.NbPoles == 392  # FreeCAD's own curve
        assert cone.Status == "OK" and cone.Shape.isValid() and len(cone.Shape.Solids) == 1
        assert abs(cone.Shape.Volume / (math.pi * 4.0 * edge.Length) - 1) < 1e-6
        assert radial_error(cone.Shape, edge, 2.0, 7) <= cone.Tolerance
        assert seams.tube_normal_error(cone.Shape, edge, grid=6) <= cone.AngularTolerance
    finally:
        FreeCAD.closeDocument(doc.Name)
