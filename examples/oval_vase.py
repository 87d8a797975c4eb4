"""An oval vase: the vase's profile scales the section's x, a second profile at the same
abscissas scales its y (thesis III.2.1), so every horizontal cut is an ellipse."""

import Part

import GenCone
from _sketch import XZ, V, circle, sketch
from vase import PROFILE

TITLE = "Oval vase (second profile)"

# the second profile: narrower at the belly, round at the neck and rim
WIDTHS = [0.8, 0.75, 0.6, 0.85, 1.0, 1.0, 1.0, 1.0, 1.0, 0.85, 0.6, 0.62, 0.7, 0.8]
PROFILE2 = [(x, y * w) for (x, y), w in zip(PROFILE, WIDTHS)]


def build(doc):
    axis = sketch(doc, "OvalAxis", [Part.LineSegment(V(0, 0, 0), V(0, 160, 0))], XZ)
    section = sketch(doc, "OvalSection", circle(45))
    doc.recompute()
    return GenCone.make_cone(axis, section, profile=PROFILE, profile2=PROFILE2, doc=doc, name="OvalVase")
