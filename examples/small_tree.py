"""A small tree drawn as one sketch: a trunk that forks twice, one of its limbs bent (an arc);
every fork is a Y junction closed G1, the twigs end in caps."""

import math

import Part

import GenCone
from _sketch import V, circle, sketch, tree_sketch

TITLE = "Small tree (BranchedCone from one sketch)"


def build(doc):
    def step(p, heading, length):
        a = math.radians(heading)
        return p + V(length * math.cos(a), length * math.sin(a), 0)

    base, fork = V(0, -30, 0), V(0, 0, 0)
    geometry = [Part.LineSegment(base, fork)]
    left = step(fork, 125, 28)
    geometry.append(Part.LineSegment(fork, left))
    # the right limb bends: an arc from the fork, leaving at 55 degrees
    right_end = step(fork, 40, 28)
    through = step(fork, 58, 15)
    geometry.append(Part.Arc(fork, through, right_end))
    for p, heading in ((left, 125), (right_end, 25)):
        for turn in (-32, 32):
            geometry.append(Part.LineSegment(p, step(p, heading + turn, 18)))
    tree = tree_sketch(doc, "Tree", geometry)
    section = sketch(doc, "TreeSection", circle(2.2))
    doc.recompute()
    return GenCone.make_branched_cone([tree], section, doc=doc, name="SmallTree", tolerance=0.001)
