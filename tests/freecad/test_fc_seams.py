"""The seam and normal measurements (tests/freecad/seams.py) against shapes whose answers are
known, then on GenCone's round tubes: their lateral faces are cut from one surface, so the
seams between them are G1 to rounding."""

import math

import FreeCAD
import Part
import pytest

import seams
from GenCone.occ import build_shape, cone_spec

V = FreeCAD.Vector


def test_a_box_has_right_angle_creases():
    found = seams.seam_angles(Part.makeBox(1, 2, 3), samples=10)
    assert len(found) == 12
    assert all(abs(s.angle - math.pi / 2) < 1e-12 for s in found)


def test_a_cylinder_is_smooth_across_its_own_seam_and_creased_at_its_caps():
    found = {s.faces: s.angle for s in seams.seam_angles(Part.makeCylinder(2, 5), samples=10)}
    smooth = [a for (i, j), a in found.items() if i == j]
    creases = [a for (i, j), a in found.items() if i != j]
    assert smooth == [pytest.approx(0.0, abs=1e-12)]
    assert creases == [pytest.approx(math.pi / 2, abs=1e-12)] * 2


def test_a_prism_is_creased_at_its_triangle_s_angles():
    """A prism on a triangle of angles 90, 60 and 30 degrees: across its long edges the normals
    turn by 180 degrees less those angles (90, 120, 150), across the caps' edges by 90."""
    triangle = Part.Face(Part.makePolygon([V(0, 0, 0), V(1, 0, 0), V(0, math.sqrt(3), 0), V(0, 0, 0)]))
    prism = triangle.extrude(V(0, 0, 2))
    angles = sorted(round(math.degrees(s.angle), 6) for s in seams.seam_angles(prism, samples=10))
    assert angles == [90.0] * 7 + [120.0, 150.0]


def test_the_tube_normal_error_of_an_exact_cylinder_is_rounding():
    spine = Part.makeLine(V(0, 0, 0), V(0, 0, 5))
    assert seams.tube_normal_error(Part.makeCylinder(2, 5), spine, grid=10) < 1e-12


def test_a_round_tube_is_g1_across_its_lateral_seams():
    """A circle along a 3D B-spline, Frenet: several lateral faces, all cut from one surface."""
    curve = Part.BSplineCurve()
    curve.interpolate([V(12 * i, 6 * math.sin(0.9 * i), 4 * math.cos(0.7 * i)) for i in range(8)])
    shape, _ = build_shape(cone_spec(curve.toShape(), Part.makeCircle(2.0), frame="Frenet"))
    lateral = [s for s in seams.seam_angles(shape, samples=100)
               if not any(isinstance(shape.Faces[i].Surface, Part.Plane) for i in s.faces)]
    assert len(lateral) >= 3
    assert max(s.angle for s in lateral) < 1e-6
