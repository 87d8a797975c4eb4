"""A Y pipe fitting: three straight pipes drawn as one sketch, meeting at a node; the branched
cone closes the junction with patches joined G1 to the pipes (thesis VII)."""

import math

import Part

import GenCone
from _sketch import V, circle, sketch, tree_sketch

TITLE = "Y pipe fitting (BranchedCone)"


def build(doc):
    def at(angle, length):
        a = math.radians(angle)
        return V(length * math.cos(a), length * math.sin(a), 0)

    node = V(0, 0, 0)
    tree = tree_sketch(doc, "Pipes", [Part.LineSegment(at(180, 60), node), Part.LineSegment(node, at(40, 60)),
                                 Part.LineSegment(node, at(-55, 50))])
    section = sketch(doc, "PipeSection", circle(8))
    doc.recompute()
    return GenCone.make_branched_cone([tree], section, doc=doc, name="YFitting")
