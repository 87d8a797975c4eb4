"""A tapered spring: a circle swept along a helix while a linear profile shrinks it."""

import GenCone
from _sketch import circle, sketch

TITLE = "Tapered spring along a helix"


def build(doc):
    helix = doc.addObject("Part::Helix", "SpringHelix")
    helix.Pitch = 16
    helix.Height = 64
    helix.Radius = 20
    section = sketch(doc, "SpringSection", circle(4))
    doc.recompute()
    return GenCone.make_cone(helix, section, profile=[(0, 1), (1, 0.35)], doc=doc, name="TaperedSpring")
