"""The cone junction by a bridge (Method Bridge, the default): the most common sketch path, a
line followed by a tangent arc, joined to another cone; each cone stays what it is alone (its
sections are exact circles), the bridge meets both G1 (seam angles measured by OCC alone,
tests/freecad/seams.py), the tension shapes it, old files keep their method."""

import math

import FreeCAD
import Part
import pytest

import GenCone
import seams
from GenCone.core.errors import InputError

V = FreeCAD.Vector
R_ARC = 10.0


def line_and_arc():
    """Up the Z axis 40 mm, then a quarter arc of radius 10 turning towards +X (tangent at the
    joint: the curvature jumps from 0 to 1/10)."""
    s = math.sin(math.pi / 4)
    arc = Part.Arc(V(0, 0, 40), V(R_ARC * (1 - s), 0, 40 + R_ARC * s), V(R_ARC, 0, 50)).toShape()
    return Part.Wire([Part.makeLine(V(0, 0, 0), V(0, 0, 40)), arc])


def make_pair(doc, second_start=V(40, 0, 50)):
    first = GenCone.make_cone(line_and_arc(), Part.makeCircle(3.0), doc=doc, name="First")
    second = GenCone.make_cone(Part.makeLine(second_start, second_start + V(40, 0, 0)), Part.makeCircle(4.0),
                               profile=[(0, 1), (1, 0.7)], doc=doc, name="Second")
    return first, second


def creases():
    """The junction's only creases: its two caps (the first cone's start, the second's end)."""
    return [seams.plane_crease("start cap", V(0, 0, 0), V(0, 0, 1)),
            seams.plane_crease("end cap", V(80, 0, 50), V(1, 0, 0))]


def test_a_line_and_tangent_arc_cone_joins_smoothly_and_stays_exact(doc):
    first, second = make_pair(doc)
    with pytest.raises(InputError, match="must be smooth"):  # the thesis' one C2 surface cannot
        GenCone.make_junction(first, second, method="Concatenation")
    junction = GenCone.make_junction(first, second)
    assert junction.Status == "OK" and junction.Method == "Bridge"
    shape = junction.Shape
    assert shape.isValid() and shape.ShapeType == "Solid"
    shape.check(True)  # OCC's boolean check raises on a defect
    report = seams.check_seams(shape, creases(), 100)
    print("\n[junction] line + tangent arc: %s" % report)
    assert report.smooth_max < 1e-7
    # the first cone's line part and the second cone are the cones alone: their sections are
    # the exact circles (radius 3 at z = 20; radius 4 * (1 - 0.3 * 0.5) = 3.4 half way along)
    for wire in shape.slice(V(0, 0, 1), 20.0):
        for e in wire.Edges:
            for k in range(9):
                p = e.valueAt(e.FirstParameter + k / 8.0 * (e.LastParameter - e.FirstParameter))
                assert math.hypot(p.x, p.y) == pytest.approx(3.0, abs=2e-3)
    for wire in shape.slice(V(1, 0, 0), 60.0):
        for e in wire.Edges:
            for k in range(9):
                p = e.valueAt(e.FirstParameter + k / 8.0 * (e.LastParameter - e.FirstParameter))
                assert math.hypot(p.y, p.z - 50.0) == pytest.approx(3.4, abs=2e-3)
    # the solid holds both cones whole: the bridge only adds to them
    assert shape.Volume > first.Shape.Volume + second.Shape.Volume


def test_the_tension_shapes_the_bridge_and_a_bad_one_keeps_the_last_shape(doc):
    first, second = make_pair(doc)
    junction = GenCone.make_junction(first, second, tension=0.6)
    tight = junction.Shape.Volume
    junction.Tension = 1.4
    doc.recompute()
    assert junction.Status == "OK" and junction.Shape.Volume != pytest.approx(tight, rel=1e-4)
    loose = junction.Shape.Volume
    junction.Tension = -1.0
    doc.recompute()
    assert "Tension must be a positive number" in junction.Status
    assert junction.Shape.Volume == pytest.approx(loose)
    assert "Invalid" in junction.State


def test_a_bridge_into_the_first_cone_is_refused(doc):
    """The second cone starting behind the first one's end, pointing back: the bridge runs into
    the first cone, OCC's check says so and the junction says what to change."""
    first = GenCone.make_cone(Part.makeLine(V(0, 0, 0), V(0, 0, 50)), Part.makeCircle(3.0), doc=doc)
    second = GenCone.make_cone(Part.makeLine(V(0, 0, 30), V(30, 0, 30)), Part.makeCircle(3.0), doc=doc)
    with pytest.raises(GenCone.GenConeError, match="runs into one of them or into itself"):
        GenCone.make_junction(first, second)


def test_a_cone_ending_in_a_point_cannot_be_bridged(doc):
    first = GenCone.make_cone(Part.makeLine(V(0, 0, 0), V(0, 0, 50)), Part.makeCircle(3.0), profile=[(0, 1), (1, 0)],
                              doc=doc)
    second = GenCone.make_cone(Part.makeLine(V(0, 0, 80), V(0, 0, 120)), Part.makeCircle(3.0), doc=doc)
    with pytest.raises(InputError, match="first cone ends in a point"):
        GenCone.make_junction(first, second)


def test_junctions_saved_before_the_bridge_reopen_with_their_one_surface(doc):
    first = GenCone.make_cone(Part.makeLine(V(0, 0, 0), V(0, 0, 50)), Part.makeCircle(5.0), doc=doc)
    second = GenCone.make_cone(Part.makeLine(V(20, 0, 80), V(40, 0, 130)), Part.makeCircle(5.0), doc=doc)
    junction = GenCone.make_junction(first, second, method="Concatenation")
    volume = junction.Shape.Volume
    for name in ("Method", "Tension"):
        junction.removeProperty(name)
    junction.Schema = 1
    junction.Proxy.onDocumentRestored(junction)
    assert junction.Method == "Concatenation" and junction.Tension == 1.0
    junction.touch()
    doc.recompute()
    assert junction.Status == "OK" and junction.Shape.Volume == pytest.approx(volume, rel=1e-12)
    # a new junction gets the bridge
    assert GenCone.make_junction(first, second, name="New").Method == "Bridge"
