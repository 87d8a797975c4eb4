"""Shared helpers of the headless FreeCAD tests: sketches and analytic measurements."""

import math

import FreeCAD
import Part

V = FreeCAD.Vector
XZ = FreeCAD.Placement(V(0, 0, 0), FreeCAD.Rotation(V(1, 0, 0), 90))


#: The examples in examples/ (each module's build(doc) makes its cone), in the README's order.
EXAMPLES = ["vase", "twisted_bar", "ring", "tapered_spring", "horn", "picture_frame", "handrail",
            "duct_transition", "oval_vase", "pipe_junction"]


def sketch(doc, name, geometry, placement=None):
    sk = doc.addObject("Sketcher::SketchObject", name)
    if placement is not None:
        sk.Placement = placement
    for g in geometry:
        sk.addGeometry(g, False)
    doc.recompute()
    return sk


def line_sketch(doc, length=100.0, name="Axis"):
    """A sketch in the XZ plane holding one line from the origin up the Z axis."""
    return sketch(doc, name, [Part.LineSegment(V(0, 0, 0), V(0, length, 0))], XZ)


def circle_sketch(doc, radius=10.0, name="Circle"):
    return sketch(doc, name, [Part.Circle(V(0, 0, 0), V(0, 0, 1), radius)])


def square_wire(half):
    pts = [V(-half, -half, 0), V(half, -half, 0), V(half, half, 0), V(-half, half, 0)]
    return Part.makePolygon(pts + pts[:1])


def lateral_faces(shape):
    return [f for f in shape.Faces if f.Surface.__class__.__name__ == "BSplineSurface"]


def surface_samples(face, n=40):
    """Points of a face on an n x n grid of its parameter range (OCC's own evaluation)."""
    u0, u1, v0, v1 = face.ParameterRange
    pts = []
    for i in range(n):
        u = u0 + (u1 - u0) * i / (n - 1)
        for j in range(n):
            v = v0 + (v1 - v0) * j / (n - 1)
            pts.append(face.Surface.value(u, v))
    return pts


def distance_to_curve(edge, point):
    """Distance from a point to an edge, by OCC's projection onto the edge's curve."""
    curve = edge.Curve
    t = curve.parameter(point)
    t = min(max(t, edge.FirstParameter), edge.LastParameter)
    best = (curve.value(t) - point).Length
    for end in (edge.FirstParameter, edge.LastParameter):
        best = min(best, (curve.value(end) - point).Length)
    return best


def frustum_volume(h, r0, r1):
    return math.pi * h / 3.0 * (r0 * r0 + r0 * r1 + r1 * r1)


def wave():
    """A 3D B-spline through 8 points of a wave (the ray-casting tests' and bench_raycast's spine)."""
    curve = Part.BSplineCurve()
    curve.interpolate([V(12 * i, 6 * math.sin(0.9 * i), 4 * math.cos(0.7 * i)) for i in range(8)])
    return curve.toShape()


def wavy_ring(radius, height=0.8):
    """A closed 3D section: a circle whose z waves twice round it (swept with a third profile)."""
    pts = [V(radius * math.cos(a), radius * math.sin(a), height * math.cos(2 * a))
           for a in (2 * math.pi * k / 24 for k in range(24))]
    curve = Part.BSplineCurve()
    curve.interpolate(pts, PeriodicFlag=True)
    return curve.toShape()
