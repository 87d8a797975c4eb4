"""A square bar twisted by 90 degrees along a straight trajectory."""

import Part

import GenCone
from _sketch import XZ, V, polygon, sketch

TITLE = "Twisted square bar"


def build(doc):
    axis = sketch(doc, "BarAxis", [Part.LineSegment(V(0, 0, 0), V(0, 120, 0))], XZ)
    section = sketch(doc, "BarSection", polygon([(-10, -10, 0), (10, -10, 0), (10, 10, 0), (-10, 10, 0)]))
    doc.recompute()
    return GenCone.make_cone(axis, section, twist=90, doc=doc, name="TwistedBar")
