"""Sweep rules beyond one profile (thesis III.2.1-III.2.3): second and third profiles matched by
abscissa, morphing between key sections, and the junction of two cones."""

import math

import numpy as np
import pytest

from GenCone.core.bspline import Nurbs, evaluate_poles
from GenCone.core.cone import ConeSpec, Section, build_cone, join_cones
from GenCone.core.errors import InputError, NonPlanarSectionError, ProfileError, ValidityError
from GenCone.core.laws import ConstantProfile, CurveProfile, MatchedProfile, PointsProfile, turning_points
from GenCone.core.morph import morph, plan_morph
from GenCone.core.path import Path, nurbs_line

VASE = [(0, 0.55), (0.15, 0.75), (0.4, 1.0), (0.7, 0.65), (0.88, 0.6), (0.96, 0.68), (0.985, 0.64),
        (0.95, 0.58), (0.85, 0.53), (0.68, 0.57), (0.4, 0.9), (0.2, 0.62), (0.11, 0.35), (0.1, 0)]


def polygon(points):
    pts = [np.array([x, y, 0.0]) for x, y in points]
    return Section.from_curves([nurbs_line(a, b) for a, b in zip(pts, pts[1:] + pts[:1])])


def one_edge_circle(radius):
    """A full circle as one 9-pole clamped rational quadratic edge (a single vertex)."""
    w = math.sqrt(0.5)
    sq = np.array([[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0]], float)
    knots = np.array([0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4], float) * math.pi / 2
    return Section.from_curves([Nurbs(2, knots, np.c_[radius * sq, np.zeros(9)], [1, w, 1, w, 1, w, 1, w, 1])])


def circle(radius, quarter=4):
    """A circle of rational arcs (quarter arcs by default)."""
    arcs = []
    for k in range(quarter):
        a0, a1 = 2 * math.pi * k / quarter, 2 * math.pi * (k + 1) / quarter
        half = (a1 - a0) / 2
        mid = (a0 + a1) / 2
        poles = [[radius * math.cos(a0), radius * math.sin(a0), 0],
                 [radius / math.cos(half) * math.cos(mid), radius / math.cos(half) * math.sin(mid), 0],
                 [radius * math.cos(a1), radius * math.sin(a1), 0]]
        arcs.append(Nurbs(2, [0, 0, 0, 1, 1, 1], np.array(poles), [1, math.cos(half), 1]))
    return Section.from_curves(arcs)


def axis(length=100.0):
    return Path([nurbs_line([0, 0, 0], [0, 0, length])])


# --------------------------------------------------------------------------- morph formula


def test_morph_interpolates_direction_by_slerp_and_norm_linearly():
    """Thesis III.2.3.2.1: |V_u| = |V0| + u (|V1| - |V0|), the direction turning at constant rate."""
    v0, v1 = np.array([3.0, 0.0, 0.0]), 5.0 * np.array([math.cos(1.0), math.sin(1.0), 0.0])
    u = np.linspace(0, 1, 11)
    v = morph(np.broadcast_to(v0, (11, 3)), np.broadcast_to(v1, (11, 3)), u)
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), 3 + 2 * u, atol=1e-14)
    np.testing.assert_allclose(np.arctan2(v[:, 1], v[:, 0]), u * 1.0, atol=1e-14)
    np.testing.assert_allclose(v[0], v0, atol=1e-15)
    np.testing.assert_allclose(v[-1], v1, atol=1e-14)


def test_morph_of_a_zero_vector_is_linear():
    v = morph(np.array([0.0, 0, 0]), np.array([2.0, 0, 0]), np.array(0.25))
    np.testing.assert_allclose(v, [0.5, 0, 0], atol=1e-15)


# --------------------------------------------------------------------------- second profile


def test_turning_points_of_a_non_monotone_profile():
    """The vase turns back at its rim (x = 0.985..., a vertical tangent) and just before its end."""
    turns = turning_points(PointsProfile(VASE))
    assert len(turns) == 2
    assert turns[0][1] == pytest.approx(0.98506, abs=1e-5)


def test_second_profile_points_at_the_same_abscissas_follow_the_same_parametrisation():
    main = PointsProfile(VASE)
    other = PointsProfile([(x, 0.5 * y) for x, y in VASE])
    p = np.linspace(0, 1, 101)
    np.testing.assert_allclose(MatchedProfile(main, other).scale(p), 0.5 * main.evaluate(p)[1], atol=1e-14)


def test_second_profile_points_at_other_abscissas_are_inserted_by_abscissa():
    """Thesis III.2.1.2: a point of one profile is inserted into the other. Each profile keeps
    its own points: at the main profile's x = 0.3 the scale is the second profile's point 0.6,
    and at x = 0.5 it is the second profile's curve there."""
    main = PointsProfile([(0, 1), (0.5, 1.2), (1, 1)])
    other = PointsProfile([(0, 0.5), (0.3, 0.6), (1, 0.5)])
    matched = MatchedProfile(main, other)
    assert not matched.direct
    p_at = MatchedProfile._solve(main, 0.0, 1.0, np.array([0.3, 0.5, 0.8]))
    q_at = MatchedProfile._solve(other, 0.0, 1.0, np.array([0.5, 0.8]))
    scale = matched.scale(p_at)
    assert scale[0] == pytest.approx(0.6, abs=1e-12)
    np.testing.assert_allclose(scale[1:], other.evaluate(q_at)[1], atol=1e-12)


def test_second_profile_points_that_do_not_turn_back_with_the_profile():
    with pytest.raises(ProfileError, match="turns back .* at x=0.985.* so the profile 2 must turn back"):
        MatchedProfile(PointsProfile(VASE), PointsProfile([(0, 1), (0.05, 1), (0.1, 1)]))


def line2(a, b):
    return Nurbs(1, [0, 0, 1, 1], np.array([a, b], float))


def curve_profile(points):
    return CurveProfile([line2(a, b) for a, b in zip(points, points[1:])])


def test_second_profile_curve_matched_by_abscissa():
    """Two polyline profiles with different vertices: the second's scale is read at the same x."""
    main = curve_profile([(0, 1.0), (0.6, 0.8), (1, 0.5)])
    other = curve_profile([(0, 0.4), (0.3, 0.5), (1, 0.2)])
    matched = MatchedProfile(main, other)
    p = np.linspace(0, 1, 41)
    x = main.evaluate(p)[0]
    expected = np.interp(x, [0, 0.3, 1], [0.4, 0.5, 0.2])
    np.testing.assert_allclose(matched.scale(p), expected, atol=1e-12)
    # the second profile's vertex (x = 0.3) is a crease of the surface: a break at that p
    assert len(matched.breaks) == 1
    assert main.evaluate(np.array(matched.breaks))[0][0] == pytest.approx(0.3, abs=1e-12)


@pytest.mark.parametrize("other, words", [
    ([(0.1, 0.4), (1, 0.2)], "start at the same abscissa"),
    ([(0, 0.4), (0.9, 0.2)], "end at the same abscissa"),
    ([(0, 0.4), (0.9, 0.3), (0.5, 0.2), (1, 0.1)], "turns back (vertical tangent or cusp) at x=0.9 where the profile does not"),
])
def test_second_profile_breaking_the_rules(other, words):
    main = curve_profile([(0, 1.0), (1, 0.5)])
    with pytest.raises(ProfileError) as info:
        MatchedProfile(main, curve_profile(other))
    assert words in str(info.value)


def test_second_profile_turning_back_at_another_abscissa():
    main = curve_profile([(0, 1.0), (0.9, 0.8), (0.5, 0.2)])
    other = curve_profile([(0, 0.6), (0.8, 0.5), (0.5, 0.1)])
    with pytest.raises(ProfileError, match="turns back at x=0.9 but the profile 2 at x=0.8"):
        MatchedProfile(main, other)


def test_ellipse_tube_from_a_second_profile():
    """A circle with P1 = 1 and P2 = 0.5 sweeps an elliptic tube: every surface point (u, v) lies
    on x^2 + (y / 0.5)^2 = r^2 within the tolerance."""
    spec = ConeSpec(axis(), circle(10.0), profile2=ConstantProfile(0.5), tolerance=1e-5)
    g = build_cone(spec)
    for patch in g.patches:
        rows = evaluate_poles(patch.u_knots, patch.u_degree, patch.poles, np.linspace(0, 1, 21))[0]
        v = np.linspace(patch.v_knots[patch.v_degree], patch.v_knots[-patch.v_degree - 1], 41)
        pts = np.stack([evaluate_poles(patch.v_knots, patch.v_degree, row, v)[0] for row in rows])
        r = np.hypot(pts[..., 0], pts[..., 1] / 0.5)
        assert np.abs(r - 10.0).max() <= 2 * 1e-5


def test_profiles_reaching_zero_at_different_ends():
    spec = ConeSpec(axis(), circle(5.0), profile=PointsProfile([(0, 1), (1, 0)]), profile2=ConstantProfile(0.5))
    with pytest.raises(ValidityError, match="flatten to a line"):
        build_cone(spec)


def test_non_planar_section_needs_a_third_profile():
    t = np.linspace(0, 2 * math.pi, 5)[:-1]
    pts = np.c_[5 * np.cos(t), 5 * np.sin(t), [0, 1, 0, 1]]
    section = Section.from_curves([nurbs_line(pts[i], pts[(i + 1) % 4]) for i in range(4)])
    with pytest.raises(NonPlanarSectionError, match="third profile"):
        build_cone(ConeSpec(axis(), section))
    g = build_cone(ConeSpec(axis(), section, profile3=PointsProfile([(0, 1), (1, 0.5)])))
    # the z of the section's poles (local z -> tangent = +Z) is scaled by P3: 1 at the start, 0.5 at the end
    start = g.patches[0].poles[0]
    end = g.patches[0].poles[-1]
    assert np.ptp(start[:, 2]) == pytest.approx(1.0, abs=1e-12)
    assert np.ptp(end[:, 2]) == pytest.approx(0.5, abs=1e-12)


# --------------------------------------------------------------------------- morphing


def test_square_to_circle_plan_cuts_the_circle_where_the_square_has_corners():
    square = polygon([(-10, -10), (10, -10), (10, 10), (-10, 10)])
    plan = plan_morph([(0.0, square), (1.0, one_edge_circle(12.0))], 1e-4)
    assert len(plan.poles) == 4
    # each piece's first pole on the circle is the circle's point facing the square's corner
    for pieces in plan.poles:
        corner = pieces[0][0]
        on_circle = pieces[1][0]
        assert np.linalg.norm(on_circle) == pytest.approx(12.0, abs=1e-9)
        angle = math.degrees(math.atan2(corner[0] * on_circle[1] - corner[1] * on_circle[0], corner[:2] @ on_circle[:2]))
        assert abs(angle) < 1e-3


def test_renumbering_matches_a_rotated_and_reversed_target():
    """The target polygon is the start one rotated by one vertex and run the other way: the
    plan finds the correspondence (every piece's start moves by at most the size change)."""
    start = polygon([(-10, -10), (10, -10), (10, 10), (-10, 10)])
    target = polygon([(12, 12), (12, -12), (-12, -12), (-12, 12)])  # clockwise, starting elsewhere
    plan = plan_morph([(0.0, start), (1.0, target)], 1e-4)
    for pieces in plan.poles:
        np.testing.assert_allclose(pieces[1][0], 1.2 * pieces[0][0], atol=1e-6)


def test_morph_sections_must_be_at_increasing_p():
    spec = ConeSpec(axis(), circle(5.0), sections=[(0.6, circle(4.0)), (0.4, circle(3.0))])
    with pytest.raises(InputError, match="increasing p"):
        build_cone(spec)


# --------------------------------------------------------------------------- junction


def test_junction_is_one_c2_surface():
    """Two tubes with a gap: one cubic surface through both point matrices (thesis III.2.3.1),
    C2 at every knot, in the bridge too (second u-derivatives from both sides agree)."""
    first = ConeSpec(axis(50.0), circle(5.0))
    second = ConeSpec(Path([nurbs_line([20, 0, 80], [40, 0, 130])]), circle(5.0), profile=PointsProfile([(0, 1), (1, 0.6)]))
    g = join_cones(first, second)
    assert len(g.segments) == 1 and {p.section_index for p in g.patches} == set(range(len(g.patches)))
    patch = g.patches[0]
    knots = np.unique(patch.u_knots)[1:-1]
    eps = 1e-9
    left = evaluate_poles(patch.u_knots, 3, patch.poles, knots - eps, 2)[2]
    right = evaluate_poles(patch.u_knots, 3, patch.poles, knots + eps, 2)[2]
    scale = np.abs(left).max()
    assert np.abs(left - right).max() <= 1e-6 * scale
    assert g.start_cap == g.end_cap == "planar"


def test_junction_refuses_a_cone_with_a_crease():
    bent = Path([nurbs_line([0, 0, 0], [0, 0, 50]), nurbs_line([0, 0, 50], [30, 0, 80])])
    with pytest.raises(InputError, match="must be smooth"):
        join_cones(ConeSpec(bent, circle(3.0)), ConeSpec(Path([nurbs_line([40, 0, 100], [60, 0, 130])]), circle(3.0)))


def c2_square(half=4.0):
    """A closed uniform cubic B-spline with each corner of a square tripled (thesis III.2.3.2.2,
    a section "C2 but not G2"): C2 in its parameter, it stops at the corners (C' = 0), so
    geometrically it is the square."""
    corners = np.array([[half, half, 0], [-half, half, 0], [-half, -half, 0], [half, -half, 0]], float)
    poles = np.repeat(corners, 3, axis=0)
    knots = np.arange(-3, len(poles) + 4, dtype=float)
    return Section.from_curves([Nurbs(3, knots, np.concatenate([poles, poles[:3]]), periodic=True)])


def test_morph_to_a_c2_section_that_is_not_g2_tracks_its_corners():
    """Circle -> a C2 square whose corners are tripled control points: the morph finds the four
    corners where the curve stops (from its higher derivatives) and moves the circle's points
    facing them onto them, as it does for a polygon's vertices."""
    plan = plan_morph([(0.0, one_edge_circle(5.0)), (1.0, c2_square())], 1e-4)
    ends = [pieces[1][0] for pieces in plan.poles]
    for corner in ([4, 4], [-4, 4], [-4, -4], [4, -4]):
        k = int(np.argmin([np.linalg.norm(e[:2] - corner) for e in ends]))
        assert np.linalg.norm(ends[k][:2] - corner) < 1e-9  # a piece starts at the corner
        on_circle = plan.poles[k][0][0]
        assert np.linalg.norm(on_circle) == pytest.approx(5.0, abs=1e-9)
        angle = math.atan2(corner[0] * on_circle[1] - corner[1] * on_circle[0], np.dot(corner, on_circle[:2]))
        assert abs(angle) < 0.01
    geometry = build_cone(ConeSpec(axis(), one_edge_circle(5.0), sections=[(1.0, c2_square())]))
    assert geometry.error_bound < 1e-3

