"""Two pipes joined smoothly: each pipe is the cone it is alone, and a cubic bridge from the end
of the first to the start of the second meets both G1 (ConeJunction's Method Bridge; Method
Concatenation interpolates both cones' point matrices by one C2 surface, thesis III.2.3.1)."""

import Part

import GenCone
from _sketch import XZ, V, circle, sketch

TITLE = "Pipe junction (ConeJunction)"


def build(doc):
    first_path = sketch(doc, "FirstPipe", [Part.LineSegment(V(0, 0, 0), V(0, 60, 0))], XZ)
    second_path = sketch(doc, "SecondPipe", [Part.LineSegment(V(40, 100, 0), V(90, 160, 0))], XZ)
    first_section = sketch(doc, "FirstSection", circle(10))
    second_section = sketch(doc, "SecondSection", circle(14))
    doc.recompute()
    first = GenCone.make_cone(first_path, first_section, doc=doc, name="FirstCone")
    second = GenCone.make_cone(second_path, second_section, profile=[(0, 1), (1, 0.6)], doc=doc, name="SecondCone")
    return GenCone.make_junction(first, second, name="PipeJunction")
