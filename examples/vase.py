"""A vase from a non-monotone profile: the section climbs the trajectory to the rim, then comes
back down inside, leaving a wall. The cone starts with a flat bottom (a cap) and ends at a point
inside the vase, so it is one closed solid (thesis III.1.2.2)."""

import Part

import GenCone
from _sketch import XZ, V, circle, sketch

TITLE = "Vase (non-monotone profile)"

# (x, y): x = fraction of the trajectory length (goes up to the rim and back), y = scale
PROFILE = [(0, 0.55), (0.15, 0.75), (0.4, 1.0), (0.7, 0.65), (0.88, 0.6), (0.96, 0.68), (0.985, 0.64),
           (0.95, 0.58), (0.85, 0.53), (0.68, 0.57), (0.4, 0.9), (0.2, 0.62), (0.11, 0.35), (0.1, 0)]


def build(doc):
    axis = sketch(doc, "VaseAxis", [Part.LineSegment(V(0, 0, 0), V(0, 160, 0))], XZ)
    section = sketch(doc, "VaseSection", circle(45))
    doc.recompute()
    return GenCone.make_cone(axis, section, profile=PROFILE, doc=doc, name="Vase")
