"""Frames round a closed trajectory whose closing vertex is a vertex like any other (issue 16,
item 6; GenCone.core.frames, thesis III.2.4).

FreeCAD's periodic interpolation leaves a double knot where a cubic closes: C1 there, so the
curvature and the Frenet normal jump. Truths: such a ring's Frenet frame comes back to itself,
half the jump ramped away (linearly by length) over each curve next to the closing vertex, the
RMF's closing twist included, and elsewhere it is exactly the Frenet frame; a straight stretch
over the closing vertex is one stretch; every mode but Fixed comes back round a closed polygon
(turned by the closing corner's minimal rotation); the one frame that cannot close
(RotationMinimizing with SpreadClosingTwist off) says so, naming itself and the fix.
"""

import math

import numpy as np
import pytest

from GenCone.core.bspline import Nurbs, spline_interpolation
from GenCone.core.cone import ConeSpec, Section, build_cone
from GenCone.core.errors import ValidityError
from GenCone.core.frames import FrameField, minimal_rotation, rotate_about, signed_angle
from GenCone.core.laws import ConstantProfile
from GenCone.core import quaternion as quat
from GenCone.core.path import Path, nurbs_line


def wavy_points(n=8, radius=30.0, height=8.0):
    """n points round a wavy closed loop (three waves of +-height on a circle of radius)."""
    u = 2 * math.pi * np.arange(n) / n
    return np.c_[radius * np.cos(u), radius * np.sin(u), height * np.sin(3 * u + 0.3)]


def c1_ring(n=8):
    """A clamped cubic through the points and back to the first, the same tangent at both ends
    but not the same curvature: what FreeCAD's periodic interpolation gives once it is made
    not periodic (a double knot where it closes)."""
    pts = wavy_points(n)
    closed = np.vstack([pts, pts[:1]])
    x = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(closed, axis=0), axis=1))])
    slope = (pts[1] - pts[-1]) / (x[1] + x[-1] - x[-2])
    knots, poles = spline_interpolation(x, closed, 3, slopes=(slope, slope))
    return Nurbs(3, knots, poles)


def frenet(path, s, left=False):
    """The exact Frenet normals and unit tangents at arc lengths s, from the curves' derivatives
    (``left``: at the curves' ends, seen from the curve that ends there)."""
    normals, tangents = [], []
    for si in np.atleast_1d(s):
        i, t = path.locate(np.array([si]))
        fast = path.fast[i[0]]
        d = fast.evaluate(t, 2, left=left)
        tangent = d[1][0] / np.linalg.norm(d[1][0])
        perp = d[2][0] - (d[2][0] @ tangent) * tangent
        normals.append(perp / np.linalg.norm(perp))
        tangents.append(tangent)
    return np.array(normals), np.array(tangents)


def closing_jump(path):
    """Angle of the Frenet normal at s = 0 from the one at s = L (the closing vertex is G1)."""
    n_end, t_end = frenet(path, [path.length], left=True)
    n_start, t_start = frenet(path, [0.0])
    np.testing.assert_allclose(t_end, t_start, atol=1e-9)
    return float(signed_angle(n_end[0], n_start[0], t_start[0]))


def assert_continuous(frames, s):
    """No jump: every step of the frames is O(ds) (the ring's frames turn by 0.24 rad/mm at most)."""
    f = frames.at(s)
    steps = np.linalg.norm(np.diff(f, axis=0), axis=(1, 2))
    assert steps.max() < 0.5 * (s[1] - s[0])


def test_a_c1_ring_has_a_jump_of_the_frenet_normal_where_it_closes():
    """The premise: the curvature of the ring jumps where it closes, by much more than the
    pointwise Frenet frame takes (1e-3 rad), so the frame is built on the RMF."""
    path = Path([c1_ring()])
    assert path.closed and len(path.curves) == 1
    assert abs(closing_jump(path)) > math.radians(10)
    assert not FrameField(path, "Frenet").pointwise


def test_frenet_ring_comes_back_to_itself_with_the_jump_spread_over_its_curve():
    """One curve: it is both neighbours of the closing vertex, so the frame is the Frenet frame
    rolled by jump (s / L - 1/2) about the tangent, the same at s = 0 and s = L."""
    path = Path([c1_ring()])
    frames = FrameField(path, "Frenet")
    ends = frames.at(np.array([0.0, path.length]))
    np.testing.assert_allclose(ends[1], ends[0], atol=1e-9)
    jump = closing_jump(path)
    s = np.linspace(0.0, path.length, 201)
    normal, tangent = frenet(path, s[:-1])
    expected = rotate_about(normal, tangent, jump * (s[:-1] / path.length - 0.5))
    np.testing.assert_allclose(frames.at(s[:-1])[:, :, 0], expected, atol=1e-8)
    assert_continuous(frames, np.linspace(0.0, path.length, 4001))


def three_piece_ring():
    ring = c1_ring()
    inner = np.unique(ring.knots)[1:-1]
    first, rest = ring.split(float(inner[2]))
    second, third = rest.split(float(inner[5]))
    return Path([first, second, third])


def test_frenet_ring_is_exactly_frenet_away_from_the_closing_ramps():
    """Three curves (cut at C2 knots, where the Frenet normal is continuous): the middle one is
    the Frenet frame, the first one is rolled from -jump/2 at s = 0 to 0, the last one from 0
    to +jump/2 at s = L, so the frame closes."""
    path = three_piece_ring()
    assert path.closed and len(path.curves) == 3
    frames = FrameField(path, "Frenet")
    jump = closing_jump(path)
    a, b = path.offsets[1], path.offsets[2]
    middle = np.linspace(a, b, 60)
    normal, tangent = frenet(path, middle)
    np.testing.assert_allclose(frames.at(middle)[:, :, 0], normal, atol=1e-9)
    first = np.linspace(0.0, a, 40)
    normal, tangent = frenet(path, first)
    np.testing.assert_allclose(frames.at(first)[:, :, 0], rotate_about(normal, tangent, -0.5 * jump * (1 - first / a)),
                               atol=1e-8)
    last = np.linspace(b, path.length, 41)[:-1]
    normal, tangent = frenet(path, last)
    ramp = 0.5 * jump * (last - b) / (path.length - b)
    np.testing.assert_allclose(frames.at(last)[:, :, 0], rotate_about(normal, tangent, ramp), atol=1e-8)
    ends = frames.at(np.array([0.0, path.length]))
    np.testing.assert_allclose(ends[1], ends[0], atol=1e-9)


def skew_cubic():
    """A non-planar cubic from A = (0, 0, 0) to B = (10, 0, 0), bulging out of every plane."""
    return Nurbs(3, [0, 0, 0, 0, 1, 1, 1, 1], np.array([[0, 0, 0], [2, 6, 1], [8, 5, -4], [10, 0, 0]], float))


@pytest.mark.parametrize("straight_first", [False, True])
def test_a_straight_edge_over_the_closing_vertex_is_one_stretch(straight_first):
    """A cubic from A to B closed by the line back to A (mitred corners at A and B): the line
    has no Frenet normal, so its roll goes linearly by length from the cubic's normal at B to
    its normal at A, wherever the path starts; the cubic is exactly Frenet."""
    cubic = skew_cubic()
    line = nurbs_line(cubic.poles[-1], cubic.poles[0])
    curves = [line.reversed(), cubic.reversed()] if straight_first else [cubic, line]
    path = Path(curves)
    assert path.closed
    frames = FrameField(path, "Frenet")
    k = 0 if straight_first else 1  # the line
    ends = frames.at(np.array([0.0, path.length]))
    step = quat.to_matrix(minimal_rotation(ends[1][:, 2][None], ends[0][:, 2][None]))[0]
    np.testing.assert_allclose(step @ ends[1], ends[0], atol=1e-9)
    curved = np.linspace(path.offsets[1 - k], path.offsets[2 - k], 50)[1:-1]  # the corners are the next curve's
    np.testing.assert_allclose(frames.at(curved)[:, :, 0], frenet(path, curved)[0], atol=1e-9)
    on_line = np.linspace(path.offsets[k], path.offsets[k + 1], 30)[1:-1]
    roll = signed_angle(frames.at(on_line[:1])[0][:, 0], frames.at(on_line)[:, :, 0], frames.at(on_line)[:, :, 2])
    np.testing.assert_allclose(np.diff(roll, 2), 0.0, atol=1e-9)  # linear in s along the line


def skew_quadrilateral():
    corners = np.array([[0, 0, 0], [10, 0, 2], [10, 8, -1], [0, 8, 3]], float)
    return Path([nurbs_line(corners[i], corners[(i + 1) % 4]) for i in range(4)])


@pytest.mark.parametrize("mode", ["Frenet", "RotationMinimizing", "UpVector"])
def test_every_mode_comes_back_round_a_closed_polygon(mode):
    """A skew quadrilateral: its RMF comes back turned; each mode's frame at s = L, turned by
    the closing corner's minimal rotation, is its frame at s = 0."""
    path = skew_quadrilateral()
    assert path.closed
    frames = FrameField(path, mode, up=np.array([0.2, 0.1, 1.0]))
    end, start = frames.at(np.array([path.length, 0.0]))
    step = quat.to_matrix(minimal_rotation(end[:, 2][None], start[:, 2][None]))[0]
    np.testing.assert_allclose(step @ end, start, atol=1e-9)
    assert frames.closing_error() is None


@pytest.mark.parametrize("path_of", [lambda: Path([c1_ring()]), three_piece_ring, skew_quadrilateral])
@pytest.mark.parametrize("mode", ["Frenet", "UpVector"])
def test_closed_cones_close_into_rings(path_of, mode):
    """The cone of a 2 x 6 rectangle (its roll matters) on each closed trajectory is a ring
    (scaled to 0.4 x 1.2 round the quadrilateral, whose mitred corners it must not overlap)."""
    rect = [[1, -3], [1, 3], [-1, 3], [-1, -3], [1, -3]]
    section = Section.from_curves([nurbs_line(rect[i], rect[i + 1]) for i in range(4)])
    scale = 0.2 if path_of is skew_quadrilateral else 1.0
    spec = ConeSpec(path_of(), section, frame_mode=mode, profile=ConstantProfile(scale))
    assert build_cone(spec).ring


def test_a_frame_that_cannot_close_names_itself_and_the_fix():
    """RotationMinimizing with SpreadClosingTwist off comes back turned by the RMF's closing
    twist: the cone is refused naming that frame and how to close it, not the profile."""
    path = Path([c1_ring()])
    raw = FrameField(path, "RotationMinimizing", spread_closing_twist=False)
    message = raw.closing_error()
    assert message is not None and "RotationMinimizing frame comes back turned by" in message
    assert "turn SpreadClosingTwist on" in message
    for mode in ("Frenet", "RotationMinimizing", "UpVector", "Fixed"):
        assert FrameField(path, mode).closing_error() is None
    rect = [[1, -3], [1, 3], [-1, 3], [-1, -3], [1, -3]]
    section = Section.from_curves([nurbs_line(rect[i], rect[i + 1]) for i in range(4)])
    spec = ConeSpec(path, section, frame_mode="RotationMinimizing", spread_closing_twist=False)
    with pytest.raises(ValidityError, match="RotationMinimizing frame comes back turned .*turn SpreadClosingTwist on"):
        build_cone(spec)
