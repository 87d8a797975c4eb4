"""How the Generalized cone command reads a selection (GenCone.gui.selection), on real document
objects: any order, profiles by name or by the unit box, rings, and the questions it asks when
it cannot tell. A selection item is what Gui.Selection.getSelectionEx() gives: an object and
the names of its picked sub-elements (here a plain record of the two)."""

import math
from collections import namedtuple

import FreeCAD
import Part
import pytest

from GenCone.gui.selection import classify, kind_of, usable

V = FreeCAD.Vector
Sel = namedtuple("Sel", "Object SubElementNames")


def feature(doc, name, shape):
    obj = doc.addObject("Part::Feature", name)
    obj.Shape = shape
    return obj


@pytest.fixture
def objects(doc):
    o = {
        "path": feature(doc, "Path", Part.makeLine(V(0, 0, 0), V(0, 0, 60))),
        "other": feature(doc, "Other", Part.makeLine(V(40, 0, 0), V(40, 50, 0))),
        "ring": feature(doc, "Ring", Part.Wire(Part.makeCircle(5.0))),
        "square": feature(doc, "Square", Part.makePolygon([V(-1, -1, 0), V(1, -1, 0), V(1, 1, 0), V(-1, 1, 0),
                                                           V(-1, -1, 0)])),
        "taper": feature(doc, "TaperProfile", Part.makeLine(V(0, 1, 0), V(60, 0.5, 0))),
        "unit": feature(doc, "Law", Part.makeLine(V(0, 0.5, 0), V(1, 0.8, 0))),
        "box": doc.addObject("Part::Box", "Box"),
        "helix": feature(doc, "Coil", Part.makeHelix(5.0, 20.0, 10.0)),
    }
    loop = Part.BSplineCurve()
    loop.interpolate([V(30 * math.cos(a), 30 * math.sin(a), 8 * math.sin(2 * a))
                      for a in [2 * math.pi * k / 12 for k in range(12)]], PeriodicFlag=True)
    o["loop"] = feature(doc, "Loop", loop.toShape())
    doc.recompute()
    return o


def names(roles):
    pick = lambda p: p.obj.Name if p is not None else None  # noqa: E731
    return (pick(roles["trajectory"]), pick(roles["section"]), pick(roles["profile"]),
            [m.obj.Name for m in roles["morph"]], roles["question"])


def test_the_kinds_of_things_a_cone_is_made_of(objects):
    o = objects
    assert kind_of(o["path"]) == "open" and kind_of(o["ring"]) == "closed"
    assert kind_of(o["taper"]) == "profile"  # by its name
    assert kind_of(o["unit"]) == "profile"  # drawn in the unit box
    assert kind_of(o["loop"]) == "ring"  # closed, not planar: a trajectory
    assert kind_of(o["box"]) == "unusable" and kind_of(o["box"], ["Edge3"]) == "edges"
    assert kind_of(o["helix"]) == "open"


@pytest.mark.parametrize("order", [("path", "ring", "taper"), ("taper", "ring", "path"), ("ring", "taper", "path")])
def test_any_order_gives_the_same_cone(objects, order):
    roles = classify([Sel(objects[k], ()) for k in order])
    assert names(roles) == ("Path", "Ring", "TaperProfile", [], None)


def test_edges_are_the_trajectory_and_more_sections_morph(objects):
    roles = classify([Sel(objects["ring"], ()), Sel(objects["box"], ("Edge1",)), Sel(objects["square"], ())])
    assert names(roles) == ("Box", "Ring", None, ["Square"], None)
    assert roles["trajectory"].link() == (objects["box"], ["Edge1"])


def test_a_closed_3d_curve_is_a_ring_trajectory(objects):
    assert names(classify([Sel(objects["ring"], ()), Sel(objects["loop"], ())])) == ("Loop", "Ring", None, [], None)


def test_a_lone_open_curve_drawn_like_a_profile_is_still_the_trajectory(objects):
    assert names(classify([Sel(objects["unit"], ()), Sel(objects["ring"], ())]))[:3] == ("Law", "Ring", None)


def test_what_it_cannot_tell_it_asks(objects):
    o = objects
    assert names(classify([Sel(o["path"], ()), Sel(o["other"], ()), Sel(o["ring"], ())]))[4] == \
        "Path and Other could each be the trajectory: pick the trajectory"
    assert names(classify([Sel(o["ring"], ()), Sel(o["square"], ())]))[4] == \
        "Ring and Square could each be the trajectory (a closed ring) or the section: pick the trajectory"
    assert names(classify([Sel(o["path"], ()), Sel(o["ring"], ()), Sel(o["taper"], ()), Sel(o["unit"], ())]))[4] == \
        "TaperProfile and Law could each be the profile: pick the profile"
    assert names(classify([Sel(o["path"], ())]))[4] == "pick the section: a closed planar sketch or wire"
    assert names(classify([Sel(o["ring"], ())]))[4] == "pick the trajectory: a sketch, wire or edges to sweep along"
    roles = classify([Sel(o["box"], ()), Sel(o["path"], ()), Sel(o["ring"], ())])
    assert roles["ignored"] == ["Box"] and roles["question"] is None


def test_the_command_is_offered_for_usable_selections_only(objects):
    o = objects
    assert not usable([Sel(o["box"], ())])
    assert usable([Sel(o["box"], ("Edge2",))])
    assert usable([Sel(o["box"], ()), Sel(o["ring"], ())])
