"""A vessel fork, the thesis' own junction (VII.2): two arcs leave the trunk's end along it and
curve apart, so the fork is smooth from the trunk into both branches."""

import math

import Part

import GenCone
from _sketch import V, circle, tree_sketch

TITLE = "Vessel fork (BranchedCone, the thesis' tangent junction)"


def build(doc):
    node = V(0, 0, 0)
    trunk = Part.LineSegment(V(-50, 0, 0), node)
    up = Part.ArcOfCircle(Part.Circle(V(0, 36, 0), V(0, 0, 1), 36), -math.pi / 2, -math.pi / 6)
    down = Part.ArcOfCircle(Part.Circle(V(0, -36, 0), V(0, 0, 1), 36), math.pi / 6, math.pi / 2)
    tree = tree_sketch(doc, "Vessel", [trunk, up, down])
    section = tree_sketch(doc, "VesselSection", circle(3.5))
    doc.recompute()
    return GenCone.make_branched_cone([tree], section, doc=doc, name="VesselFork")
