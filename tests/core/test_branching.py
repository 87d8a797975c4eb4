"""The Y junctions' geometry in the core (GenCone.core.branching): limit distances, tubes apart,
half-sections, against closed forms."""

import math

import numpy as np
import pytest

from GenCone.core import branching
from GenCone.core.bspline import Nurbs


def star(angles_deg):
    return [np.array([math.cos(math.radians(a)), math.sin(math.radians(a)), 0.0]) for a in angles_deg]


@pytest.mark.parametrize("angles, radius", [((180, 60, -60), 3.0), ((180, 20, -20), 2.0), ((180, 90, -45), 1.5)])
def test_limit_distances_are_the_thesis_rule_on_straight_branches(angles, radius):
    """Straight branches from the node: the spheres round two limit sections at distance d are
    2 d sin(theta / 2) - 2 R apart; the rule asks 0.5 * 2R (the constant written out), so d is
    (3 R) / (2 sin(theta_min / 2)) for the closest pair."""
    u = star(angles)
    d = branching.limit_distances(lambda x: np.array([x * v for v in u]), [radius] * 3, 100.0)
    theta = min(math.acos(np.clip(u[i] @ u[j], -1, 1)) for i in range(3) for j in range(i + 1, 3))
    assert abs(d - 3 * radius / (2 * math.sin(theta / 2))) < 2e-4


def test_no_limit_distance_when_the_branches_are_too_short():
    u = star((180, 60, -60))
    assert branching.limit_distances(lambda x: np.array([x * v for v in u]), [3.0] * 3, 5.0) is None


@pytest.mark.parametrize("gap, apart", [(4.0 + 1e-3, True), (4.0 - 1e-3, False)])
def test_tubes_are_apart_exactly_when_their_axes_are_farther_than_the_radii(gap, apart):
    """Two parallel straight tubes of radius 2 (a polyline without sag): apart when their axes
    are more than 4 apart, found (with the place) when less."""
    a = np.c_[np.linspace(0, 50, 11), np.zeros(11), np.zeros(11)]
    b = a + [0.0, gap, 0.0]
    found = branching.branches_apart([a, b], [(2.0, 0.0), (2.0, 0.0)])
    assert (found is None) == apart
    if not apart:
        i, j, dist, point = found
        assert {i, j} == {0, 1} and abs(dist - gap) < 1e-12 and abs(point[1]) < 1e-12


def test_the_sag_of_a_polyline_is_added_to_the_clearance():
    a = np.c_[np.linspace(0, 50, 11), np.zeros(11), np.zeros(11)]
    b = a + [0.0, 4.5, 0.0]
    assert branching.branches_apart([a, b], [(2.0, 0.0), (2.0, 0.0)]) is None
    assert branching.branches_apart([a, b], [(2.0, 0.3), (2.0, 0.3)]) is not None


def circle_row(radius, center, e1, e2, start=0.0, n=12):
    """A closed cubic B-spline through points of a circle (stored unwrapped over one period),
    starting at angle ``start`` in the plane (e1, e2)."""
    p = 3
    theta = start + 2 * math.pi * np.arange(n) / n
    pts = center + radius * (np.cos(theta)[:, None] * e1 + np.sin(theta)[:, None] * e2)
    poles = np.concatenate([pts, pts[:p]])
    knots = np.arange(n + 2 * p + 1, dtype=float)
    return Nurbs(p, knots, poles)


@pytest.mark.parametrize("start", [0.0, 0.4, 2.0])
def test_half_sections_run_from_the_highest_point_to_the_lowest_on_each_side(start):
    """A section round a branch along +x, in the plane of normal +z: its two halves run from the
    highest point (z max) to the lowest, the first on the +y side (normal x out), wherever the
    closed B-spline starts."""
    e1, e2 = np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])
    center = np.array([5.0, 0.0, 0.0])
    row = circle_row(2.0, center, e1, e2, start)
    cross = Nurbs(row.degree, row.knots, np.tile([1.0, 0.0, 0.0], (len(row.poles), 1)))
    end = branching.JunctionEnd(row, cross, center, np.array([1.0, 0.0, 0.0]))
    (left, _), (right, _) = branching.half_sections(end, np.array([0.0, 0.0, 1.0]))
    a, b = row.domain
    heights = row(np.linspace(a, b, 2001))[:, 2]
    for half, sign in ((left, 1), (right, -1)):
        d = half.evaluate(np.array([0.0, 1.0]), nd=1)
        ends, slope = d[0], d[1]
        # the extremes: above (below) every sampled height, the height's derivative zero there
        assert heights.max() - 1e-12 <= ends[0][2] < heights.max() + 1e-5
        assert heights.min() - 1e-5 < ends[1][2] <= heights.min() + 1e-12
        assert np.all(np.abs(slope[:, 2]) < 1e-9 * np.linalg.norm(slope, axis=1))
        inner = half(np.linspace(0.05, 0.95, 19))
        assert np.all(sign * inner[:, 1] > 0)
        # the half lies on the section: every point of it is a point of the row
        t = np.linspace(a, b, 4001)
        dense = row(t)
        assert max(np.min(np.linalg.norm(dense - q, axis=1)) for q in inner) < 1e-2


def tube_end(direction, radius, distance, length=20.0, start=0.3):
    """A straight tube's end at a node (the origin): its section ``distance`` from the node
    along ``direction``, the cone's derivative along it (u over [0, 1] for ``length``) and its
    second derivative, zero."""
    out = np.asarray(direction, float) / np.linalg.norm(direction)
    e1 = np.cross(out, [0.3, 0.5, 0.8])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(out, e1)
    center = distance * out
    row = circle_row(radius, center, e1, e2, start)
    cross = Nurbs(row.degree, row.knots, np.tile(length * out, (len(row.poles), 1)))
    flat = Nurbs(row.degree, row.knots, np.zeros_like(row.poles))
    return branching.JunctionEnd(row, cross, center, out, flat)


Y3D = [((-1, 0, 0), 3.0), ((0.6, 0.7, 0.3), 2.5), ((0.5, -0.8, -0.4), 2.0)]


def test_the_general_junction_closes_a_non_coplanar_y_exactly_g1():
    """Three straight tubes of three radii in 3D: both holes filled, their seams certified (the
    identities' Bernstein coefficients), every corner's curvatures agreeing (the bridges take
    the cones' own second derivative there), the bridges' rows the cones' sections."""
    ends = [tube_end(d, r, 8.0) for d, r in Y3D]
    junction = branching.y_junction(ends)
    assert len(junction.bridges) == 3 and len(junction.fills) == 2
    for f in junction.fills:
        assert f.residual < 1e-12 and max(f.seams) < 1e-11 and max(f.corner_mismatch) < 1e-10
    for (k, j), (deg, knots, poles) in zip(junction.pairs, junction.bridges):
        assert poles.shape[1] == 6  # quintic across
        for end, row in ((k, poles[:, 0]), (j, poles[:, -1])):
            centre, radius = ends[end].center, Y3D[end][1]
            # the row's points lie on the end's section (the circle's B-spline: within its own
            # deviation from the circle), in the section's plane
            pts = Nurbs(deg, knots, row)(np.linspace(0, 1, 33))
            assert np.all(np.abs((pts - centre) @ ends[end].out) < 1e-9)


def test_without_the_cones_curvature_at_the_corners_the_holes_have_no_fill(monkeypatch):
    """BRANCHING-NOTES trap 1 in a real junction: bridges that keep their cubic's second
    derivative at the holes' corners disagree there with each other on the curvature across the
    section, and no fill of one patch at a corner exists: the junction is refused, not faked."""
    ends = [tube_end(d, r, 8.0) for d, r in Y3D]
    real = branching.bridge_module.bridge

    def cubic_corners(*args, second=None, **kw):
        return real(*args, second=((None, None), (None, None)), **kw)

    monkeypatch.setattr(branching.bridge_module, "bridge", cubic_corners)
    with pytest.raises(branching.ValidityError, match="curvatures differ"):
        branching.y_junction(ends)


def test_the_plane_of_a_junction_is_the_plane_of_its_tangents():
    ends = [tube_end(d, r, 8.0) for d, r in Y3D]
    normal = branching.junction_normal(ends)
    outs = np.array([e.out for e in ends])
    # the smallest singular direction: no other unit vector is closer to all three
    rng = np.random.default_rng(3)
    other = rng.normal(size=(500, 3))
    other /= np.linalg.norm(other, axis=1, keepdims=True)
    assert np.sum((outs @ normal) ** 2) <= np.min(np.sum((outs @ other.T) ** 2, axis=0)) + 1e-12
    planar = [tube_end(d, 2.0, 8.0) for d in star([180, 60, -60])]
    assert abs(abs(branching.junction_normal(planar) @ [0, 0, 1.0]) - 1) < 1e-12


@pytest.mark.parametrize("directions", [
    [(0, 0, 1), (0, 1, 0), (0, 0, -1)],  # a T: two branches straight through the node
    [(-1, 0, 0), (1, 0, 0), (0, 0, 1)],
    [(0, 1, 0), (1, 0, 0), (0, 0, -1)],  # a cube's corner: the directions' singular values are equal
    [(0.5, 0, -0.866), (-0.25, 0.433, -0.866), (-0.25, -0.433, -0.866)],  # a tripod, legs down
])
@pytest.mark.parametrize("distance", [2.0, 8.0])
def test_three_branches_close_by_the_faces_of_their_triangle(directions, distance):
    """The holes of three branches face along the normal of the triangle of their directions:
    for a T it is the plane's (its straight-through pair has no side toward each other: the arcs
    are chosen by the turn round the normal), for a cube's corner and a tripod the plane closest
    to the directions through the node is another (any, for the corner; an upright one for the
    tripod), whose cuts would put a hole's corner where a bridge leaves along its branch."""
    ends = [tube_end(d, 1.0, distance) for d in directions]
    faces = branching.junction_faces(ends)
    tips = np.array([e.out for e in ends])
    n = np.cross(tips[1] - tips[0], tips[2] - tips[0])
    n /= np.linalg.norm(n)
    assert len(faces) == 2 and all(abs(abs(normal @ n) - 1) < 1e-12 for _, normal in faces)
    junction = branching.y_junction_at(ends)
    assert len(junction.fills) == 2
    for f in junction.fills:
        assert f.residual < 1e-12 and max(f.seams) < 1e-11 and max(f.corner_mismatch) < 1e-10
