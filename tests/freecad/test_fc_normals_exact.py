"""Normals within AngularTolerance of the exact cone's on cones that are not round tubes
(issue 17): frustums and a curved-profile cone of revolution, twisted ellipses and rectangles,
an ellipse round a circular arc, a rectangle along a helix (Frenet and UpVector), two profiles.

Every cone is built as a user would (``GenCone.make_cone`` in a document, recompute), and its
lateral faces are read with OCC alone: points and normals (``Face.normalAt``, which follows
the face's orientation) on a 40 x 40 grid of each face's parameters plus the middles of its
knot spans. The exact cone is written in closed form in ``exact_cones.py`` from the sweep's
definition (no GenCone code); each sample is matched to the foot of its perpendicular on the
exact surface (Gauss-Newton), where the exact outward normal is S_z x S_t. The angle is
signed: a face whose orientation is not outward fails (angle near pi), so the solids'
orientation is tested too. Asserted at AngularTolerance 1e-4 (the default) and 1e-5:
measured angle <= AngularTolerance, measured angle <= the object's AngleErrorBound (the bound
must cover what OCC measures), distance to the exact cone <= Tolerance (and <= ErrorBound).

The references are tested first: OCC's own cylinder, cone and torus against the same closed
forms (1e-12), the closed-form derivatives against differences, the helix' closed-form Frenet
frame against its definition, and the helix trajectory built here against the closed form.

Run with ``-s`` to see every case's figures.
"""

import math
import time

import numpy as np
import FreeCAD
import Part
import pytest

import GenCone
import exact_cones as ec

V = FreeCAD.Vector
L = 60.0  # length of the straight cones
TOLERANCES = [1e-4, 1e-5]
RESULTS = {}  # (case, angular tolerance) -> figures, printed at the end


# --------------------------------------------------------------------------- inputs and their laws

def linear(a, b):
    """The law through (0, a) and (1, b): a profile of two points is a straight line."""
    return lambda x: (a + (b - a) * x, np.full_like(x, b - a))


ARC_PROFILE = ((0.0, 1.0), (0.5, 1.25), (1.0, 1.0))  # three points of a circular arc, drawn in XY


def circle_through(p, q, r):
    """Centre and radius of the circle through three points of the plane."""
    (ax, ay), (bx, by), (cx, cy) = p, q, r
    d = 2 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by))
    ux = ((ax * ax + ay * ay) * (by - cy) + (bx * bx + by * by) * (cy - ay) + (cx * cx + cy * cy) * (ay - by)) / d
    uy = ((ax * ax + ay * ay) * (cx - bx) + (bx * bx + by * by) * (ax - cx) + (cx * cx + cy * cy) * (bx - ax)) / d
    return (ux, uy), math.hypot(ax - ux, ay - uy)


def arc_law(points):
    """The upper arc of the circle through ``points``: y(x) = yc + sqrt(rho^2 - (x - xc)^2).
    A profile drawn as a curve is read by arc length, but its x is the abscissa along the
    trajectory, so the scale at x is the arc's height over x, whatever the parametrization."""
    (xc, yc), rho = circle_through(*points)

    def law(x):
        w = np.sqrt(rho * rho - (x - xc) ** 2)
        return yc + w, -(x - xc) / w
    return law


POINTS_PROFILE = ((0.0, 1.0), (0.25, 1.3), (0.5, 0.8), (0.75, 1.1), (1.0, 0.9))


def natural_spline_law(points):
    """A profile through points is their uniform cubic spline with natural ends (README,
    ProfilePoints; thesis Annexe 2), p uniform from the first point to the last. With x
    equally spaced, x(p) is linear (a line is its own natural spline), so the scale at x is the
    natural cubic spline of the y values at u = x (n - 1), written here from its definition:
    M_{i-1} + 4 M_i + M_{i+1} = 6 (y_{i+1} - 2 y_i + y_{i-1}), M_0 = M_{n-1} = 0."""
    y = np.array([pt[1] for pt in points], dtype=float)
    n = len(y)
    A = np.zeros((n, n))
    rhs = np.zeros(n)
    A[0, 0] = A[-1, -1] = 1.0
    for i in range(1, n - 1):
        A[i, i - 1:i + 2] = (1.0, 4.0, 1.0)
        rhs[i] = 6 * (y[i + 1] - 2 * y[i] + y[i - 1])
    M = np.linalg.solve(A, rhs)

    def law(x):
        u = np.asarray(x) * (n - 1)
        i = np.clip(np.floor(u).astype(int), 0, n - 2)
        s = u - i
        val = ((1 - s) * y[i] + s * y[i + 1] + ((1 - s) ** 3 - (1 - s)) * M[i] / 6 + (s ** 3 - s) * M[i + 1] / 6)
        du = (y[i + 1] - y[i] + (1 - 3 * (1 - s) ** 2) * M[i] / 6 + (3 * s * s - 1) * M[i + 1] / 6)
        return val, du * (n - 1)
    return law


def rectangle(hx, hy):
    pts = [V(-hx, -hy, 0), V(hx, -hy, 0), V(hx, hy, 0), V(-hx, hy, 0)]
    return Part.makePolygon(pts + pts[:1])


def ellipse(a, b):
    return Part.Wire(Part.Ellipse(V(0, 0, 0), a, b).toShape())


def axis():
    return Part.makeLine(V(0, 0, 0), V(0, 0, L))


ARC_RADIUS, ARC_ANGLE = 30.0, math.pi / 2


def arc():
    return Part.Edge(Part.ArcOfCircle(Part.Circle(V(0, 0, 0), V(0, 0, 1), ARC_RADIUS), 0.0, ARC_ANGLE))


HELIX = dict(radius=15.0, pitch=30.0, turns=1.5)


def helix_edge(radius, pitch, turns, pieces_per_turn=8, degree=11):
    """The helix (r cos z, r sin z, pitch z / 2 pi) as one B-spline of Bezier pieces of
    ``degree``, each interpolating the helix at Chebyshev-Lobatto points (ends exact, so the
    pieces join; 3.6e-14 mm and 1.7e-11 rad (Frenet normal) from the closed form, tested below).
    FreeCAD's Part::Helix is an approximation 5.6e-7 mm and 3.2e-6 rad (Frenet normal) off the
    exact helix, a third of the 1e-5 tested: it would measure its own error, not the cone's."""
    c = pitch / (2 * math.pi)
    pieces = int(round(pieces_per_turn * turns))
    step = 2 * math.pi * turns / pieces
    u = 0.5 * (1 - np.cos(np.pi * np.arange(degree + 1) / degree))
    bern = np.array([[math.comb(degree, j) * ui ** j * (1 - ui) ** (degree - j) for j in range(degree + 1)]
                     for ui in u])
    poles = []
    for k in range(pieces):
        z = (k + u) * step
        pts = np.stack([radius * np.cos(z), radius * np.sin(z), c * z], 1)
        piece = np.linalg.solve(bern, pts)
        poles.extend(piece if k == 0 else piece[1:])
    curve = Part.BSplineCurve()
    curve.buildFromPolesMultsKnots([V(*p) for p in poles], [degree + 1] + [degree] * (pieces - 1) + [degree + 1],
                                   [k * step for k in range(pieces + 1)], False, degree)
    return curve.toShape()


# --------------------------------------------------------------------------- the cases

CASES = {
    "frustum (circle, linear profile)": (
        lambda: dict(trajectory=axis(), section=Part.makeCircle(10.0), profile=[(0, 1.0), (1, 0.5)]),
        lambda: ec.ExactCone(ec.Straight(L, p1=linear(1.0, 0.5)), ec.Ellipse(10.0, 10.0))),
    "revolution (circle, arc profile curve)": (
        lambda: dict(trajectory=axis(), section=Part.makeCircle(10.0),
                     profile=Part.Arc(*[V(x, y, 0) for x, y in ARC_PROFILE]).toShape()),
        lambda: ec.ExactCone(ec.Straight(L, p1=arc_law(ARC_PROFILE)), ec.Ellipse(10.0, 10.0))),
    "revolution (circle, points profile)": (
        lambda: dict(trajectory=axis(), section=Part.makeCircle(10.0), profile=list(POINTS_PROFILE)),
        lambda: ec.ExactCone(ec.Straight(L, p1=natural_spline_law(POINTS_PROFILE)), ec.Ellipse(10.0, 10.0))),
    "ellipse twisted 360 deg": (
        lambda: dict(trajectory=axis(), section=ellipse(8.0, 4.0), twist=360),
        lambda: ec.ExactCone(ec.Straight(L, twist=360), ec.Ellipse(8.0, 4.0))),
    "rectangle twisted 360 deg": (  # at 90 deg Tolerance alone holds its normals to 1.7e-6
        lambda: dict(trajectory=axis(), section=rectangle(6.0, 3.0), twist=360),
        lambda: ec.ExactCone(ec.Straight(L, twist=360), ec.Rectangle(6.0, 3.0))),
    "ellipse along an arc, Frenet": (
        lambda: dict(trajectory=arc(), section=ellipse(4.0, 2.0), frame="Frenet"),
        lambda: ec.ExactCone(ec.Arc(ARC_RADIUS, ARC_ANGLE), ec.Ellipse(4.0, 2.0))),
    "ellipse along an arc, RotationMinimizing": (
        lambda: dict(trajectory=arc(), section=ellipse(4.0, 2.0), frame="RotationMinimizing"),
        lambda: ec.ExactCone(ec.Arc(ARC_RADIUS, ARC_ANGLE), ec.Ellipse(4.0, 2.0))),
    "rectangle along a helix, Frenet": (
        lambda: dict(trajectory=helix_edge(**HELIX), section=rectangle(2.0, 1.0), frame="Frenet"),
        lambda: ec.ExactCone(ec.Helix(**HELIX), ec.Rectangle(2.0, 1.0))),
    "rectangle along a helix, UpVector Z": (
        lambda: dict(trajectory=helix_edge(**HELIX), section=rectangle(2.0, 1.0), frame="UpVector", up=(0, 0, 1)),
        lambda: ec.ExactCone(ec.Helix(**HELIX), ec.Rectangle(2.0, 1.0))),
    "second profile (circle, P1 and P2 linear)": (
        lambda: dict(trajectory=axis(), section=Part.makeCircle(10.0), profile=[(0, 1.0), (1, 0.6)],
                     profile2=[(0, 0.5), (1, 0.8)]),
        lambda: ec.ExactCone(ec.Straight(L, p1=linear(1.0, 0.6), p2=linear(0.5, 0.8)), ec.Ellipse(10.0, 10.0))),
}


@pytest.fixture(scope="module")
def document():
    d = FreeCAD.newDocument("NormalsExact")
    yield d
    FreeCAD.closeDocument(d.Name)
    if RESULTS:
        print("\n%-44s %7s %9s %9s %9s %9s %6s %6s" % ("case", "angtol", "angle", "bound", "distance", "ErrBound",
                                                      "build", "check"))
        for (name, tol), r in RESULTS.items():
            print("%-44s %7.0e %9.3g %9.3g %9.3g %9.3g %5.2fs %5.2fs   worst at %s" % (
                name, tol, r["angle"], r["bound"], r["distance"], r["error_bound"], r["build"], r["check"], r["where"]))


_BUILT = {}


def built(document, name, angular):
    """The case built at ``angular`` (once for the module) and its measured figures."""
    key = (name, angular)
    if key not in _BUILT:
        inputs, exact = CASES[name]
        t0 = time.time()
        obj = GenCone.make_cone(doc=document, angular_tolerance=angular, name="Cone", **inputs())
        t1 = time.time()
        faces = [f for f in obj.Shape.Faces if isinstance(f.Surface, Part.BSplineSurface)]
        angle, distance, where = ec.measure(exact(), faces)
        _BUILT[key] = obj
        RESULTS[key] = dict(angle=angle, bound=obj.AngleErrorBound, distance=distance, error_bound=obj.ErrorBound,
                            build=t1 - t0, check=time.time() - t1, where=where, faces=len(faces),
                            tolerance=obj.Tolerance, status=obj.Status)
    return RESULTS[key]


@pytest.mark.parametrize("angular", TOLERANCES)
@pytest.mark.parametrize("name", list(CASES))
def test_normals_are_within_the_angular_tolerance_and_the_bound_covers_them(document, name, angular):
    r = built(document, name, angular)
    assert r["status"] == "OK" and r["faces"] > 0
    assert r["angle"] <= angular, r
    assert r["angle"] <= r["bound"], r
    assert r["bound"] <= angular, r


@pytest.mark.parametrize("angular", TOLERANCES)
@pytest.mark.parametrize("name", list(CASES))
def test_points_are_within_the_tolerance_of_the_exact_cone(document, name, angular):
    r = built(document, name, angular)
    assert r["distance"] <= r["tolerance"], r
    assert r["distance"] <= r["error_bound"], r


LOOSE = 1.0  # radians: AngularTolerance out of the way, Tolerance (1e-3 mm) alone holds the surface


@pytest.mark.parametrize("name", list(CASES))
def test_the_tighter_angular_tolerance_is_really_tighter(document, name):
    """The tests above can fail: with Tolerance alone the normals are off by more than 1e-5
    (and the bound covers that too); at 1e-5 the bound is at most 1e-5 and not looser than the
    default's, and the measured angle is below the loose one's."""
    loose, default, tight = (built(document, name, a) for a in (LOOSE, 1e-4, 1e-5))
    assert loose["angle"] > 1e-5 and loose["angle"] <= loose["bound"], loose
    assert tight["bound"] <= 1e-5 and tight["bound"] <= default["bound"] * (1 + 1e-9), (default, tight)
    assert tight["angle"] < loose["angle"], (loose, tight)


DENSE = ["frustum (circle, linear profile)", "second profile (circle, P1 and P2 linear)"]


@pytest.mark.parametrize("name", DENSE)
def test_a_denser_sampling_finds_no_angle_over_the_bound(document, name):
    """The two cases whose bound is closest to what the grid measures (within 1 %), sampled at
    7 points inside every knot span in both directions (plus the grid): still covered, at the
    default and at 1e-5. (The second profile's worst angle at 1e-4 is 11 % over the grid's.)"""
    for angular in TOLERANCES:
        r = built(document, name, angular)
        obj = _BUILT[(name, angular)]
        faces = [f for f in obj.Shape.Faces if isinstance(f.Surface, Part.BSplineSurface)]
        angle, distance, where = ec.measure(CASES[name][1](), faces, per_span=7)
        assert angle <= r["bound"] and angle <= angular, (angle, r["bound"], where)
        assert distance <= r["error_bound"], (distance, r["error_bound"])


THIN = dict(a=10.0, b=1.0, twist=360, length=30.0)


@pytest.mark.parametrize("angular", TOLERANCES)
def test_a_thin_twisted_ellipse_s_normals_are_within_the_bound(document, angular):
    """A 10 x 1 ellipse (radius of curvature b^2 / a = 0.1 mm at the ends of its major axis)
    twisted 360 deg over 30 mm. Failed on 8d7b42a (before the estimate's kappa e term): the bound did not cover what OCC measures,
    at either tolerance (measured 3.75e-5 rad against an AngleErrorBound of 2.78e-5 at 1e-4;
    9.8e-6 against 3.0e-6 at 1e-5, just under the tolerance itself; 10 x 1 twisted 720 deg
    over 60 mm, TwistPoints [(0, 0), (1, 720)]: 2.6e-5 against 2.8e-6 at 1e-5, over the
    tolerance). The worst point is always within 0.03 rad of t = 0 or pi (the major
    vertices), midway between two profile samples (2e-7 at the samples).

    Cause (:func:`test_the_thin_ellipse_s_bound_holds_at_the_same_parameters`): the estimate
    compares normals at the same parameters (p, u); there they are 7e-7 apart at most, within
    the bound. But midway between samples the surface is moved by the pole tracks' error,
    5e-7 mm, nearly the same vector all round the vertex and partly along the surface, so
    the nearest exact point lies that far along the section from the same-parameter one,
    where the exact normal has turned by the section's curvature times that distance
    (10 / mm at the vertex: the foot moves by 5.7e-7 rad of t, d(normal)/dt = ab / b^2 = 10,
    5.7e-6 rad of the 9.8e-6; the rest from the foot's move along the cone, where the twisted
    surface's normal turns too). The normal a point of space sees (shading, offsets) is off
    by that much. A bound at the nearest point needs that term: the cone's larger principal
    curvature times the tracks' position error (GenCone.core.cone._normal_angles has it now)."""
    key = ("thin ellipse 10 x 1 twisted 360 deg over 30 mm", angular)
    if key not in RESULTS:
        line = Part.makeLine(V(0, 0, 0), V(0, 0, THIN["length"]))
        t0 = time.time()
        obj = GenCone.make_cone(line, ellipse(THIN["a"], THIN["b"]), twist=THIN["twist"], doc=document,
                                angular_tolerance=angular, name="Thin")
        t1 = time.time()
        faces = [f for f in obj.Shape.Faces if isinstance(f.Surface, Part.BSplineSurface)]
        exact = ec.ExactCone(ec.Straight(THIN["length"], twist=THIN["twist"]), ec.Ellipse(THIN["a"], THIN["b"]))
        angle, distance, where = ec.measure(exact, faces)
        RESULTS[key] = dict(angle=angle, bound=obj.AngleErrorBound, distance=distance, error_bound=obj.ErrorBound,
                            build=t1 - t0, check=time.time() - t1, where=where, faces=len(faces),
                            tolerance=obj.Tolerance, status=obj.Status)
    r = RESULTS[key]
    assert r["distance"] <= r["error_bound"] <= r["tolerance"], r
    assert r["angle"] <= angular, r
    assert r["angle"] <= r["bound"], r


def test_the_thin_ellipse_s_bound_holds_at_the_same_parameters_and_at_the_nearest_point(document):
    """The diagnosis of the test above, at 1e-5, on the face and the knot span along the cone
    where the angle peaks. A sample section v_k of the face is the exact placement of
    GenCone's interpolated section, so turning it back by the twist at its height gives that
    section's points sigma(u); placed exactly at the height of the span's middle they are the
    points of the exact-tracks surface at the same parameters (p, u). The face's normal there
    is within 7e-7 of the exact cone's normal at the same section point (the bound was 3.0e-6),
    while against the nearest exact point it was off by 9.8e-6: the face is moved by an
    almost constant 5e-7 mm, and the nearest point slides along the thin end. With the
    estimate's kappa e term the bound covers both (and the sampling follows it)."""
    built_thin = RESULTS.get(("thin ellipse 10 x 1 twisted 360 deg over 30 mm", 1e-5))
    line = Part.makeLine(V(0, 0, 0), V(0, 0, THIN["length"]))
    obj = GenCone.make_cone(line, ellipse(THIN["a"], THIN["b"]), twist=THIN["twist"], doc=document,
                            angular_tolerance=1e-5, name="ThinDiagnosis")
    a, b, length = THIN["a"], THIN["b"], THIN["length"]
    w = math.radians(THIN["twist"]) / length
    exact = ec.ExactCone(ec.Straight(length, twist=THIN["twist"]), ec.Ellipse(a, b))
    faces = [f for f in obj.Shape.Faces if isinstance(f.Surface, Part.BSplineSurface)]
    # the faces holding a major vertex (t = 0 or pi) at their u ends: the angle peaks there
    worst = max(((ec.measure(exact, [f], grid=12)[0], i) for i, f in enumerate(faces)))[1]
    face = faces[worst]
    surface = face.Surface
    sign = -1.0 if face.Orientation == "Reversed" else 1.0
    u0, u1, v0, v1 = face.ParameterRange
    vk = [k for k in surface.getVKnots() if v0 - 1e-12 <= k <= v1 + 1e-12]

    def rot(th):
        c, s = math.cos(th), math.sin(th)
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])

    same, nearest = 0.0, 0.0
    for va, vb in zip(vk, vk[1:]):
        vm = 0.5 * (va + vb)
        for u in np.linspace(u0, u1, 41):
            site = np.array(tuple(surface.value(u, va)))
            sigma = rot(-w * site[2]) @ (site - np.array([0, 0, site[2]]))
            point = np.array(tuple(surface.value(u, vm)))
            normal = sign * np.array(tuple(surface.normal(u, vm)))
            t = math.atan2(sigma[1] / b, sigma[0] / a)
            n_same = exact.outward_normal(0, np.array([point[2]]), np.array([t]))
            piece, zf, tf, _ = exact.foot(point[None, :], 0)
            same = max(same, float(ec.angle_between(normal[None], n_same)[0]))
            nearest = max(nearest, float(ec.angle_between(normal[None], exact.outward_normal(0, zf, tf))[0]))
    print("\nthin ellipse at 1e-5, worst face: same parameters %.3g, nearest point %.3g, bound %.3g%s"
          % (same, nearest, obj.AngleErrorBound,
             "" if built_thin is None else " (whole cone %.3g)" % built_thin["angle"]))
    assert same <= obj.AngleErrorBound  # the bound holds at the same parameters
    assert nearest <= obj.AngleErrorBound  # and at the nearest exact point (it did not without kappa e)


def test_a_twist_over_360_degrees_is_kept(document):
    """``make_cone(twist=720)`` must twist by 720 deg. Failed on 8d7b42a: the Twist property is
    an App::PropertyAngle (GenCone/objects/cone.py), which FreeCAD clamps to [-360, 360], so
    the object held 360 deg and built a 360 deg twist, silently (the spec validated by
    make_cone said 720). make_cone now gives such a twist as TwistPoints [(0, 0), (1, 720)],
    the same linear law, which keeps it."""
    obj = GenCone.make_cone(axis(), ellipse(8.0, 4.0), twist=720, doc=document, name="Twist720")
    assert [(v.x, v.y) for v in obj.TwistPoints] == [(0.0, 0.0), (1.0, 720.0)], obj.TwistPoints
    face = next(f for f in obj.Shape.Faces if isinstance(f.Surface, Part.BSplineSurface))
    u0, u1, v0, v1 = face.ParameterRange
    points = np.array([tuple(face.Surface.value(u, v)) for u in np.linspace(u0, u1, 7) for v in np.linspace(v0, v1, 7)])
    distance = ec.ExactCone(ec.Straight(L, twist=720), ec.Ellipse(8.0, 4.0)).foot(points, 0)[3]
    assert distance.max() <= obj.Tolerance, distance.max()


# --------------------------------------------------------------------------- the references themselves

def _occ_face_figures(exact, face):
    angle, distance, _ = ec.measure(exact, [face])
    return angle, distance


def test_the_reference_matches_occ_s_own_cylinder_cone_and_torus():
    """The closed forms, the foot search and the signed comparison against OCC's analytic
    surfaces (their outward faces): all but rounding."""
    cyl = next(f for f in Part.makeCylinder(10.0, L).Faces if isinstance(f.Surface, Part.Cylinder))
    assert max(_occ_face_figures(ec.ExactCone(ec.Straight(L), ec.Ellipse(10.0, 10.0)), cyl)) < 1e-12
    cone = next(f for f in Part.makeCone(10.0, 5.0, L).Faces if isinstance(f.Surface, Part.Cone))
    assert max(_occ_face_figures(ec.ExactCone(ec.Straight(L, p1=linear(1.0, 0.5)), ec.Ellipse(10.0, 10.0)),
                                 cone)) < 1e-12
    torus = Part.makeTorus(ARC_RADIUS, 4.0).Faces[0]
    assert max(_occ_face_figures(ec.ExactCone(ec.Arc(ARC_RADIUS, 2 * math.pi), ec.Ellipse(4.0, 4.0)), torus)) < 1e-12
    # a reversed face is caught (the comparison is signed)
    angle, _ = _occ_face_figures(ec.ExactCone(ec.Straight(L), ec.Ellipse(10.0, 10.0)), cyl.reversed())
    assert angle > math.pi - 1e-9


def test_the_reference_measures_an_error_it_is_given():
    """A cylinder of radius 10.001 against the radius-10 cone: 1e-3 mm off, normals exact; a
    cone of radius 10 to 5 over L against the cylinder: normals off by atan(5 / L)."""
    cyl = next(f for f in Part.makeCylinder(10.001, L).Faces if isinstance(f.Surface, Part.Cylinder))
    angle, distance = _occ_face_figures(ec.ExactCone(ec.Straight(L), ec.Ellipse(10.0, 10.0)), cyl)
    assert angle < 1e-12 and abs(distance - 1e-3) < 1e-9
    cone = next(f for f in Part.makeCone(10.0, 5.0, L).Faces if isinstance(f.Surface, Part.Cone))
    angle, _ = _occ_face_figures(ec.ExactCone(ec.Straight(L), ec.Ellipse(10.0, 10.0)), cone)
    assert abs(angle - math.atan(5.0 / L)) < 1e-9


@pytest.mark.parametrize("name", list(CASES))
def test_the_closed_form_derivatives_are_the_derivatives(name):
    exact = CASES[name][1]()
    carrier = exact.carrier
    rng = np.random.default_rng(1)
    z = rng.uniform(carrier.z0 + 1e-3, carrier.z1 - 1e-3, 50)
    pieces = range(4) if isinstance(exact.section, ec.Rectangle) else [0]
    h = 1e-6
    for piece in pieces:
        t = rng.uniform(-1.0, 1.0, 50)
        S, Sz, St = exact.evaluate(piece, z, t)
        dz = (exact.evaluate(piece, z + h, t)[0] - exact.evaluate(piece, z - h, t)[0]) / (2 * h)
        dt = (exact.evaluate(piece, z, t + h)[0] - exact.evaluate(piece, z, t - h)[0]) / (2 * h)
        scale = np.max(np.abs(S)) + 1
        assert np.max(np.abs(dz - Sz)) < 1e-7 * scale and np.max(np.abs(dt - St)) < 1e-7 * scale


def test_the_helix_frenet_frame_is_the_definition():
    """N the unit of H'' made orthogonal to T, B = T x N, and the UpVector frame with up = Z:
    B the unit of Z made orthogonal to T, N = B x T."""
    hx = ec.Helix(**HELIX)
    z = np.linspace(hx.z0, hx.z1, 37)
    h = 1e-4
    d1 = hx.spine(z)[1]
    d2 = (hx.spine(z + h)[1] - hx.spine(z - h)[1]) / (2 * h)
    T = d1 / np.linalg.norm(d1, axis=1, keepdims=True)
    perp = d2 - np.sum(d2 * T, axis=1, keepdims=True) * T
    N = perp / np.linalg.norm(perp, axis=1, keepdims=True)
    E = hx.frame(z)[0]
    assert np.max(np.abs(E[:, :, 0] - N)) < 1e-8
    assert np.max(np.abs(E[:, :, 1] - np.cross(T, N))) < 1e-8
    up = np.array([0.0, 0.0, 1.0]) - T[:, 2:3] * T
    up /= np.linalg.norm(up, axis=1, keepdims=True)
    assert np.max(np.abs(E[:, :, 1] - up)) < 1e-12
    assert np.max(np.abs(E[:, :, 0] - np.cross(up, T))) < 1e-12


def test_the_helix_trajectory_is_the_closed_form_helix():
    """The B-spline helix given to the cones against the closed form: position of OCC's curve
    and its Frenet normal (OCC's ``Curve.normal``)."""
    edge = helix_edge(**HELIX)
    hx = ec.Helix(**HELIX)
    ts = np.linspace(edge.FirstParameter, edge.LastParameter, 3001)
    pts = np.array([tuple(edge.valueAt(t)) for t in ts])
    normals = np.array([tuple(edge.Curve.normal(t)) for t in ts])
    assert np.max(np.abs(pts - hx.point(ts))) < 1e-12  # the curve's parameter is the helix angle
    assert np.max(ec.angle_between(normals, hx.frame(ts)[0][:, :, 0])) < 1e-10
