"""A non-coplanar Y with three radii: a trunk, an arc climbing out of the trunk's plane and a
pipe dropping below it, each swept with its own section. The branches do not lie in one plane,
so the junction's holes are not planar: each is filled by three quads joined exactly G1 to the
bridges and to each other (GenCone.core.g1.fill)."""

import math

import FreeCAD as App
import Part

import GenCone
from _sketch import V, XZ, circle, sketch, tree_sketch

TITLE = "Non-coplanar Y, three radii (BranchedCone, general junction)"


def build(doc):
    trunk = tree_sketch(doc, "Trunk", [Part.LineSegment(V(-50, 0, 0), V(0, 0, 0))])
    # an arc drawn in a vertical plane turned 50 degrees about Z: it leaves the node level and climbs
    turned = App.Placement(V(0, 0, 0), App.Rotation(V(0, 0, 1), 50)).multiply(XZ)
    climb = tree_sketch(doc, "Climb", [Part.ArcOfCircle(Part.Circle(V(0, 30, 0), V(0, 0, 1), 30),
                                                        -math.pi / 2, -math.pi / 2 + 1.0)], turned)
    drop = doc.addObject("Part::Line", "Drop")
    drop.X2, drop.Y2, drop.Z2 = 25, -30, -15
    sections = [sketch(doc, name, circle(r)) for name, r in (("TrunkSection", 5), ("ClimbSection", 3.5),
                                                               ("DropSection", 2.5))]
    doc.recompute()
    return GenCone.make_branched_cone([trunk, climb, drop], sections, doc=doc, name="Y3D")
