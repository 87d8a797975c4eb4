"""A picture frame: a moulding section swept around a closed rectangle with sharp corners. The
corners are mitred exactly as Klok and Post do (thesis II.1): the section is carried from one
bisector plane to the next, so every face is planar and the four pieces meet at 45 degrees."""

import GenCone
from _sketch import V, polygon, sketch

TITLE = "Picture frame (mitred corners)"

# a moulding: flat back, a rebate on the inside, a bevel on the outer top edge
MOULDING = [(-8, -3, 0), (8, -3, 0), (8, 2, 0), (5, 6, 0), (-4, 6, 0), (-4, 1, 0), (-8, 1, 0)]


def build(doc):
    outline = sketch(doc, "FrameOutline", polygon([(0, 0, 0), (160, 0, 0), (160, 110, 0), (0, 110, 0)]))
    section = sketch(doc, "FrameMoulding", polygon(MOULDING))
    doc.recompute()
    return GenCone.make_cone(outline, section, frame="RotationMinimizing", doc=doc, name="PictureFrame")
