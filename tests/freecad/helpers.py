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


def gauss_nodes(knots, lo, hi, per_span, cap=None):
    """Gauss-Legendre nodes and weights on [lo, hi], ``per_span`` on each knot span (fewer, at
    least 2, past ``cap`` nodes in all)."""
    import numpy as np

    k = np.asarray(knots, dtype=float)
    k = k[(k > lo + 1e-12) & (k < hi - 1e-12)]
    bounds = np.concatenate([[lo], k, [hi]])
    if cap is not None:
        per_span = max(2, min(per_span, cap // (len(bounds) - 1)))
    x, w = np.polynomial.legendre.leggauss(per_span)
    a, b = bounds[:-1, None], bounds[1:, None]
    return (a + (b - a) * 0.5 * (x + 1.0)).ravel(), ((b - a) * 0.5 * w).ravel()


def flux_properties(shape, points=None, cap=None, origin=None):
    """(volume, area of the curved faces) of a closed shell, integrated independently of OCC's
    mass properties: the volume is (1/3) times the flux of the position (less ``origin``)
    through its faces, both by Gauss-Legendre on every knot span of each face's parameter
    rectangle, ``points`` a span (None: enough for each direction's degree p, 3p/2 + 1, 4 more
    on a rational surface; fewer, at least 2, past ``cap`` nodes a direction), the surfaces
    read by OCC's evaluation (value, first derivatives); a plane's face by its area. Raises
    AssertionError on a curved face whose domain is not its parameter rectangle (its area by
    this rule and OCC's differ), which this rule cannot take."""
    origin = FreeCAD.Vector(0, 0, 0) if origin is None else origin
    total = lateral = 0.0
    for face in shape.Faces:
        surface = face.Surface
        u0, u1, v0, v1 = face.ParameterRange
        if isinstance(surface, Part.Plane):
            normal = face.normalAt(0.5 * (u0 + u1), 0.5 * (v0 + v1))
            total += normal.dot(surface.Position - origin) * face.Area
            continue
        sign = -1.0 if face.Orientation == "Reversed" else 1.0
        rational = bool(getattr(surface, "isURational", lambda: False)() or
                        getattr(surface, "isVRational", lambda: False)())
        nodes = []
        for knots, degree, lo, hi in (("getUKnots", "UDegree", u0, u1), ("getVKnots", "VDegree", v0, v1)):
            count = points or (3 * getattr(surface, degree, 3)) // 2 + (4 if rational else 1)
            nodes.append(gauss_nodes(getattr(surface, knots)() if hasattr(surface, knots) else [], lo, hi, count, cap))
        (us, wu), (vs, wv) = nodes
        flux = area = 0.0
        for u, a in zip(us.tolist(), wu.tolist()):
            for v, b in zip(vs.tolist(), wv.tolist()):
                normal = surface.getDN(u, v, 1, 0).cross(surface.getDN(u, v, 0, 1))
                flux += a * b * (surface.value(u, v) - origin).dot(normal)
                area += a * b * normal.Length
        assert abs(area - face.Area) <= 1e-3 * face.Area, "a face whose domain is not its parameter rectangle"
        total += sign * flux
        lateral += area
    return total / 3.0, lateral


def flux_volume(shape, points=12):
    """The volume of :func:`flux_properties`, ``points`` Gauss points a knot span (exact for
    polynomial patches of degree up to about 2 points / 3)."""
    return flux_properties(shape, points)[0]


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
