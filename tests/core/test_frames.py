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
from GenCone.core.frames import (
    FRAME_MODES,
    FixedFrames,
    FrenetFrames,
    default_normal,
    make_frames,
    rotate_about,
)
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
    frames = FrenetFrames(path)
    s = np.linspace(0.1, path.length - 0.1, 15)
    h = 1e-5
    tp, tm = frames.tangent(s + h), frames.tangent(s - h)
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
    f = FrenetFrames(path).at(np.linspace(0, path.length, 7))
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
    frames = FrenetFrames(path)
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
    frames = FrenetFrames(path)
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


def test_sharp_corner_raises_in_frenet_mode():
    """A polyline with a 90 degree corner: TrajectoryError mentioning the corner and where."""
    path = Path([nurbs_line([0, 0, 0], [1, 0, 0]), nurbs_line([1, 0, 0], [1, 1, 0])])
    with pytest.raises(TrajectoryError, match=r"sharp corner of 90 degrees at s=1 mm \(between edges 1 and 2\)"):
        make_frames(path, "Frenet")


def test_closed_polyline_corner_at_the_seam_raises():
    """A closed square: corners are checked between consecutive edges (the first at s=1)."""
    sq = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 0]]
    path = Path([nurbs_line(sq[i], sq[i + 1]) for i in range(4)])
    with pytest.raises(TrajectoryError, match="corner"):
        FrenetFrames(path)


def test_inflection_makes_frenet_undefined():
    """An S-shaped planar cubic inflects at u = 1/2 (by symmetry): asking for the Frenet frame
    there raises TrajectoryError suggesting the Fixed mode."""
    curve = Nurbs(3, [0, 0, 0, 0, 1, 1, 1, 1], [[0, 0, 0], [1, 1, 0], [2, -1, 0], [3, 0, 0]])
    path = Path([curve])
    frames = FrenetFrames(path)
    mid = path.arc_length_of(0, np.array([0.5]))
    with pytest.raises(TrajectoryError, match="Frenet frame is undefined.*Fixed"):
        frames.at(mid)


def test_unknown_mode_raises_input_error_naming_valid_modes():
    path = Path([nurbs_line([0, 0, 0], [0, 0, 1])])
    with pytest.raises(InputError, match="unknown FrameMode 'Bishop': use one of Frenet, Fixed"):
        make_frames(path, "Bishop")
    assert FRAME_MODES == ("Frenet", "Fixed")


# --------------------------------------------------------------------------- fixed frames


def test_fixed_frames_are_the_same_everywhere():
    """FixedFrames (thesis III.2.2.1): the first Frenet frame at every s, also on a path
    whose corner would stop Frenet."""
    path = circle_path(2.0)
    fixed = FixedFrames(path)
    s = np.linspace(0, path.length, 50)
    f = fixed.at(s)
    np.testing.assert_allclose(f, np.broadcast_to(f[0], f.shape), atol=0)
    np.testing.assert_allclose(f[0], FrenetFrames(path).at(np.array([0.0]))[0], atol=1e-14)
    assert_orthonormal_right_handed(f[:1])
    corner = Path([nurbs_line([0, 0, 0], [0, 0, 1]), nurbs_line([0, 0, 1], [1, 0, 1])])
    g = make_frames(corner, "Fixed").at(np.linspace(0, 2, 5))
    np.testing.assert_allclose(g, np.broadcast_to(np.eye(3), g.shape), atol=1e-15)


def test_fixed_frames_fall_back_to_default_normal_when_frenet_is_undefined_at_start():
    """A cubic whose first three poles are collinear and evenly spaced has C''(0) = 0, so the
    Frenet frame is undefined at s = 0: the fixed frame then uses default_normal of the start
    tangent (+X -> N = +Y, B = TG x N = +Z) and keeps it everywhere."""
    curve = Nurbs(3, [0, 0, 0, 0, 1, 1, 1, 1], [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 1, 0]])
    path = Path([curve])
    with pytest.raises(TrajectoryError, match="undefined"):
        FrenetFrames(path).at(np.array([0.0]))
    f = FixedFrames(path).at(np.linspace(0, path.length, 4))
    expected = np.array([[0, 0, 1], [1, 0, 0], [0, 1, 0]], float)  # columns N=Y, B=Z, TG=X
    np.testing.assert_allclose(f, np.broadcast_to(expected, f.shape), atol=1e-15)
    assert_orthonormal_right_handed(f)
