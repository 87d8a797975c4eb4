"""Small helpers the examples share: parametric sketches built from Part geometry."""

import FreeCAD as App
import Part

V = App.Vector

#: Sketch placements: the XY plane, and the XZ plane (sketch y goes up along global Z).
XY = App.Placement()
XZ = App.Placement(V(0, 0, 0), App.Rotation(V(1, 0, 0), 90))


def sketch(doc, name, geometry, placement=XY):
    """A Sketcher sketch holding ``geometry`` (Part curves), joined end to end by coincidences."""
    import Sketcher

    sk = doc.addObject("Sketcher::SketchObject", name)
    sk.Placement = placement
    for g in geometry:
        sk.addGeometry(g, False)
    n = len(geometry)
    if n > 1:
        closed = (geometry[-1].EndPoint - geometry[0].StartPoint).Length < 1e-9 if hasattr(geometry[0], "StartPoint") else False
        for i in range(n - 1):
            sk.addConstraint(Sketcher.Constraint("Coincident", i, 2, i + 1, 1))
        if closed:
            sk.addConstraint(Sketcher.Constraint("Coincident", n - 1, 2, 0, 1))
    return sk


def polygon(points):
    """Closed polygon as line segments."""
    pts = [V(*p) for p in points]
    return [Part.LineSegment(a, b) for a, b in zip(pts, pts[1:] + pts[:1])]


def circle(r, center=(0, 0, 0)):
    return [Part.Circle(V(*center), V(0, 0, 1), r)]
