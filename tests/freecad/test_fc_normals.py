"""Normals as good as positions (issue 17): the surface's normals within AngularTolerance of the
exact cone's, measured by OCC on the built faces (tests/freecad/seams.py: the exact tube's
normal is the direction from the nearest spine point), and AngleErrorBound an honest bound."""

import math

import FreeCAD
import Part
import pytest

import GenCone
import seams
from GenCone.core.errors import InputError
from GenCone.occ import build_shape, cone_spec

V = FreeCAD.Vector


def wave():
    curve = Part.BSplineCurve()
    curve.interpolate([V(12 * i, 6 * math.sin(0.9 * i), 4 * math.cos(0.7 * i)) for i in range(8)])
    return curve.toShape()


def helix():
    return Part.makeHelix(15.0, 30.0, 15.0).Edges[0]


SPINES = {"wave": wave, "helix": helix}


@pytest.mark.parametrize("spine", sorted(SPINES))
@pytest.mark.parametrize("frame", ["Frenet", "RotationMinimizing", "UpVector"])
def test_a_tube_s_normals_are_within_the_default_angular_tolerance(spine, frame):
    edge = SPINES[spine]()
    shape, geometry = build_shape(cone_spec(edge, Part.makeCircle(2.5), frame=frame))
    measured = seams.tube_normal_error(shape, edge, grid=16)
    assert measured <= geometry.angle_error_bound <= 1e-4, (measured, geometry.angle_error_bound)


@pytest.mark.parametrize("angular", [1e-5, 1e-3])
def test_the_angular_tolerance_is_what_holds_the_normals(angular):
    """At Tolerance 1e-3 mm alone (AngularTolerance out of the way) the helix tube's normals
    are 6e-4 rad off; each AngularTolerance is then met, and bounded honestly."""
    edge = helix()
    loose, _ = build_shape(cone_spec(edge, Part.makeCircle(2.5), angular_tolerance=1.0))
    assert seams.tube_normal_error(loose, edge, grid=16) > 3e-4
    shape, geometry = build_shape(cone_spec(edge, Part.makeCircle(2.5), angular_tolerance=angular))
    measured = seams.tube_normal_error(shape, edge, grid=16)
    assert measured <= geometry.angle_error_bound <= angular


def test_the_document_object_reports_its_angle_error_bound(doc):
    spine = doc.addObject("Part::Feature", "Spine")
    spine.Shape = helix()
    cone = GenCone.make_cone(spine, Part.makeCircle(2.5), doc=doc, angular_tolerance=2e-5)
    assert cone.AngularTolerance == 2e-5 and 0 < cone.AngleErrorBound <= 2e-5
    measured = seams.tube_normal_error(cone.Shape, spine.Shape.Edges[0], grid=12)
    assert measured <= cone.AngleErrorBound
    cone.AngularTolerance = 1e-3
    doc.recompute()
    assert cone.Status == "OK" and 2e-5 < cone.AngleErrorBound <= 1e-3


@pytest.mark.parametrize("bad", [0.0, -1e-4, float("nan"), "fine"])
def test_a_bad_angular_tolerance_is_refused_by_name(bad):
    with pytest.raises(InputError, match="AngularTolerance must be a positive angle in radians"):
        GenCone.make_cone(helix(), Part.makeCircle(2.5), angular_tolerance=bad)


def test_a_junction_stays_on_its_cones_up_to_the_bridge(doc):
    """Two straight pipes joined (the pipe junction example's): on each pipe's part of the one
    joined surface, up to where the bridge starts, OCC's points are within Tolerance of the
    exact pipe (a cylinder, then a frustum: closed forms) and its normals within
    AngularTolerance of the exact normals; the junction's ErrorBound and AngleErrorBound cover
    both. (Interpolating the two point matrices as they are, the spline rang back into the
    pipes near the bridge: 0.05 mm and 0.06 rad off at Tolerance 1e-3.)"""
    first = GenCone.make_cone(Part.makeLine(V(0, 0, 0), V(0, 0, 60)), Part.makeCircle(10.0), doc=doc)
    second = GenCone.make_cone(Part.makeLine(V(40, 0, 100), V(90, 0, 160)), Part.makeCircle(14.0),
                               profile=[(0, 1), (1, 0.6)], doc=doc)
    junction = GenCone.make_junction(first, second)
    assert junction.Status == "OK"
    a2, b2 = FreeCAD.Vector(40, 0, 100), FreeCAD.Vector(90, 0, 160)
    length2 = (b2 - a2).Length
    axis2 = (b2 - a2) * (1.0 / length2)
    slope = -0.4 * 14.0 / length2  # dr/ds of the frustum
    dist, angle, seen = 0.0, 0.0, [0, 0]
    for face in junction.Shape.Faces:
        if isinstance(face.Surface, Part.Plane):
            continue
        u0, u1, v0, v1 = face.ParameterRange
        for u in seams._params(face.Surface, "u", u0, u1, 60):
            for v in seams._params(face.Surface, "v", v0, v1, 60):
                x = face.Surface.value(u, v)
                n = face.normalAt(u, v)
                if -1e-9 <= x.z <= 59.9:  # the first pipe (the bridge leaves z = 60 upwards)
                    radial = V(x.x, x.y, 0)
                    dist = max(dist, abs(radial.Length - 10.0))
                    exact = radial
                    seen[0] += 1
                else:
                    s = (x - a2).dot(axis2)
                    if not 0.1 <= s <= length2 + 1e-9:  # the bridge, or too near its end to tell
                        continue
                    radial = x - a2 - axis2 * s
                    dist = max(dist, abs(radial.Length - 14.0 * (1 - 0.4 * s / length2)))
                    exact = radial * (1.0 / radial.Length) - axis2 * slope
                    seen[1] += 1
                angle = max(angle, seams._angle(n, exact))
    assert min(seen) > 500
    assert dist <= junction.ErrorBound.Value <= 1e-3, (dist, junction.ErrorBound)
    assert angle <= junction.AngleErrorBound <= 1e-4, (angle, junction.AngleErrorBound)
