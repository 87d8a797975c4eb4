"""Frames along the trajectory (GenCone.core.frames; thesis III.1.1.1, III.2.2.1, III.2.4).

A frame is a 3x3 matrix with columns (N, B, TG). Truths: on a circle the Frenet normal points
to the centre; straight runs take the normal of their curved neighbours (III.2.4) and a middle
run turns it evenly about the tangent; a wholly straight trajectory gets the documented
deterministic normal; the fixed frame (III.2.2.1) is the same everywhere.
"""

import math

import numpy as np
import pytest

from GenCone.core.bspline import Nurbs
from GenCone.core.errors import InputError, TrajectoryError
from GenCone.core.frames import FRAME_MODES, FrameField, default_normal, make_frames, rotate_about
from GenCone.core.path import Path, nurbs_line


def arc3(center, e1, e2, radius, angle):
    """Exact rational arc (angle < pi) of centre c in the plane (e1, e2), from c + r e1 towards e2."""
    c, e1, e2 = (np.asarray(v, float) for v in (center, e1, e2))
    half = angle / 2
    poles = [
        c + radius * e1,
        c + radius / math.cos(half) * (math.cos(half) * e1 + math.sin(half) * e2),
        c + radius * (math.cos(angle) * e1 + math.sin(angle) * e2),
    ]
    return Nurbs(2, [0, 0, 0, 1, 1, 1], np.array(poles), [1.0, math.cos(half), 1.0])


def circle_path(radius, center=(0.0, 0.0, 0.0), e1=(1, 0, 0), e2=(0, 1, 0)):
    """Full circle of 4 rational quarter arcs in the plane (e1, e2)."""
    c, e1, e2 = (np.asarray(v, float) for v in (center, e1, e2))
    arcs = []
    for k in range(4):
        a = k * math.pi / 2
        u = math.cos(a) * e1 + math.sin(a) * e2
        w = -math.sin(a) * e1 + math.cos(a) * e2
        arcs.append(arc3(c, u, w, radius, math.pi / 2))
    return Path(arcs)


def assert_orthonormal_right_handed(frames, atol=1e-12):
    eye = np.broadcast_to(np.eye(3), frames.shape)
    np.testing.assert_allclose(np.swapaxes(frames, 1, 2) @ frames, eye, atol=atol)
    np.testing.assert_allclose(np.linalg.det(frames), 1.0, atol=atol)


# --------------------------------------------------------------------------- helpers of the module


@pytest.mark.parametrize("seed", range(3))
def test_rotate_about_matches_rotation_in_an_adapted_basis(seed):
    """Rodrigues' rotation equals: express v in an orthonormal basis (e1, e2, axis), turn the
    (e1, e2) components by the angle, map back. Lengths and the axis are preserved."""
    rng = np.random.default_rng(seed)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    e1 = np.cross(axis, rng.normal(size=3))
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    v = rng.normal(size=(20, 3))
    angle = rng.uniform(-4, 4, 20)
    x, y, z = v @ e1, v @ e2, v @ axis
    c, s = np.cos(angle), np.sin(angle)
    expected = np.outer(c * x - s * y, e1) + np.outer(s * x + c * y, e2) + np.outer(z, axis)
    got = rotate_about(v, axis, angle)
    np.testing.assert_allclose(got, expected, atol=1e-13)
    np.testing.assert_allclose(np.linalg.norm(got, axis=1), np.linalg.norm(v, axis=1), rtol=1e-13)
    np.testing.assert_allclose(rotate_about(axis[None, :], axis, angle[:1]), axis[None, :], atol=1e-15)


@pytest.mark.parametrize(
    "tangent, normal",
    [((0, 0, 1), (1, 0, 0)), ((0, 0, -1), (1, 0, 0)), ((1, 0, 0), (0, 1, 0)), ((0, 1, 0), (1, 0, 0))],
)
def test_default_normal_on_axes(tangent, normal):
    """The global axis least aligned with the tangent, X before Y before Z: a trajectory
    along Z gets N = X (so a sketch in XY keeps its look)."""
    np.testing.assert_allclose(default_normal(np.array([tangent], float))[0], normal, atol=1e-15)


def test_default_normal_is_unit_and_orthogonal():
    """For random unit tangents the default normal is a unit vector orthogonal to it."""
    rng = np.random.default_rng(0)
    t = rng.normal(size=(200, 3))
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    n = default_normal(t)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, rtol=1e-14)
    np.testing.assert_allclose(np.sum(n * t, axis=1), 0.0, atol=1e-14)


# --------------------------------------------------------------------------- Frenet on a circle


@pytest.mark.parametrize("radius", [0.2, 1.0, 40.0])
@pytest.mark.parametrize(
    "plane", [((1, 0, 0), (0, 1, 0)), ((0, 0, 1), (0.6, 0.8, 0))], ids=["XY", "tilted"]
)
def test_frenet_on_circle(radius, plane):
    """On a rational circle: N = (centre - point) / r, TG is unit and along C', the binormal
    is the plane's normal e1 x e2 (counter-clockwise run), frames orthonormal, det +1."""
    center = np.array([1.0, 2.0, -3.0])
    e1, e2 = (np.asarray(v, float) for v in plane)
    path = circle_path(radius, center, e1, e2)
    frames = make_frames(path, "Frenet")
    s = np.linspace(0, path.length, 203)
    f = frames.at(s)
    assert f.shape == (len(s), 3, 3)
    assert_orthonormal_right_handed(f)
    pts = path.point(s)
    np.testing.assert_allclose(f[:, :, 0], (center - pts) / radius, atol=1e-11)
    d1 = path.evaluate(s, 1)[1]
    np.testing.assert_allclose(f[:, :, 2], d1 / np.linalg.norm(d1, axis=1, keepdims=True), atol=1e-13)
    np.testing.assert_allclose(f[:, :, 1], np.tile(np.cross(e1, e2), (len(s), 1)), atol=1e-11)


def test_frenet_normal_of_a_helix_like_cubic_is_the_principal_normal():
    """On a non-planar smooth cubic the Frenet normal is T'' minus its tangential part,
    normalised (independently by finite differences of the unit tangent along s)."""
    curve = Nurbs(3, [0, 0, 0, 0, 1, 1, 1, 1], [[0, 0, 0], [1, 0, 0], [1, 1, 0.5], [1, 1, 2]])
    path = Path([curve])
    frames = FrameField(path, "Frenet")
    s = np.linspace(0.1, path.length - 0.1, 15)
    h = 1e-5
    tp, tm = frames.at(s + h)[:, :, 2], frames.at(s - h)[:, :, 2]
    dtds = (tp - tm) / (2 * h)
    expected = dtds / np.linalg.norm(dtds, axis=1, keepdims=True)
    np.testing.assert_allclose(frames.at(s)[:, :, 0], expected, atol=1e-7)


# --------------------------------------------------------------------------- straight trajectories


def test_straight_line_along_z_gets_default_frame():
    """A line along +Z: N = X, B = Y, TG = Z at every s (thesis: deterministic normal)."""
    path = Path([nurbs_line([0, 0, 0], [0, 0, 5])])
    f = make_frames(path).at(np.linspace(0, 5, 9))
    np.testing.assert_allclose(f, np.broadcast_to(np.eye(3), f.shape), atol=1e-15)


def test_oblique_line_frames():
    """Any straight line: TG along the line, N = default_normal(TG), orthonormal, det +1."""
    a, b = np.array([1.0, 2.0, 3.0]), np.array([4.0, -2.0, 5.0])
    path = Path([nurbs_line(a, b)])
    f = FrameField(path, "Frenet").at(np.linspace(0, path.length, 7))
    tg = (b - a) / np.linalg.norm(b - a)
    np.testing.assert_allclose(f[:, :, 2], np.tile(tg, (7, 1)), atol=1e-14)
    np.testing.assert_allclose(f[:, :, 0], np.tile(default_normal(tg[None])[0], (7, 1)), atol=1e-14)
    assert_orthonormal_right_handed(f)


def line_arc_line(length_in=2.0, radius=1.5, length_out=3.0):
    """Line along +X, tangent quarter arc turning left (centre above), line along +Y."""
    first = nurbs_line([-length_in, 0, 0], [0, 0, 0])
    bend = arc3([0, radius, 0], [0, -1, 0], [1, 0, 0], radius, math.pi / 2)
    last = nurbs_line([radius, radius, 0], [radius, radius + length_out, 0])
    return Path([first, bend, last])


def test_straight_curve_straight_is_continuous_and_carries_the_normal():
    """Line, tangent arc, line: the straight runs carry the arc's end normals (thesis III.2.4:
    start/end runs copy it) and the frames are continuous across both joints."""
    path = line_arc_line()
    frames = FrameField(path, "Frenet")
    j1, j2 = path.joints
    eps = 1e-7
    f = frames.at(np.array([j1 - eps, j1 + eps, j2 - eps, j2 + eps]))
    np.testing.assert_allclose(f[0], f[1], atol=1e-6)
    np.testing.assert_allclose(f[2], f[3], atol=1e-6)
    # first run: the arc's start normal points to its centre (0, 1.5, 0) from (0, 0, 0): +Y
    np.testing.assert_allclose(frames.at(np.linspace(0, j1, 5))[:, :, 0], [[0, 1, 0]] * 5, atol=1e-12)
    # last run: the arc's end normal points from (1.5, 1.5, 0) to the centre: -X
    np.testing.assert_allclose(frames.at(np.linspace(j2, path.length, 5))[:, :, 0], [[-1, 0, 0]] * 5, atol=1e-12)
    every = frames.at(np.linspace(0, path.length, 301))
    assert_orthonormal_right_handed(every)
    # no jump anywhere on a fine grid: neighbouring frames differ by O(ds)
    steps = np.linalg.norm(np.diff(every, axis=0), axis=(1, 2))
    assert steps.max() < 0.05


def test_middle_straight_run_turns_the_normal_evenly():
    """Arc (normal -Y at its end), line along -X, arc turning up out of the plane (normal +Z
    at its start): on the line the normal turns evenly about the tangent, 45 degrees at mid
    length, and the frames are continuous at both joints (thesis III.2.4, middle run)."""
    length = 2.0
    first = arc3([0, 0, 0], [1, 0, 0], [0, 1, 0], 1.0, math.pi / 2)  # (1,0,0) -> (0,1,0)
    line = nurbs_line([0, 1, 0], [-length, 1, 0])
    second = arc3([-length, 1, 1], [0, 0, -1], [-1, 0, 0], 1.0, math.pi / 2)
    path = Path([first, line, second])
    frames = FrameField(path, "Frenet")
    j1, j2 = path.joints
    frac = np.linspace(0, 1, 11)
    normal = frames.at(j1 + frac * (j2 - j1))[:, :, 0]
    expected = np.c_[0 * frac, -np.cos(frac * math.pi / 2), np.sin(frac * math.pi / 2)]
    np.testing.assert_allclose(normal, expected, atol=1e-9)
    np.testing.assert_allclose(normal[5], np.array([0, -1, 1]) / math.sqrt(2), atol=1e-9)
    eps = 1e-7
    f = frames.at(np.array([j1 - eps, j1 + eps, j2 - eps, j2 + eps]))
    np.testing.assert_allclose(f[0], f[1], atol=1e-6)
    np.testing.assert_allclose(f[2], f[3], atol=1e-6)


# --------------------------------------------------------------------------- errors


@pytest.mark.parametrize("mode", ["Frenet", "RotationMinimizing"])
def test_sharp_corner_turns_the_frame_by_the_minimal_rotation(mode):
    """A polyline with a 90 degree corner (Klok-Post, thesis II.1): the frame after the corner is
    the frame before turned by the smallest rotation taking one edge's direction to the next."""
    path = Path([nurbs_line([0, 0, 0], [1, 0, 0]), nurbs_line([1, 0, 0], [1, 1, 0.5])])
    frames = make_frames(path, mode)
    before, after = frames.at(np.array([0.5, 1.0 + 0.5]))
    t1, t2 = before[:, 2], after[:, 2]
    axis = np.cross(t1, t2)
    angle = math.atan2(np.linalg.norm(axis), t1 @ t2)
    turned = rotate_about(before[:, 0], axis / np.linalg.norm(axis), angle)
    np.testing.assert_allclose(after[:, 0], turned, atol=1e-12)
    assert_orthonormal_right_handed(np.array([before, after]))


def test_polyline_frenet_normal_lies_in_the_plane_of_the_first_corner():
    """Thesis II.1.1: on a polyline the first section's x axis is where the plane of the first two
    segments cuts the first section plane, on the side the path turns to."""
    path = Path([nurbs_line([0, 0, 0], [0, 0, 2]), nurbs_line([0, 0, 2], [3, 0, 4])])
    n0 = make_frames(path, "Frenet").at(np.array([0.0]))[0][:, 0]
    np.testing.assert_allclose(n0, [1, 0, 0], atol=1e-14)


def test_reversal_raises():
    """A path that turns back on itself (180 degrees at a vertex) cannot carry a section."""
    path = Path([nurbs_line([0, 0, 0], [1, 0, 0]), nurbs_line([1, 0, 0], [0.5, 0, 0])])
    with pytest.raises(TrajectoryError, match="turns back on itself at s=1 mm"):
        make_frames(path, "Frenet")


def test_frenet_normal_keeps_its_side_through_an_inflection():
    """An S-shaped planar cubic inflects at u = 1/2: the Frenet normal flips there, the
    generalized frame does not (thesis III.2.4.2, sign parity): it is continuous, equal to the
    Frenet normal before the inflection and to its opposite after."""
    curve = Nurbs(3, [0, 0, 0, 0, 1, 1, 1, 1], [[0, 0, 0], [1, 1, 0], [2, -1, 0], [3, 0, 0]])
    path = Path([curve])
    frames = FrameField(path, "Frenet")
    s = np.linspace(0, path.length, 2001)
    f = frames.at(s)
    steps = np.linalg.norm(np.diff(f[:, :, 0], axis=0), axis=1)
    assert steps.max() < 20 * (s[1] - s[0])
    t = path.locate(s)[1]
    d = curve.evaluate(t, 2)
    tg = d[1] / np.linalg.norm(d[1], axis=1, keepdims=True)
    perp = d[2] - np.sum(d[2] * tg, axis=1, keepdims=True) * tg
    frenet = perp / np.linalg.norm(perp, axis=1, keepdims=True)
    early, late = t < 0.4, t > 0.6
    np.testing.assert_allclose(f[early, :, 0], frenet[early], atol=1e-9)
    np.testing.assert_allclose(f[late, :, 0], -frenet[late], atol=1e-9)


def test_unknown_mode_raises_input_error_naming_valid_modes():
    path = Path([nurbs_line([0, 0, 0], [0, 0, 1])])
    with pytest.raises(InputError, match="unknown FrameMode 'Bishop': use one of Frenet, RotationMinimizing, Fixed, UpVector"):
        make_frames(path, "Bishop")
    assert FRAME_MODES == ("Frenet", "RotationMinimizing", "Fixed", "UpVector")


# --------------------------------------------------------------------------- fixed frames


def test_fixed_frames_are_the_same_everywhere():
    """FixedFrames (thesis III.2.2.1): the first Frenet frame at every s, also on a path
    whose corner would stop Frenet."""
    path = circle_path(2.0)
    fixed = FrameField(path, "Fixed")
    s = np.linspace(0, path.length, 50)
    f = fixed.at(s)
    np.testing.assert_allclose(f, np.broadcast_to(f[0], f.shape), atol=0)
    np.testing.assert_allclose(f[0], FrameField(path, "Frenet").at(np.array([0.0]))[0], atol=1e-14)
    assert_orthonormal_right_handed(f[:1])
    corner = Path([nurbs_line([0, 0, 0], [0, 0, 1]), nurbs_line([0, 0, 1], [1, 0, 1])])
    g = make_frames(corner, "Fixed").at(np.linspace(0, 2, 5))
    np.testing.assert_allclose(g, np.broadcast_to(np.eye(3), g.shape), atol=1e-15)


def test_fixed_frames_when_frenet_is_undefined_at_start():
    """A cubic whose first three poles are collinear and evenly spaced has C''(0) = 0, so the
    Frenet frame is undefined at s = 0: the generalized frame takes the normal of the nearest
    curved point (thesis III.2.4.3: a straight start takes the first curved normal), here the
    side the curve bends to (+Y), and the fixed frame keeps it everywhere."""
    curve = Nurbs(3, [0, 0, 0, 0, 1, 1, 1, 1], [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 1, 0]])
    path = Path([curve])
    f = FrameField(path, "Fixed").at(np.linspace(0, path.length, 4))
    expected = np.array([[0, 0, 1], [1, 0, 0], [0, 1, 0]], float)  # columns N=Y, B=Z, TG=X
    np.testing.assert_allclose(f, np.broadcast_to(expected, f.shape), atol=1e-7)
    assert_orthonormal_right_handed(f)


# --------------------------------------------------------------------------- Frenet normal jumping at a vertex


def bent_pair(delta):
    """Two cubics joined with the same tangent and speed and the same curvature, the second
    one's osculating plane turned by ``delta`` about the tangent at the joint (as FreeCAD's
    helix, whose Frenet normal jumps by 1.1e-5 rad at its middle knot)."""
    p = np.array([[0, 0, 0], [1, 0, 0], [2, 0.5, 0], [3, 1.5, 0.3]], float)
    tangent = (p[3] - p[2]) / np.linalg.norm(p[3] - p[2])
    q0, q1 = p[3], 2 * p[3] - p[2]
    w = rotate_about(p[3] - 2 * p[2] + p[1], tangent, delta)
    q2 = 2 * q1 - q0 + w
    q = np.array([q0, q1, q2, q2 + [1.0, 0.2, 0.5]])
    knots = [0, 0, 0, 0, 1, 1, 1, 1]
    n_a = p[3] - 2 * p[2] + p[1]
    n_a = n_a - (n_a @ tangent) * tangent
    return Path([Nurbs(3, knots, p), Nurbs(3, knots, q)]), tangent, n_a / np.linalg.norm(n_a)


@pytest.mark.parametrize("delta", [2e-4, -5e-4])
def test_small_jump_of_the_frenet_normal_is_ramped_like_the_rmf_way(delta, monkeypatch):
    """A jump below 1e-3 rad keeps the cheap pointwise Frenet frame, ramped half on each side;
    it equals the RMF-based frame (the way larger jumps go) and is continuous at the joint,
    where its normal is halfway between the two Frenet normals; the ends are plain Frenet."""
    path, tangent, n_a = bent_pair(delta)
    fast = FrameField(path, "Frenet")
    assert fast.pointwise
    monkeypatch.setattr(FrameField, "_regular_frenet", lambda self: False)
    slow = FrameField(path, "Frenet")
    assert not slow.pointwise
    joint = path.offsets[1]
    s = np.union1d(np.linspace(0, path.length, 401), [joint - 1e-9, joint, joint + 1e-9])
    f, g = fast.at(s), slow.at(s)
    assert_orthonormal_right_handed(f)
    np.testing.assert_allclose(f, g, atol=1e-9)
    k = np.searchsorted(s, joint)
    assert np.abs(f[k + 1] - f[k - 1]).max() < 1e-8
    np.testing.assert_allclose(f[k][:, 0], rotate_about(n_a, tangent, delta / 2), atol=1e-9)
    monkeypatch.undo()
    plain = FrameField(Path([path.curves[0]]), "Frenet").at(np.array([0.0]))[0]
    np.testing.assert_allclose(f[0], plain, atol=1e-12)


def test_larger_jump_of_the_frenet_normal_goes_the_rmf_way():
    path, tangent, n_a = bent_pair(0.05)
    frames = FrameField(path, "Frenet")
    assert not frames.pointwise
    joint = path.offsets[1]
    f = frames.at(np.array([joint - 1e-9, joint + 1e-9]))
    assert np.abs(f[1] - f[0]).max() < 1e-7
    np.testing.assert_allclose(f[0][:, 0], rotate_about(n_a, tangent, 0.025), atol=1e-7)
