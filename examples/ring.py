"""A ring: a section swept once around a closed circular trajectory. No caps: the cone closes
on itself into a torus-like solid, here with an elliptic section."""

import Part

import GenCone
from _sketch import V, sketch

TITLE = "Ring on a closed circle"


def build(doc):
    path = sketch(doc, "RingPath", [Part.Circle(V(0, 0, 0), V(0, 0, 1), 50)])
    section = sketch(doc, "RingSection", [Part.Ellipse(V(0, 0, 0), 10, 6)])
    doc.recompute()
    return GenCone.make_cone(path, section, doc=doc, name="Ring")
