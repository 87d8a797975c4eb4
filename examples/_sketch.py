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
    # Constrain the vertices that really touch: the sketch stores every arc counter-clockwise,
    # so an arc drawn clockwise has its start and end swapped once it is in the sketch.
    stored = sk.Geometry
    n = len(stored)
    pairs = [(i, i + 1) for i in range(n - 1)] + ([(n - 1, 0)] if n > 2 else [])
    for i, j in pairs:
        if not hasattr(stored[i], "StartPoint") or not hasattr(stored[j], "StartPoint"):
            continue
        gap, pa, pb = min(((sk.getPoint(i, pa) - sk.getPoint(j, pb)).Length, pa, pb)
                          for pa in (1, 2) for pb in (1, 2))
        if gap < 1e-6:
            sk.addConstraint(Sketcher.Constraint("Coincident", i, pa, j, pb))
    return sk


def polygon(points):
    """Closed polygon as line segments."""
    pts = [V(*p) for p in points]
    return [Part.LineSegment(a, b) for a, b in zip(pts, pts[1:] + pts[:1])]


def circle(r, center=(0, 0, 0)):
    return [Part.Circle(V(*center), V(0, 0, 1), r)]


def tree_sketch(doc, name, geometry, placement=XY):
    """A sketch of a tree's edges as drawn (no constraints: three edges meeting at a node would
    make :func:`sketch`'s chain of coincidences redundant)."""
    sk = doc.addObject("Sketcher::SketchObject", name)
    sk.Placement = placement
    for g in geometry:
        sk.addGeometry(g, False)
    return sk
