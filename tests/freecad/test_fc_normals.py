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

