"""Mass properties as FreeCAD's own tools read them (issue 16, item 3): ``Shape.Volume``,
``Shape.Area`` and ``Shape.CenterOfMass`` of cones against closed forms, to 1e-6 relative.

OCC integrates a face with one Gauss rule per direction over the whole face (see the face-size
rule in GenCone.occ.build); these cases would be 1e-3 off without that rule."""

import math

import numpy as np
import FreeCAD
import Part
import pytest

from GenCone.core import cone as cone_module
from GenCone.occ import build_shape, cone_spec
from GenCone.occ import build as occ_build

V = FreeCAD.Vector


def closed_spine(height=8.0):
    """A closed periodic B-spline through 8 points (FreeCAD's own interpolation); 3D unless
    ``height`` is 0."""
    pts = [V(30 * math.cos(t), 30 * math.sin(t) + 5 * math.sin(2 * t), height * math.sin(3 * t))
           for t in np.linspace(0, 2 * math.pi, 9)[:-1]]
    curve = Part.BSplineCurve()
    curve.interpolate(pts, PeriodicFlag=True)
    return curve.toShape()


def rectangle(w, h):
    pts = [V(-w / 2, -h / 2, 0), V(w / 2, -h / 2, 0), V(w / 2, h / 2, 0), V(-w / 2, h / 2, 0)]
    return Part.makePolygon(pts + pts[:1])


def curve_centroid(edge, n=4000):
    """(1/L) integral of C(s) ds, by Gauss-Legendre on each of n pieces of the edge's range
    (OCC's own evaluation of the curve, no GenCone code)."""
    x, w = np.polynomial.legendre.leggauss(8)
    t0, t1 = edge.ParameterRange
    cuts = np.linspace(t0, t1, n + 1)
    total, length = np.zeros(3), 0.0
    for a, b in zip(cuts[:-1], cuts[1:]):
        for xi, wi in zip(x, w):
            t = 0.5 * (a + b) + 0.5 * (b - a) * xi
            speed = edge.derivative1At(t).Length * wi * 0.5 * (b - a)
            total += speed * np.array(tuple(edge.valueAt(t)))
            length += speed
    return total / length, length


def relative(a, b):
    return abs(a / b - 1)


@pytest.mark.parametrize("height", [8.0, 0.0])
def test_rectangle_ring_along_a_closed_spline(height):
    """A 2x6 rectangle centred on a closed spline, rotation-minimizing (the issue's case: OCC's
    volume was 1.7 % low on faces of 56 spans): V = A L (Pappus). On the planar spline the frame
    does not turn about the tangent, so the lateral area is perimeter x L too (the section is
    centrally symmetric); round the 3D one the frame's closing twist is spread along it, which
    moves the section's points along their planes and adds area."""
    spine = closed_spine(height)
    shape, _ = build_shape(cone_spec(spine, rectangle(2.0, 6.0), frame="RotationMinimizing", tolerance=1e-6))
    L = spine.Length
    print("rectangle ring: volume %.2e, area %.2e" % (relative(shape.Volume, 12 * L), relative(shape.Area, 16 * L)))
    assert relative(shape.Volume, 12.0 * L) < 1e-6
    if height == 0:
        assert relative(shape.Area, 16.0 * L) < 1e-6


def test_round_tube_along_a_closed_3d_spline():
    """A circle r = 2 round the same closed spline (Frenet): V = pi r^2 L, A = 2 pi r L, and the
    centre of mass is the spine's centroid (the section is isotropic and the integral of the
    curvature vector round a closed curve is 0)."""
    spine = closed_spine()
    shape, _ = build_shape(cone_spec(spine, Part.makeCircle(2.0), tolerance=1e-6))
    centroid, L = curve_centroid(spine)
    assert relative(L, spine.Length) < 1e-9
    assert relative(shape.Volume, math.pi * 4 * L) < 1e-6
    assert relative(shape.Area, 4 * math.pi * L) < 1e-6
    com = np.array(tuple(shape.CenterOfMass))
    assert np.linalg.norm(com - centroid) < 1e-6 * 30.0


def test_torus():
    """A circle r = 3 round a circle R = 20: V = 2 pi^2 R r^2, A = 4 pi^2 R r, centre at the axis."""
    ring = Part.makeCircle(20.0, V(1, 2, 3), V(0, 0, 1))
    shape, _ = build_shape(cone_spec(ring, Part.makeCircle(3.0), tolerance=1e-6))
    assert relative(shape.Volume, 2 * math.pi ** 2 * 20 * 9) < 1e-6
    assert relative(shape.Area, 4 * math.pi ** 2 * 20 * 3) < 1e-6
    assert (shape.CenterOfMass - V(1, 2, 3)).Length < 1e-6 * 20


def test_frustum_volume_area_and_centre_of_mass():
    h, r0, r1 = 60.0, 10.0, 4.0
    shape, _ = build_shape(cone_spec(Part.makeLine(V(0, 0, 0), V(0, 0, h)), Part.makeCircle(r0),
                                     profile=[(0, 1), (1, r1 / r0)], tolerance=1e-6))
    volume = math.pi * h * (r0 * r0 + r0 * r1 + r1 * r1) / 3
    area = math.pi * (r0 + r1) * math.hypot(h, r0 - r1) + math.pi * (r0 * r0 + r1 * r1)
    z = h * (r0 * r0 + 2 * r0 * r1 + 3 * r1 * r1) / (4 * (r0 * r0 + r0 * r1 + r1 * r1))
    assert relative(shape.Volume, volume) < 1e-6
    assert relative(shape.Area, area) < 1e-6
    assert abs(shape.CenterOfMass.z - z) < 1e-6 * h and math.hypot(shape.CenterOfMass.x, shape.CenterOfMass.y) < 1e-6 * h


def test_elliptic_tube_along_an_arc_with_planar_caps():
    """An ellipse 4 x 1.5 swept along a quarter circle of radius 40 (Frenet: the ellipse's axes
    in the normal and binormal directions), planar caps: V = pi a b L (Pappus, the centroid on
    the arc), lateral area = perimeter L (the ellipse is centrally symmetric)."""
    arc = Part.ArcOfCircle(Part.Circle(V(0, 0, 0), V(0, 0, 1), 40.0), 0.0, math.pi / 2).toShape()
    ellipse = Part.Ellipse(V(0, 0, 0), 4.0, 1.5).toShape()
    shape, _ = build_shape(cone_spec(arc, Part.Wire(ellipse), tolerance=1e-6))
    L = arc.Length
    assert relative(shape.Volume, math.pi * 4.0 * 1.5 * L) < 1e-6
    caps = [f for f in shape.Faces if isinstance(f.Surface, Part.Plane)]
    assert len(caps) == 2 and all(relative(f.Area, math.pi * 6.0) < 1e-6 for f in caps)
    lateral = sum(f.Area for f in shape.Faces if not isinstance(f.Surface, Part.Plane))
    assert relative(lateral, ellipse.Length * L) < 1e-6


def test_the_face_size_rule_is_what_keeps_the_volume(monkeypatch):
    """The same rectangle ring with faces of 3x the spans the rule allows (POINTS_PER_SPAN 1
    instead of 3): OCC's volume moves off by far more than 1e-6, so the rule is what holds it.
    Sampled for the Tolerance alone (AngularTolerance out of the way): the normals' criterion
    adds samples, whose smoother faces OCC integrates better even with 3x the spans. The
    spline's knots are sampled across (KINK_SPANS infinite: no kink is an edge), so the surface
    is one of many spans (494 knots; with the kinks kept, as by default at this Tolerance, it
    has 337, in faces cut at the kinks, and OCC's volume holds to 2.4e-10 with either rule)."""
    spine = closed_spine()
    spec = cone_spec(spine, rectangle(2.0, 6.0), frame="RotationMinimizing", tolerance=1e-6, angular_tolerance=1.0)
    monkeypatch.setattr(cone_module, "KINK_SPANS", math.inf)
    # the first counts without their margin over the error law (FIRST_MARGIN): samples as
    # sparse as the Tolerance allows, the faces OCC finds hardest to integrate (with the
    # margin, 3x the spans is 9.0e-7 off)
    monkeypatch.setattr(cone_module, "FIRST_MARGIN", 1.0)
    _, geometry = build_shape(spec, check=False, guard=False)
    assert len(geometry.segments) == 1 and len(geometry.patches[0].u_knots) > 400
    exact = 12.0 * spine.Length
    good = occ_build.cone_shape(geometry).Volume
    saved = occ_build.POINTS_PER_SPAN
    try:
        occ_build.POINTS_PER_SPAN = 1
        coarse = occ_build.cone_shape(geometry).Volume
    finally:
        occ_build.POINTS_PER_SPAN = saved
    print("rule: %.2e, 3x the spans: %.2e" % (relative(good, exact), relative(coarse, exact)))
    assert relative(good, exact) < 1e-6 < relative(coarse, exact)


@pytest.mark.parametrize("spans, degree", [(1, 1), (1, 3), (3, 5), (40, 5)])
def test_faces_get_enough_gauss_points_for_their_spans_across(spans, degree):
    """The rule as OCC sees a surface: every face of it holds at most N / POINTS_PER_SPAN spans in each
    direction, N = min(61, max(8, 2 (d_v + 1) n_v)) the points OCC's rule takes (knots were
    inserted along v where N was too small for 15 section spans)."""
    u_knots = list(np.linspace(0, 1, 16))  # 15 spans across, cubic
    v_knots = list(np.linspace(0, 1, spans + 1))
    surface = Part.BSplineSurface()
    nu, nv = 15 + 3, spans + degree
    poles = [[(i, j, math.sin(i + j)) for j in range(nv)] for i in range(nu)]
    surface.buildFromPolesMultsKnots(poles, [4] + [1] * 14 + [4], [degree + 1] + [1] * (spans - 1) + [degree + 1],
                                     u_knots, v_knots, False, False, 3, degree)
    ranges = occ_build.face_ranges(surface)
    n = min(61, max(8, 2 * max(4, (surface.VDegree + 1) * (surface.NbVKnots - 1))))
    assert surface.VDegree >= 3  # simple knots stay C2
    for u0, u1, v0, v1 in ranges:
        across = sum(1 for k in surface.getUKnots() if u0 < k <= u1)
        along = sum(1 for k in surface.getVKnots() if v0 < k <= v1)
        per_span = occ_build.POINTS_PER_SPAN
        assert per_span * across <= n and per_span * along <= n


def rounded_square(count=24):
    """A closed cubic B-spline (the sketcher's periodic B-spline: simple uniform knots, C2 at
    each) by ``count`` poles on a squircle, centrally symmetric, and its area by the trapezoid
    rule on 48 000 points of it (a smooth periodic integrand: far below 1e-9)."""
    angles = np.linspace(0, 2 * math.pi, count, endpoint=False)
    root = lambda x: math.copysign(abs(x) ** 0.5, x)  # noqa: E731
    points = [V(3 * root(math.cos(a)), 3 * root(math.sin(a)), 0) for a in angles]
    curve = Part.BSplineCurve()
    curve.buildFromPolesMultsKnots(points, [1] * (count + 1), list(range(count + 1)), True, 3)
    ts = np.linspace(0, count, 48000, endpoint=False)
    xy = np.array([[p.x, p.y] for p in (curve.value(float(t)) for t in ts)])
    area = 0.5 * abs(np.sum(xy[:, 0] * np.roll(xy[:, 1], -1) - np.roll(xy[:, 0], -1) * xy[:, 1]))
    return curve.toShape(), area


@pytest.mark.parametrize("per_span", [None, 4])
def test_a_cubic_spline_section_along_an_arc(monkeypatch, per_span):
    """A section drawn as a cubic periodic B-spline (C2 at its 24 knots, a rounded square) swept
    along a quarter circle of radius 40, planar caps: V = A L (Pappus, the centroid on the arc),
    lateral area = perimeter L. Its faces get POINTS_PER_C2_SPAN Gauss points a span round the
    section (2 spans a face); at 4 points a span (more than C4 sections need, ``per_span`` 4) the
    volume is off by more than 1e-6 (3e-5), so the rule is what holds it."""
    if per_span:
        monkeypatch.setattr(occ_build, "POINTS_PER_C2_SPAN", per_span)
    arc = Part.ArcOfCircle(Part.Circle(V(0, 0, 0), V(0, 0, 1), 40.0), 0.0, math.pi / 2).toShape()
    section, area = rounded_square()
    shape, _ = build_shape(cone_spec(arc, Part.Wire(section), tolerance=1e-6))
    L = arc.Length
    if per_span:
        assert relative(shape.Volume, area * L) > 1e-6
        return
    assert relative(shape.Volume, area * L) < 1e-6
    lateral = sum(f.Area for f in shape.Faces if not isinstance(f.Surface, Part.Plane))
    assert relative(lateral, section.Length * L) < 1e-6
    # the caps, bounded by one edge per face round (FreeCAD's own Part.Face of the section is
    # 1.4e-4 off: one rule over its 24 spans)
    caps = [f for f in shape.Faces if isinstance(f.Surface, Part.Plane)]
    assert len(caps) == 2 and all(relative(f.Area, area) < 1e-6 for f in caps)
    assert relative(shape.Area, section.Length * L + 2 * area) < 1e-6


def test_a_tube_cut_round_its_section_shares_its_edges_without_sewing(monkeypatch):
    """The same rounded square along the quarter circle, its one surface cut into a grid of 12
    faces round by 2 along: the faces share every cut edge, and the two columns where the grid
    closes round the section share the seam edge of the periodic surface, so the solid is made
    without sewing (the general path, which cuts and sews the faces, is not taken: ``_faces``
    raises here). It is the solid the sewing makes: valid for BRepCheck and OCC's boolean check,
    the same edges, vertices and volume (Pappus)."""
    arc = Part.ArcOfCircle(Part.Circle(V(0, 0, 0), V(0, 0, 1), 40.0), 0.0, math.pi / 2).toShape()
    section, area = rounded_square()
    spec = cone_spec(arc, Part.Wire(section), tolerance=1e-6)
    _, geometry = build_shape(spec, check=False, guard=False)

    def sewn_only(*args, **kwargs):
        raise AttributeError("the faces of one surface could not share their edges")

    with monkeypatch.context() as patch:
        patch.setattr(occ_build, "_grid_pieces", sewn_only)  # the faces cut and sewn instead
        sewn = occ_build.cone_shape(geometry)

    def unexpected(*args, **kwargs):
        raise AssertionError("the faces were cut to be sewn")

    monkeypatch.setattr(occ_build, "_faces", unexpected)
    shape = occ_build.cone_shape(geometry)
    lateral = [f for f in shape.Faces if not isinstance(f.Surface, Part.Plane)]
    assert len(lateral) == 24 and len({f.ParameterRange[:2] for f in lateral}) == 12
    assert shape.ShapeType == "Solid" and shape.isValid() and shape.isClosed()
    shape.check(True)
    assert len(shape.Edges) == len(sewn.Edges) and len(shape.Vertexes) == len(sewn.Vertexes)
    assert all(len(shape.ancestorsOfType(e, Part.Face)) == 2 for e in shape.Edges)
    assert relative(shape.Volume, area * arc.Length) < 1e-6
    assert abs(shape.Volume - sewn.Volume) < 1e-12 * shape.Volume
