"""Frame modes along any trajectory (GenCone.core.frames; thesis III.2.4, II.1, VI).

Truths: on a helix the Frenet frame has a closed form and the rotation-minimizing frame (RMF)
turns relative to it at minus the torsion; the RMF has no angular velocity about the tangent;
on a closed curve its closing twist is spread so it closes; the up-vector frame's binormal is
the up vector made orthogonal to the tangent; every mode is continuous across vertices and
straight stretches; a doubled control point (C' = 0) still has a tangent.
"""

import math

import numpy as np
import pytest

from GenCone.core.bspline import Nurbs, spline_interpolation
from GenCone.core.cone import ConeSampler, ConeSpec, Section, prepare_section
from GenCone.core.frames import FrameField, signed_angle, unit_tangent
from GenCone.core.path import Path, nurbs_line

R, C = 3.0, 1.0  # helix radius and pitch / 2 pi


def helix_curve(turns=2.0, n=2000, degree=7):
    """A helix (R cos t, R sin t, C t) as an interpolating B-spline accurate to ~1e-12."""
    t = np.linspace(0, 2 * math.pi * turns, n)
    knots, poles = spline_interpolation(t, np.c_[R * np.cos(t), R * np.sin(t), C * t], degree)
    return Nurbs(degree, knots, poles)


@pytest.fixture(scope="module")
def helix():
    return Path([helix_curve()])


def closed_form_frenet(s):
    t = s / math.hypot(R, C)
    tangent = np.c_[-R * np.sin(t), R * np.cos(t), C * np.ones_like(t)] / math.hypot(R, C)
    normal = np.c_[-np.cos(t), -np.sin(t), np.zeros_like(t)]
    return normal, np.cross(tangent, normal), tangent


def test_helix_frenet_frame_equals_the_closed_form(helix):
    s = np.linspace(0, helix.length, 301)
    f = FrameField(helix, "Frenet").at(s)
    n, b, t = closed_form_frenet(s)
    for k, expected in enumerate((n, b, t)):  # the B-spline helix itself is good to ~1e-9
        np.testing.assert_allclose(f[:, :, k], expected, atol=1e-8)


def test_helix_rmf_has_no_twist_about_the_tangent(helix):
    """d N/ds . B = 0 for the RMF (central differences, h = 1e-4: stated tolerance 1e-8)."""
    frames = FrameField(helix, "RotationMinimizing")
    h = 1e-4
    s = np.linspace(0.01, helix.length - 0.01, 200)
    dn = (frames.at(s + h)[:, :, 0] - frames.at(s - h)[:, :, 0]) / (2 * h)
    twist = np.sum(dn * frames.at(s)[:, :, 1], axis=1)
    assert np.abs(twist).max() < 1e-8
    frenet = FrameField(helix, "Frenet")
    dn = (frenet.at(s + h)[:, :, 0] - frenet.at(s - h)[:, :, 0]) / (2 * h)
    torsion = C / (R * R + C * C)  # the Frenet frame does turn, at the torsion
    np.testing.assert_allclose(np.sum(dn * frenet.at(s)[:, :, 1], axis=1), torsion, atol=3e-7)


def test_helix_rmf_turns_relative_to_frenet_at_minus_the_torsion(helix):
    s = np.linspace(0, helix.length, 400)
    rmf = FrameField(helix, "RotationMinimizing").at(s)
    n, _, t = closed_form_frenet(s)
    angle = np.unwrap(signed_angle(n, rmf[:, :, 0], t))
    torsion = C / (R * R + C * C)
    np.testing.assert_allclose(angle - angle[0], -torsion * s, atol=1e-8)


def closed_3d_curve():
    """A closed, non-planar periodic B-spline (a curve winding once round and three times about
    a torus) whose RMF does not close by itself: a non-zero holonomy."""
    u = np.linspace(0, 2 * math.pi, 401)
    pts = 10 * np.c_[np.cos(u) * (2 + np.cos(3 * u)), np.sin(u) * (2 + np.cos(3 * u)), np.sin(3 * u)]
    knots, poles = spline_interpolation(u, pts[:-1], 5, periodic=True)
    return Nurbs(5, knots, poles, periodic=True)


def test_closed_rmf_spreads_its_closing_twist():
    path = Path([closed_3d_curve()])
    assert path.closed
    raw = FrameField(path, "RotationMinimizing", spread_closing_twist=False)
    spread = FrameField(path, "RotationMinimizing")
    ends = np.array([0.0, path.length])
    f_raw, f_spread = raw.at(ends), spread.at(ends)
    twist = signed_angle(f_raw[0][:, 0], f_raw[1][:, 0], f_raw[0][:, 2])
    assert abs(twist) > 1e-3  # this curve has a holonomy: the raw RMF does not close
    np.testing.assert_allclose(f_spread[1], f_spread[0], atol=1e-9)
    # spreading adds a linear roll: at mid length half the closing twist is undone
    mid = np.array([path.length / 2])
    a = signed_angle(raw.at(mid)[0][:, 0], spread.at(mid)[0][:, 0], raw.at(mid)[0][:, 2])
    assert a == pytest.approx(-twist / 2, abs=1e-9)


def test_up_vector_frame_keeps_the_binormal_closest_to_up(helix):
    up = np.array([0.3, -0.2, 1.0])
    up /= np.linalg.norm(up)
    s = np.linspace(0, helix.length, 200)
    f = FrameField(helix, "UpVector", up=up).at(s)
    t = f[:, :, 2]
    expected = up - (t @ up)[:, None] * t
    expected /= np.linalg.norm(expected, axis=1, keepdims=True)
    np.testing.assert_allclose(f[:, :, 1], expected, atol=1e-10)


def arc(center, e1, e2, radius, angle):
    c, e1, e2 = (np.asarray(v, float) for v in (center, e1, e2))
    half = angle / 2
    poles = [c + radius * e1, c + radius / math.cos(half) * (math.cos(half) * e1 + math.sin(half) * e2),
             c + radius * (math.cos(angle) * e1 + math.sin(angle) * e2)]
    return Nurbs(2, [0, 0, 0, 1, 1, 1], np.array(poles), [1.0, math.cos(half), 1.0])


@pytest.mark.parametrize("mode", ["Frenet", "RotationMinimizing", "UpVector"])
def test_every_mode_is_continuous_over_straight_curved_and_vertex_joints(mode):
    """Line, arc in the XY plane, arc in a perpendicular plane (tangent there, G1 only: the
    curvature plane jumps), line: the frame is continuous at every joint."""
    first = nurbs_line([-2, 0, 0], [0, 0, 0])
    bend = arc([0, 1, 0], [0, -1, 0], [1, 0, 0], 1.0, math.pi / 2)  # ends at (1, 1, 0) going +Y
    up_arc = arc([1, 1, 1], [0, 0, -1], [0, 1, 0], 1.0, math.pi / 2)  # leaves +Y, bends towards +Z
    last = nurbs_line([1, 2, 1], [1, 2, 4])
    path = Path([first, bend, up_arc, last])
    frames = FrameField(path, mode, up=np.array([1.0, 0.3, 0.2]))
    s = np.linspace(0, path.length, 4001)
    f = frames.at(s)
    steps = np.linalg.norm(np.diff(f, axis=0), axis=(1, 2))
    assert steps.max() < 5 * (s[1] - s[0]) * 2  # no jump: every step is O(ds)
    for j in path.joints:
        a, b = frames.at(np.array([j - 1e-9, j + 1e-9]))
        np.testing.assert_allclose(a, b, atol=1e-6)


def test_frenet_on_the_arcs_is_exactly_frenet_away_from_the_vertex_ramps():
    """Where no vertex ramp applies (a G2 chain: line, arc), Frenet mode is the Frenet frame."""
    path = Path([nurbs_line([-2, 0, 0], [0, 0, 0]), arc([0, 1, 0], [0, -1, 0], [1, 0, 0], 1.0, math.pi / 2)])
    s = np.linspace(path.joints[0], path.length, 50)
    f = FrameField(path, "Frenet").at(s)
    pts = path.point(s)
    np.testing.assert_allclose(f[:, :, 0], np.array([0, 1, 0]) - pts, atol=1e-9)


def test_doubled_control_point_still_has_a_tangent():
    """A cubic whose two inner poles coincide has C'(1/2) = 0 at the double point when it is
    symmetric: the tangent there is the limit direction (thesis III.2.4.2, VIII)."""
    curve = Nurbs(3, [0, 0, 0, 0, 1, 1, 1, 1], [[0, 0, 0], [1, 1, 0], [1, 1, 0], [2, 0, 0]])
    d = curve.evaluate(np.array([0.5 - 1e-7, 0.5, 0.5 + 1e-7]), 3)
    t = unit_tangent(d)
    assert np.all(np.isfinite(t))
    np.testing.assert_allclose(np.linalg.norm(t, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(t[1], t[0], atol=1e-5)
    np.testing.assert_allclose(t[1], t[2], atol=1e-5)


def test_tangents_at_a_stop_seen_from_either_side_by_flags():
    """Where C' vanishes and C'' does not (a cubic turning back: C ~ C'' (t - t0)^2 / 2), the
    tangent is +C''/|C''| seen from the right and -C''/|C''| from the left (the curve arrives
    against the direction it leaves in). ``left`` given as one flag per point gives each point
    what True or False gives it alone."""
    curve = Nurbs(3, [0, 0, 0, 0, 1, 1, 1, 1], [[0, 0, 0], [1, 1, 0], [1, 1, 0], [0, 0, 0]])
    d = curve.evaluate(np.array([0.5, 0.5, 0.25, 0.25]), 3)
    assert np.linalg.norm(d[1][0]) < 1e-12 and np.linalg.norm(d[2][0]) > 1.0
    flags = np.array([True, False, True, False])
    got = unit_tangent(d, flags)
    second = d[2][0] / np.linalg.norm(d[2][0])
    np.testing.assert_allclose(got[0], -second, atol=1e-12)
    np.testing.assert_allclose(got[1], second, atol=1e-12)
    np.testing.assert_allclose(got[0], unit_tangent(d, True)[0], atol=0)
    np.testing.assert_allclose(got[1], unit_tangent(d, False)[1], atol=0)
    np.testing.assert_allclose(got[2:], unit_tangent(d)[2:], atol=0)  # away from the stop no side matters


def square_section(half=1.0):
    pts = [[-half, -half, 0], [half, -half, 0], [half, half, 0], [-half, half, 0], [-half, -half, 0]]
    return Section.from_curves([nurbs_line(pts[i], pts[i + 1]) for i in range(4)])


@pytest.mark.parametrize("angle", [30.0, 90.0, 135.0])
def test_klok_post_puts_the_corner_section_in_the_bisector_plane(angle):
    """At a sharp corner the sections of both edges are projected onto the bisector plane along
    their own edge (thesis II.1.2): the two rows of poles there coincide and lie in that plane."""
    a = math.radians(angle)
    corner = np.array([0.0, 0.0, 5.0])
    path = Path([nurbs_line([0, 0, 0], corner), nurbs_line(corner, corner + 5 * np.array([math.sin(a), 0, math.cos(a)]))])
    spec = ConeSpec(path, square_section(), frame_mode="RotationMinimizing")
    sampler = ConeSampler(spec, prepare_section(spec.section, 1e-3))
    j = path.joints[0] / path.length
    # one sample just before the vertex on edge 1, one just after on edge 2, then the limits
    before = sampler.tracks(np.array([j - 1e-12]))[0]
    after = sampler.tracks(np.array([j + 1e-12]))[0]
    np.testing.assert_allclose(before, after, atol=1e-9)
    t_in = np.array([0.0, 0.0, 1.0])
    t_out = np.array([math.sin(a), 0, math.cos(a)])
    m = (t_in + t_out) / np.linalg.norm(t_in + t_out)
    np.testing.assert_allclose((before - corner) @ m, 0.0, atol=1e-9)
    # away from the corner the edge's own section is unsheared: perpendicular to the edge
    start = sampler.tracks(np.array([0.0]))[0]
    np.testing.assert_allclose(start[:, 2], 0.0, atol=1e-12)


# --------------------------------------------------------------------------- multiple control points


def uniform_cubic(poles):
    n = len(poles)
    knots = np.r_[[0.0] * 4, np.arange(1, n - 3), [n - 3.0] * 4]
    return Nurbs(3, knots, np.asarray(poles, float))


def test_knot_insertion_and_split_keep_the_curve():
    rng = np.random.default_rng(5)
    for rational in (False, True):
        curve = Nurbs(3, [0, 0, 0, 0, 1, 2, 2, 3, 3, 3, 3], rng.normal(size=(7, 3)),
                      rng.uniform(0.5, 2, 7) if rational else None)
        t = np.linspace(0, 3, 301)
        np.testing.assert_allclose(curve.insert_knot(1.4, 3)(t), curve(t), atol=1e-14)
        for u in (1.4, 2.0):  # a new knot and an existing double one
            left, right = curve.split(u)
            a, b = t[t <= u], t[t >= u]
            np.testing.assert_allclose(left(a), curve(a), atol=1e-14)
            np.testing.assert_allclose(right(b), curve(b), atol=1e-14)


def test_tripled_control_point_is_a_mitred_corner():
    """A uniform cubic with a tripled control point passes through it with a straight segment on
    each side and a corner there (thesis III.2.4.3): the path is cut there and the frame meets
    it as a Klok-Post corner, the sections of both sides landing in the bisector plane."""
    poles = [[0, 0, 0], [0, 10, 0], [5, 20, 0], [15, 20, 0], [15, 20, 0], [15, 20, 0], [25, 25, 5], [35, 20, 10]]
    path = Path([uniform_cubic(poles)])
    assert len(path.curves) == 2
    corner = path.point(path.joints)[0]
    np.testing.assert_allclose(corner, [15, 20, 0], atol=1e-12)
    frames = FrameField(path, "Frenet")
    assert len(frames.corners) == 1
    spec = ConeSpec(path, square_section(), frame_mode="Frenet")
    sampler = ConeSampler(spec, prepare_section(spec.section, 1e-3))
    j = path.joints[0] / path.length
    np.testing.assert_allclose(sampler.tracks(np.array([j - 1e-12]))[0], sampler.tracks(np.array([j + 1e-12]))[0],
                               atol=1e-8)


def test_doubled_control_point_keeps_the_frame_continuous():
    """A doubled control point makes a point where C' and C'' are parallel (thesis III.2.4.3: a G2
    break, the Frenet normal undefined there): the generalized frame is continuous through it."""
    poles = [[0, 0, 0], [10, 5, 0], [20, 0, 4], [20, 0, 4], [30, 6, 8], [40, 0, 10]]
    path = Path([uniform_cubic(poles)])
    frames = FrameField(path, "Frenet")
    s = np.linspace(0, path.length, 4001)
    f = frames.at(s)
    steps = np.linalg.norm(np.diff(f, axis=0), axis=(1, 2))
    assert np.all(np.isfinite(f)) and steps.max() < 0.05


def test_3d_inflection_keeps_the_normal_continuous():
    """C(t) = (t, t^3, t^4) has zero curvature at t = 0 with C'' = (0, 6t, 12t^2): the Frenet
    normal turns by 180 degrees there, the generalized one is continuous (thesis III.2.4.4)."""
    t = np.linspace(-1, 1, 201)
    knots, poles = spline_interpolation(t, np.c_[t, t ** 3, t ** 4], 5)
    path = Path([Nurbs(5, knots, poles)])
    frames = FrameField(path, "Frenet")
    s = np.linspace(0, path.length, 4001)
    f = frames.at(s)
    steps = np.linalg.norm(np.diff(f[:, :, 0], axis=0), axis=1)
    assert steps.max() < 50 * (s[1] - s[0])


def test_cone_point_is_the_thesis_quaternion_formula():
    """GC = T + q q_F S q_F^-1 q^-1 (thesis VI.5), with q the user orientation in the global
    axes: equal to GenCone's matrices, where the orientation is given in the frame's axes
    (q = q_F q_local q_F^-1)."""
    from GenCone.core import quaternion as quat
    from GenCone.core.laws import OrientationLaw

    spec = ConeSpec(Path([helix_curve(1.0, 400, 5)]), square_section(), frame_mode="Frenet",
                    orientation=OrientationLaw([(0.0, 0, 0, 0), (0.5, 25, -10, 40), (1.0, 0, 30, 0)]))
    sampler = ConeSampler(spec, prepare_section(spec.section, 1e-3))
    p = np.linspace(0, 1, 37)
    origin, maps = sampler.placement(p)
    s_pts = np.array([[1.0, -1.0, 0.0], [0.3, 0.8, 0.0]])
    x = spec.profile.evaluate(p)[0]
    frames = sampler.frames.at(x * spec.trajectory.length)
    q_f = quat.from_matrix(frames)
    q_local = spec.orientation.evaluate(x)
    q_global = quat.multiply(quat.multiply(q_f, q_local), quat.conjugate(q_f))
    for point in s_pts:
        rotated = quat.rotate(quat.multiply(q_global, q_f), np.broadcast_to(point, (len(p), 3)))
        np.testing.assert_allclose(origin + rotated, origin + maps @ point, atol=1e-12)
