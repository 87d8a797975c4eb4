"""A duct transition: a square section morphs into a circle along a bend (thesis III.2.3.2),
the kind of part made in sheet metal between a square fan outlet and a round pipe."""

import math

import Part

import GenCone
from _sketch import XZ, V, circle, polygon, sketch

TITLE = "Duct transition (square to circle)"


def build(doc):
    bend = sketch(doc, "DuctPath", [
        Part.LineSegment(V(0, 0, 0), V(0, 40, 0)),
        Part.Arc(V(0, 40, 0), V(60 - 60 * math.cos(math.pi / 4), 40 + 60 * math.sin(math.pi / 4), 0), V(60, 100, 0)),
    ], XZ)
    square = sketch(doc, "DuctSquare", polygon([(-25, -25, 0), (25, -25, 0), (25, 25, 0), (-25, 25, 0)]))
    round_ = sketch(doc, "DuctRound", circle(22))
    doc.recompute()
    return GenCone.make_cone(bend, square, sections=[(1.0, round_)], doc=doc, name="DuctTransition")
