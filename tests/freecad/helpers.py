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


def _spans(knots, lo, hi):
    cuts = [lo] + [k for k in knots if lo + 1e-12 < k < hi - 1e-12] + [hi]
    return list(zip(cuts[:-1], cuts[1:]))


def flux_volume(shape, points=12):
    """The volume a closed shell bounds, (1/3) times the flux of the position through its faces,
    integrated independently of OCC's mass properties: Gauss-Legendre with ``points`` points on
    every knot span of each face's parameter rectangle (exact for polynomial patches of degree
    up to about 2 points / 3), the surfaces read by OCC's evaluation (value, first derivatives);
    a plane's face by its area. Raises AssertionError on a curved face whose domain is not its
    parameter rectangle (its area by this rule and OCC's differ), which this rule cannot take."""
    import numpy as np

    x, w = np.polynomial.legendre.leggauss(points)
    total = 0.0
    for face in shape.Faces:
        surface = face.Surface
        sign = -1.0 if face.Orientation == "Reversed" else 1.0
        u0, u1, v0, v1 = face.ParameterRange
        if isinstance(surface, Part.Plane):
            normal = face.normalAt(0.5 * (u0 + u1), 0.5 * (v0 + v1))
            total += normal.dot(surface.Position) * face.Area / 3.0
            continue
        knots = [getattr(surface, name)() if hasattr(surface, name) else [] for name in ("getUKnots", "getVKnots")]
        flux = area = 0.0
        for a, b in _spans(knots[0], u0, u1):
            for c, d in _spans(knots[1], v0, v1):
                scale = 0.25 * (b - a) * (d - c)
                for xi, wi in zip(x, w):
                    u = a + 0.5 * (b - a) * (xi + 1.0)
                    for yj, wj in zip(x, w):
                        v = c + 0.5 * (d - c) * (yj + 1.0)
                        normal = surface.getDN(u, v, 1, 0).cross(surface.getDN(u, v, 0, 1))
                        flux += wi * wj * scale * surface.value(u, v).dot(normal)
                        area += wi * wj * scale * normal.Length
        assert abs(area - face.Area) <= 1e-3 * face.Area, "a face whose domain is not its parameter rectangle"
        total += sign * flux / 3.0
    return total


def well_shaped_crossings(solid, mesh, near, length):
    """(the faces of ``solid`` that ``mesh``'s first 12 crossings lie on, within ``near``; the
    crossings of those faces meshed again alone with triangles at most ``length`` long), or
    ((), 0) when ``mesh`` does not cross itself. OCC's mesher makes sliver triangles on long
    thin faces that cross each other where the faces do not; a crossing of the surface crosses
    in a mesh of well-shaped triangles too (only the faces involved: the whole solid would be
    millions of triangles)."""
    import MeshPart

    pairs = mesh.getSelfIntersections()
    if not pairs:
        return (), 0
    faces = set()
    for pair in pairs[:12]:
        for point in pair[2:]:
            faces |= {i for i, f in enumerate(solid.Faces) if f.distToShape(Part.Vertex(point))[0] < near}
    faces = tuple(sorted(faces))
    fine = MeshPart.meshFromShape(Shape=Part.Compound([solid.Faces[i] for i in faces]), MaxLength=length)
    return faces, len(fine.getSelfIntersections())
