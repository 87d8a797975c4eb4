"""A space-truss node: a chord running through it (two members along X), two web diagonals
rising from it and two lateral braces, six members of two sizes meeting at one point. The holes
between neighbouring members are the faces of the hull of their directions (here four triangles
above and one four-sided hole below, where chord and braces lie level), each filled by quads
joined exactly G1 to the bridges between the members."""

import FreeCAD as App

import GenCone

TITLE = "Truss node, six members (BranchedCone, junction of valence 6)"
V = App.Vector


def build(doc):
    ends = [("ChordLeft", V(-60, 0, 0)), ("ChordRight", V(60, 0, 0)), ("DiagonalLeft", V(-35, 0, 35)),
            ("DiagonalRight", V(35, 0, 35)), ("BraceFront", V(0, -45, 0)), ("BraceBack", V(0, 45, 0))]
    members = []
    for name, far in ends:
        line = doc.addObject("Part::Line", name)
        line.X2, line.Y2, line.Z2 = far.x, far.y, far.z
        members.append(line)
    radii = [5.0, 5.0, 3.5, 3.5, 3.0, 3.0]
    sections = []
    for (name, _), r in zip(ends, radii):
        circle = doc.addObject("Part::Circle", name + "Section")
        circle.Radius = r
        sections.append(circle)
    doc.recompute()
    return GenCone.make_branched_cone(members, sections, doc=doc, name="TrussNode")
