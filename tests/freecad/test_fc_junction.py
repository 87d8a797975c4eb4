"""The cone junction by a bridge (Method Bridge, the default): the most common sketch path, a
line followed by a tangent arc, joined to another cone; each cone stays what it is alone (its
sections are exact circles), the bridge meets both G1 (seam angles measured by OCC alone,
tests/freecad/seams.py), the tension shapes it, old files keep their method."""

import math

import FreeCAD
import Part
import pytest

import fuzz_judge
import GenCone
import seams
from GenCone.core.errors import InputError
from GenCone.core.joining import bridge_crossings
from GenCone.objects.cone import inputs_of
from GenCone.objects.junction import join_geometry
from GenCone.occ import cone_shape, cone_spec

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
    the first cone, the junction's grid check says so and the junction says what to change."""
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


def _line(a, b):
    return Part.makeLine(V(*a), V(*b))


def _spline(points):
    curve = Part.BSplineCurve()
    curve.interpolate([V(*p) for p in points])
    return curve.toShape()


#: name: (first trajectory, second trajectory, radii, valid); the first cone runs up the Z axis
#: (but for "arc then line"), so its end at (0, 0, 50) leaves along +Z
JUDGED = {
    "ahead": (lambda: _line((0, 0, 0), (0, 0, 50)), lambda: _line((10, 0, 70), (40, 0, 90)), (3.0, 3.0), True),
    "S-bend": (lambda: _line((0, 0, 0), (0, 0, 50)), lambda: _line((12, 0, 75), (12, 0, 120)), (3.0, 3.0), True),
    "right angle, 3D": (lambda: _line((0, 0, 0), (0, 0, 50)), lambda: _line((15, 10, 65), (60, 10, 65)), (3.0, 2.0),
                        True),
    "skew, radii 4 and 1.5": (lambda: _line((0, 0, 0), (0, 0, 50)), lambda: _line((-10, 12, 80), (-30, 40, 100)),
                              (4.0, 1.5), True),
    "behind, pointing back": (lambda: _line((0, 0, 0), (0, 0, 50)), lambda: _line((0, 0, 30), (30, 0, 30)),
                              (3.0, 3.0), False),
    "side by side, same way": (lambda: _line((0, 0, 0), (0, 0, 50)), lambda: _line((8, 0, 20), (8, 0, 70)),
                               (3.0, 3.0), False),
    "U-turn": (lambda: _line((0, 0, 0), (0, 0, 50)), lambda: _line((14, 0, 50), (14, 0, 0)), (3.0, 3.0), False),
    "arc then line": (lambda: Part.Arc(V(0, 0, 0), V(10 * (1 - 2 ** -0.5), 0, 10 * 2 ** -0.5), V(10, 0, 10)).toShape(),
                      lambda: _line((30, 0, 15), (60, 5, 15)), (2.0, 2.0), False),
    # the bridge passes close to the first cone: 3 crossings of the first grid, none at 4x
    # its cells (benchmarks/fuzz_junction.py --seed 3, case 99)
    "near miss": (lambda: _line((0, 0, 0), (0, 0, 50)),
                  lambda: _line((-11.399957355246602, -15.338762633291447, 44.33816337508572),
                                (10.41084327990486, -42.40080256193096, 31.657574511174637)),
                  (3.22843577818396, 3.6413796968188934), True),
    # the bridge is clear; the second cone comes back through the first far from it
    "second through the first, far away": (
        lambda: _line((0, 0, 0), (0, 0, 50)),
        lambda: _spline([(0, 0, 70), (0, 0, 80), (20, 0, 85), (25, 0, 60), (10, 0, 30), (-15, 0, 28)]), (3.0, 2.0),
        False),
    # a thin second cone comes round under the first and up its axis, in through its start cap:
    # no side crosses a side, only the cap
    "in through the first's start cap": (
        lambda: _line((0, 0, 0), (0, 0, 50)),
        lambda: _spline([(12, 0, 62), (30, 0, 60), (40, 0, 25), (30, 0, -15), (0, 0, -15), (0, 0, -5), (0, 0, 8)]),
        (3.0, 1.0), False),
    # a thin first cone starts inside the second's end and leaves it through its end cap
    "out through the second's end cap": (
        lambda: _line((0, 0, 0), (0, 0, 50)),
        lambda: _spline([(15, 0, 62), (32, 0, 60), (42, 0, 20), (32, 0, -32), (0, 0, -32), (0, 0, -12), (0, 0, 10)]),
        (1.0, 4.0), False),
}


@pytest.mark.parametrize("name", list(JUDGED))
def test_the_grid_check_refuses_what_an_independent_judge_refuses(doc, name, monkeypatch):
    """A Bridge junction is judged by its grid check (core.joining.bridge_crossings: the bridge
    against itself and both cones, the cones against each other), not OCC's boolean check. It
    refuses exactly what the fuzz's judge finds invalid (tests/freecad/fuzz_judge.py: OCC's
    BRepCheck and boolean check, FreeCAD's mesh kernel, no GenCone code). The cases include
    a second cone crossing the first far from the bridge, where only comparing the faces of
    different cones can see it, cones running into each other through a planar cap alone (a
    grid of the sides passed both: core.validity.junction.cap_crossings), and sound bends whose faces of one cone meet along their
    common edges, which are not compared."""
    first_path, second_path, (r1, r2), valid = JUDGED[name]
    first = GenCone.make_cone(first_path(), Part.makeCircle(r1), doc=doc, name="First")
    second = GenCone.make_cone(second_path(), Part.makeCircle(r2), doc=doc, name="Second")
    assert first.Status == "OK" and second.Status == "OK"  # each cone is valid alone
    geometry = join_geometry(cone_spec(**inputs_of(first)),
                             cone_spec(**inputs_of(second)), None)
    crossings = bridge_crossings(geometry)
    verdict = fuzz_judge.judge(cone_shape(geometry, solid=True), 1e-3)
    print("\n[junction check] %s: %d crossing facets; judge: %s %s" % (name, crossings, verdict.outcome, verdict.reason))
    assert (verdict.outcome != "invalid") == valid
    assert (crossings == 0) == valid
    if name == "near miss":  # what the refinement is for
        assert bridge_crossings(geometry, refinements=0) > 0 and bridge_crossings(geometry, refinements=1) > 0
    if "cap" in name:  # what the caps' test is for: no side crosses a side
        assert bridge_crossings(geometry, caps=False) == 0

    def no_occ_check(*args, **kwargs):
        raise AssertionError("a Bridge junction's recompute ran OCC's boolean check")

    monkeypatch.setattr(GenCone.occ, "occ_guard", no_occ_check)
    if valid:
        junction = GenCone.make_junction(first, second)
        assert junction.Status == "OK" and junction.Shape.isValid()
    else:
        with pytest.raises(GenCone.GenConeError, match="runs into one of them or into itself"):
            GenCone.make_junction(first, second)


def test_a_junction_of_an_invalid_cone_is_refused_naming_it(doc):
    """The junction builds each cone again as it is alone, so a cone its own check refuses (a
    circle of 1.1 R swept round an arc of radius R) is refused by the junction too, and named.
    In a document recompute FreeCAD does not even run the junction once its input failed; it
    says which input failed."""
    arc = Part.Arc(V(0, 0, 0), V(10 * (1 - 2 ** -0.5), 0, 10 * 2 ** -0.5), V(10, 0, 10)).toShape()
    first = GenCone.make_cone(arc, Part.makeCircle(2.0), doc=doc, name="Fat")
    second = GenCone.make_cone(_line((30, 0, 15), (60, 0, 15)), Part.makeCircle(2.0), doc=doc, name="Thin")
    junction = GenCone.make_junction(first, second)
    volume = junction.Shape.Volume
    first.Section.Shape = Part.Wire(Part.makeCircle(11.0))
    junction.touch()
    junction.recompute()  # this object alone, whatever its inputs' state
    assert junction.Status.startswith("the first cone, Fat: ") and "local-overlap" in junction.Status
    assert junction.Shape.Volume == pytest.approx(volume)
    doc.recompute()
    assert first.Status != "OK"
    with pytest.raises(GenCone.GenConeError, match="the junction could not be built: its input Fat failed: "):
        GenCone.make_junction(first, second, name="Again")


def test_the_faces_of_one_cone_are_not_compared_with_each_other(doc):
    """A five-pointed star twisted by 90 degrees along a 3D spline, joined straight ahead to a
    star along a line: the junction is valid (the fuzz's judge), and the grid check says so
    because it leaves each cone's faces to the cone's own check. Compared with each other, the
    star's faces meeting at its sharp points would give 1565 crossing facets on this grid
    (measured by taking the groups out): they would refuse a sound junction."""
    points = [V((3.0 if k % 2 == 0 else 1.0) * math.cos(k * math.pi / 5),
                (3.0 if k % 2 == 0 else 1.0) * math.sin(k * math.pi / 5), 0) for k in range(10)]
    star = Part.makePolygon(points + [points[0]])
    path = _spline([(0, 0, 0), (5, 0, 20), (0, 5, 40), (0, 0, 50)])
    end, tangent = path.valueAt(path.LastParameter), path.tangentAt(path.LastParameter)
    first = GenCone.make_cone(path, star, doc=doc, frame="RotationMinimizing", twist=[(0, 0), (1, 90)])
    second = GenCone.make_cone(Part.makeLine(end + tangent * 15, end + tangent * 45), star, doc=doc,
                               frame="RotationMinimizing")
    geometry = join_geometry(cone_spec(**inputs_of(first)), cone_spec(**inputs_of(second)), None)
    verdict = fuzz_judge.judge(cone_shape(geometry, solid=True), 1e-3)
    assert verdict.outcome == "valid", verdict.reason
    assert bridge_crossings(geometry) == 0
    assert GenCone.make_junction(first, second).Status == "OK"
