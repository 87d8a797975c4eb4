"""A horn: the profile is a sketch (a line and an arc) scaling a circle along a curved
trajectory that closes to a point at its tip."""

import math

import Part

import GenCone
from _sketch import XZ, V, circle, sketch

TITLE = "Horn (profile drawn as a sketch)"


def build(doc):
    path = sketch(doc, "HornPath", [Part.ArcOfCircle(Part.Circle(V(90, 0, 0), V(0, 0, 1), 90), math.pi / 2, math.pi)], XZ)
    section = sketch(doc, "HornSection", circle(20))
    # profile drawn in XY: x from 0 to 1 along the path, y the scale; it reaches 0 at the tip
    profile = sketch(doc, "HornProfile", [
        Part.LineSegment(V(0, 1, 0), V(0.5, 0.6, 0)),
        Part.LineSegment(V(0.5, 0.6, 0), V(1, 0, 0)),
    ])
    doc.recompute()
    return GenCone.make_cone(path, section, profile=profile, doc=doc, name="Horn")
