"""A handrail along a spiral stair: the rail's profile stays upright (FrameMode UpVector, the
binormal as close as possible to +Z) while it climbs a helix, as FreeCAD's Binormal sweep mode
does; a Frenet frame would lean the profile towards the stair's axis."""

import GenCone
from _sketch import V, polygon, sketch

TITLE = "Handrail (UpVector frame)"

# a rounded-top rail profile, taller than wide (local y goes up)
PROFILE = [(-3, -5, 0), (3, -5, 0), (3, 3, 0), (1.5, 5, 0), (-1.5, 5, 0), (-3, 3, 0)]


def build(doc):
    helix = doc.addObject("Part::Helix", "StairHelix")
    helix.Pitch = 300
    helix.Height = 450
    helix.Radius = 120
    section = sketch(doc, "RailProfile", polygon(PROFILE))
    doc.recompute()
    return GenCone.make_cone(helix, section, frame="UpVector", up=(0, 0, 1), doc=doc, name="Handrail")
