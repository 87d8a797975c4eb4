"""The validity check (thesis chapter IV), numpy only: local folds against the exact condition,
global overlaps, bands slipping between sections, self-intersecting curves, all findings listed."""

import math

import numpy as np
import pytest

from GenCone.core.bspline import Nurbs, spline_interpolation
from GenCone.core.cone import ConeSpec, Section
from GenCone.core.errors import InputError, ValidityError
from GenCone.core.laws import CurveProfile, LinearTwist, PointsProfile
from GenCone.core.path import Path, nurbs_line
from GenCone.core.validity import (RULES, TOLERANCES, aabb_pairs, check_spec, crossings_text, require_valid,
                                   segment_distance, segments_cross_2d, surface_crossings, triangle_distances,
                                   triangles_cross)
from GenCone.core.validity.overlap import _sections_overlap

from test_sweep_rules import VASE, axis, circle, polygon


def arc(radius, angle, centre=(0.0, 0.0)):
    """A planar arc of a circle (rational quadratic pieces of at most 90 degrees), from angle 0."""
    pieces = max(1, int(math.ceil(angle / (math.pi / 2) - 1e-9)))
    curves = []
    for k in range(pieces):
        a0, a1 = angle * k / pieces, angle * (k + 1) / pieces
        half, mid = (a1 - a0) / 2, (a0 + a1) / 2
        c = np.array([centre[0], centre[1], 0.0])
        poles = np.array([c + radius * np.array([math.cos(a0), math.sin(a0), 0]),
                          c + radius / math.cos(half) * np.array([math.cos(mid), math.sin(mid), 0]),
                          c + radius * np.array([math.cos(a1), math.sin(a1), 0])])
        curves.append(Nurbs(2, [0, 0, 0, 1, 1, 1], poles, [1, math.cos(half), 1]))
    return curves


def offset_circle(radius, cx, cy=0.0):
    sec = circle(radius)
    return Section([c.transformed(np.eye(3), [cx, cy, 0.0]) for c in sec.curves], True)


def helix(radius, pitch, turns, per_turn=48):
    t = np.linspace(0.0, 2 * math.pi * turns, int(per_turn * turns) + 1)
    pts = np.stack([radius * np.cos(t), radius * np.sin(t), pitch * t / (2 * math.pi)], axis=1)
    knots, poles = spline_interpolation(t, pts, 5)
    return Path([Nurbs(5, knots, poles)])


def one_curve_circle(r, centre=(0.0, 0.0), start=0.0):
    """A circle as one rational quadratic of three 120-degree spans, as FreeCAD gives it, its
    first pole at angle ``start``: the check samples it at 24 points, whose chords are 0.86 %
    of r inside the circle."""
    poles = []
    for k in range(3):
        a = start + 2 * math.pi * k / 3
        poles.append([centre[0] + r * math.cos(a), centre[1] + r * math.sin(a), 0.0])
        poles.append([centre[0] + 2 * r * math.cos(a + math.pi / 3), centre[1] + 2 * r * math.sin(a + math.pi / 3), 0.0])
    poles.append(poles[0])
    return Section.from_curves([Nurbs(2, [0, 0, 0, 1, 1, 2, 2, 3, 3, 3], np.array(poles), [1, .5, 1, .5, 1, .5, 1])])


def rules(findings):
    return sorted({f.rule for f in findings if f.severity == "error"})


# --------------------------------------------------------------------------- local overlap


@pytest.mark.parametrize("r, folds", [(4.5, False), (5.5, True)])
def test_local_fold_is_where_the_section_reaches_the_centre_of_curvature(r, folds):
    """A circle of radius r along an arc of radius 5: the sweep folds exactly when r > 5."""
    spec = ConeSpec(Path(arc(5.0, 2.0)), circle(r))
    found = check_spec(spec)
    assert rules(found) == (["local-overlap"] if folds else [])
    if folds:
        f = found[0]
        assert "centre of curvature" in f.message and "radius 5 mm" in f.message
        assert 0 <= f.p <= 1 and f.x == pytest.approx(f.p) and f.s == pytest.approx(f.p * 10.0)


@pytest.mark.parametrize("ratio, folds", [(0.99, False), (1.005, True)])
def test_a_tube_folds_exactly_beyond_the_radius_of_its_bend(ratio, folds):
    """A circle of radius r along an arc of radius R = 30 (Frenet frame, constant profile):
    the sweep folds where 1 - r / R < 0, so r = 0.99 R passes (its inner wall 0.3 mm from the
    centre of curvature) and r = 1.005 R is refused."""
    spec = ConeSpec(Path(arc(30.0, 2.0)), one_curve_circle(ratio * 30.0))
    found = check_spec(spec)
    assert rules(found) == (["local-overlap"] if folds else [])
    if folds:
        assert "radius 30 mm" in found[0].message and "extends 30.15 mm" in found[0].message


def local_rule(spec):
    """The local rule's findings alone (the global looks refuse a tube whose inner wall comes
    within the touching distance of itself across the bend)."""
    from GenCone.core.cone import prepare, validate
    from GenCone.core.validity.local import local_folds
    from GenCone.core.validity.rows import place_rows
    from GenCone.core.validity.tolerances import TOLERANCES

    return local_folds(place_rows(spec, prepare(spec), validate(spec), TOLERANCES))[0]


def turned_circle(r):
    """One rational curve whose samples miss the point nearest the centre of curvature."""
    return one_curve_circle(r, start=0.4)


@pytest.mark.parametrize("radius, tolerance, section", [(5.0, 1e-3, circle), (30.0, 1e-5, one_curve_circle),
                                                         (30.0, 1e-5, turned_circle), (300.0, 1e-2, circle)])
def test_the_local_margin_is_the_tolerance(radius, tolerance, section):
    """The margin is derived, not tuned: the section must stay the cone's Tolerance away from
    the centre of curvature (the built surface is within Tolerance of the exact one). So the
    largest tube the local rule accepts along an arc of radius R has r = R - Tolerance: found
    by bisection to a thousandth of the Tolerance (which also shows the ratio exact to that,
    between the section's samples too: Newton on the curve finds its point)."""
    lo, hi = radius - 4 * tolerance, radius + 4 * tolerance
    while hi - lo > 1e-3 * tolerance:
        mid = 0.5 * (lo + hi)
        if local_rule(ConeSpec(Path(arc(radius, 2.0)), section(mid), tolerance=tolerance)):
            hi = mid
        else:
            lo = mid
    print("R = %g, Tolerance %g: largest r accepted R - %.6g Tolerance" % (radius, tolerance, (radius - lo) / tolerance))
    assert lo == pytest.approx(radius - tolerance, abs=2e-3 * tolerance)


def parabola(a=20.0, h=5.0):
    """The parabola y = h x^2 / a^2 from x = -a to 2a (one quadratic Bezier): its curvature,
    2 h / a^2 at the vertex x = 0, falls off on both sides, and the vertex is at no row."""
    return Path([Nurbs(2, [0, 0, 0, 1, 1, 1], np.array([[-a, h, 0], [a / 2, -2 * h, 0], [2 * a, 4 * h, 0]], float))])


@pytest.mark.parametrize("off, folds", [(-2.0, False), (-0.5, True)])
def test_the_fold_between_rows_is_found_by_refining_in_p(off, folds):
    """Along the parabola the section comes nearest its centre of curvature at the vertex,
    where the radius of curvature is rho = a^2 / (2 h): a circle of radius rho + off Tolerance
    folds exactly when off > -1, though no row is at the vertex (the rows' ratios alone, off
    it by a fraction of their spacing, would miss the fold at off = -0.5)."""
    rho = 20.0 ** 2 / (2 * 5.0)
    found = local_rule(ConeSpec(parabola(), circle(rho + off * 1e-3)))
    assert bool(found) == folds
    if folds:
        x = found[0].x * parabola().length  # the vertex is where the tangent is horizontal
        d = parabola().evaluate(np.array([x]), 1)[1][0]
        assert abs(d[1] / d[0]) < 1e-4


KEYS = [(0.0, 0.0, 0.0, 0.0), (1.0, 40.0, 0.0, 0.0)]  # the section tilts about N by 40 degrees


@pytest.mark.parametrize("along", ["Trajectory", "Profile"])
@pytest.mark.parametrize("stretch, folds", [(1.01, False), (0.99, True)])
def test_a_section_tilting_too_fast_folds(along, stretch, folds):
    """Orientation keys tilting a square of half side a about N by phi(x) = 40 degrees x along
    a straight line of length L: a point at y moves across the tilted plane at
    1 + y phi' / cos(phi) times the spine's speed, least at y = -a and phi = 40 degrees. With
    the margin (Tolerance across the plane) the sweep is accepted for L > (a + Tolerance)
    phi_1 / cos(phi_1). Along the profile (x = p) the tilt is a derivative at a fixed abscissa."""
    from GenCone.core.laws import OrientationLaw

    a, phi = 10.0, math.radians(40.0)
    length = stretch * (a + 1e-3) * phi / math.cos(phi)
    square = polygon([(-a, -a), (a, -a), (a, a), (-a, a)])
    spec = ConeSpec(axis(length), square, orientation=OrientationLaw(KEYS), twist_along=along)
    assert bool(local_rule(spec)) == folds


@pytest.mark.parametrize("last, folds", [(0.98, False), (1.02, True)])
def test_a_morphing_section_folds_where_it_grows_past_the_bend(last, folds):
    """A circle of radius 0.9 R morphing into one of radius ``last`` R along an arc of radius
    R: the sweep folds only if the section grows past the centre of curvature."""
    spec = ConeSpec(Path(arc(30.0, 2.0)), one_curve_circle(27.0), sections=[(1.0, one_curve_circle(last * 30.0))])
    found = local_rule(spec)
    assert bool(found) == folds
    if folds:
        assert found[0].p > 0.5


def test_a_fat_section_on_the_convex_side_passes():
    """Sharper than the thesis: a circle of radius 5 centred 6.5 mm outside an arc of radius 3
    reaches 11.5 mm from the spine, far beyond the curvature radius, but only outwards (the
    Frenet normal points to the centre: local x -> N, so the section sits at x = -6.5)."""
    outside = ConeSpec(Path(arc(3.0, 2.0)), offset_circle(5.0, -6.5))
    assert check_spec(outside) == []
    inside = ConeSpec(Path(arc(3.0, 2.0)), offset_circle(1.0, 2.5))  # reaches 3.5 > 3 inwards
    assert "local-overlap" in rules(check_spec(inside))


def test_twist_does_not_fold_a_straight_cone():
    square = polygon([(-5, -5), (5, -5), (5, 5), (-5, 5)])
    assert check_spec(ConeSpec(axis(100.0), square, twist=LinearTwist(720))) == []


def test_corner_too_tight_for_the_section():
    """A polyline corner of 150 degrees: the miter planes of a 10 mm wide section cross within
    the 4 mm edge that follows it."""
    pts = [np.array(p, float) for p in ([0, 0, 0], [0, 0, 40], [4 * math.sin(math.radians(150)), 0,
                                                                  40 + 4 * math.cos(math.radians(150))],
                                         [20, 0, 0])]
    path = Path([nurbs_line(a, b) for a, b in zip(pts, pts[1:])])
    found = check_spec(ConeSpec(path, circle(5.0)))
    assert "local-overlap" in rules(found)
    assert any("miter plane of the corner" in f.message for f in found)


def test_picture_frame_corners_pass():
    pts = [np.array(p, float) for p in ([0, 0, 0], [100, 0, 0], [100, 60, 0], [0, 60, 0], [0, 0, 0])]
    path = Path([nurbs_line(a, b) for a, b in zip(pts, pts[1:])])
    assert check_spec(ConeSpec(path, polygon([(-3, -3), (3, -3), (3, 3), (-3, 3)]))) == []


# --------------------------------------------------------------------------- global and band overlap


@pytest.mark.parametrize("pitch, overlaps", [(6.0, False), (3.0, True)])
def test_helix_turns_overlap_when_the_pitch_is_below_the_tube_diameter(pitch, overlaps):
    spec = ConeSpec(helix(10.0, pitch, 2.5), circle(2.0))
    found = check_spec(spec)
    if overlaps:
        assert set(rules(found)) & {"global-overlap", "band-overlap"}
        f = [f for f in found if f.rule in ("global-overlap", "band-overlap")][0]
        assert "runs into itself" in f.message or "slips between" in f.message
    else:
        assert found == []


def test_hairpin_legs_overlap():
    """Up 50 mm, down again 3 mm away: tubes of radius 2 overlap along the legs."""
    pts = [np.array(p, float) for p in ([0, 0, 0], [0, 0, 50], [3, 0, 50], [3, 0, 0])]
    path = Path([nurbs_line(a, b) for a, b in zip(pts, pts[1:])])
    found = check_spec(ConeSpec(path, circle(2.0)))
    assert "global-overlap" in rules(found) or "band-overlap" in rules(found)


def test_a_section_slipping_between_two_others_is_caught_by_the_bands():
    """The thesis' blind spot (IV.5): part A is a box sampled by two sections, at z = 0 and
    z = 10; a thin part B crosses it at z = 5 between them. No section of B meets a section of
    A, but B's band crosses A's band."""
    square = np.array([[-5, -5], [5, -5], [5, 5], [-5, 5]], float)
    a0 = np.c_[square, np.zeros(4)]
    a1 = np.c_[square, np.full(4, 10.0)]
    thin = np.array([[0, -1, 4.5], [0, 1, 4.5], [0, 1, 5.5], [0, -1, 5.5]], float)
    b0 = thin + [-8, 0, 0]
    b1 = thin + [8, 0, 0]
    b_mid = thin
    nz, nx = np.array([0, 0, 1.0]), np.array([1.0, 0, 0])
    for a in (a0, a1):
        for b in (b0, b_mid, b1):
            assert not _sections_overlap(a, nz, b, nx)
    # the bands: quads (a0[j], a1[j], a1[j+1], a0[j+1]) and (b0[k], b1[k], b1[k+1], b0[k+1])
    tris_a, tris_b = [], []
    for j in range(4):
        k = (j + 1) % 4
        tris_a += [[a0[j], a1[j], a1[k]], [a0[j], a1[k], a0[k]]]
        tris_b += [[b0[j], b1[j], b1[k]], [b0[j], b1[k], b0[k]]]
    ta, tb = np.array(tris_a), np.array(tris_b)
    pairs_a = np.repeat(ta, len(tb), axis=0)
    pairs_b = np.tile(tb, (len(ta), 1, 1))
    assert triangles_cross(pairs_a, pairs_b, 1e-9).any()


def test_a_closed_ring_does_not_overlap_itself():
    spec = ConeSpec(Path(arc(30.0, 2 * math.pi)), circle(5.0))
    assert spec.trajectory.closed
    assert check_spec(spec) == []


def test_the_vase_passes_and_its_rim_is_not_an_overlap():
    spec = ConeSpec(axis(160.0), circle(45.0), profile=PointsProfile(VASE))
    assert check_spec(spec) == []


# --------------------------------------------------------------------------- curve rules


def test_self_intersecting_profile():
    """A profile that goes up to x = 0.9 and comes back down crossing its own way up."""
    bad = [(0, 0.5), (0.9, 0.7), (0.6, 0.4), (0.3, 0.9), (0.2, 0.0)]
    lines = [Nurbs(1, [0, 0, 1, 1], np.array([a, b], float)) for a, b in zip(bad, bad[1:])]
    found = check_spec(ConeSpec(axis(), circle(5.0), profile=CurveProfile(lines)))
    assert "profile-self-intersection" in rules(found)
    f = [f for f in found if f.rule == "profile-self-intersection"][0]
    assert "crosses itself" in f.message
    # the way up, y = 0.5 + 2x/9, is crossed by (0.6, 0.4)-(0.3, 0.9) at x = 0.9 / (2/9 + 5/3)
    # and by (0.3, 0.9)-(0.2, 0), y = 9x - 1.8, at x = 2.3 / (9 - 2/9)
    assert min(abs(f.x - 0.9 / (2 / 9 + 5 / 3)), abs(f.x - 2.3 / (9 - 2 / 9))) < 1e-3


def test_self_intersecting_trajectory():
    """A figure of eight in the XY plane: the trajectory crosses itself at the origin."""
    t = np.linspace(0, 2 * math.pi, 97)
    pts = np.stack([40 * np.sin(t), 20 * np.sin(2 * t), np.zeros_like(t)], axis=1)
    knots, poles = spline_interpolation(t[:-1].tolist() + [t[-1]], pts[:-1], 5, periodic=True)
    path = Path([Nurbs(5, knots, poles, periodic=True)])
    found = check_spec(ConeSpec(path, circle(1.0)))
    assert "trajectory-self-intersection" in rules(found)
    f = [f for f in found if f.rule == "trajectory-self-intersection"][0]
    assert "passes through itself" in f.message
    where = np.array([float(v) for v in f.message.split("itself at (")[1].split(")")[0].split(",")])
    assert np.linalg.norm(where) < 1e-6
    assert f.s == pytest.approx(0.0, abs=1e-6) or f.x == pytest.approx(0.5, abs=1e-3)


def test_input_rules_become_one_finding():
    spec = ConeSpec(axis(), circle(5.0), tolerance=-1.0)
    found = check_spec(spec)
    assert [f.rule for f in found] == ["input"] and "Tolerance must be a positive length" in found[0].message


# --------------------------------------------------------------------------- reporting


def test_every_violation_is_listed_and_downgraded_rules_only_warn():
    """A tight bend and a pitch below the diameter: both rules are reported in one error; with
    them downgraded, require_valid passes and returns the warnings."""
    spec = ConeSpec(helix(3.0, 2.0, 2.0), circle(3.5))
    with pytest.raises(ValidityError) as info:
        require_valid(spec)
    found = info.value.findings
    assert "local-overlap" in rules(found) and len(set(rules(found))) >= 2
    assert str(info.value).startswith("%d problems" % len([f for f in found if f.severity == "error"]))
    warnings = require_valid(spec, warn=RULES)
    assert warnings and all(f.severity == "warning" for f in warnings)


def test_the_check_and_the_build_share_one_prepared():
    """prepare(spec) makes the derived data once, when first asked for: the check and the build
    given the same Prepared use the same frame field (a round tube's RMF); a spec the
    input rules refuse raises nothing when prepared, and a Prepared of another spec is refused."""
    from GenCone.core.cone import ConeSampler, build_cone, prepare, prepare_section

    t = np.linspace(0.0, 2 * math.pi, 25)
    knots, poles = spline_interpolation(t, np.stack([10 * np.cos(t), 10 * np.sin(t), t], axis=1), 3)
    spec = ConeSpec(Path([Nurbs(3, knots, poles)]), one_curve_circle(2.0))
    prepared = prepare(spec)
    assert "frames" not in vars(prepared)  # nothing made yet
    assert check_spec(spec, prepared=prepared) == []
    frames = prepared.frames
    assert prepared.round_tube and frames.mode == "RotationMinimizing"  # a round tube in a Frenet frame
    build_cone(spec, prepared)
    assert prepared.frames is frames
    sampler = ConeSampler(spec, prepare_section(spec.section, 1e-3), prepared=prepared)
    assert sampler.frames is frames and sampler.round
    with pytest.raises(ValueError, match="another ConeSpec"):
        ConeSampler(ConeSpec(spec.trajectory, circle(2.0)), sampler.pieces, prepared=prepared)
    bad = ConeSpec(axis(), circle(5.0), frame_mode="Sideways")
    assert [f.rule for f in check_spec(bad, prepared=prepare(bad))] == ["input"]
    turning = prepare(ConeSpec(axis(), circle(2.0), PointsProfile(TURNING)))
    assert len(turning.profile_turns) == 2 and prepare(spec).profile_turns == []


# --------------------------------------------------------------------------- primitives


@pytest.mark.parametrize("shape", ["rectangle", "figure of eight", "coil"])
def test_the_trajectory_rule_s_segment_pairs_are_every_overlapping_box_pair(shape):
    """The trajectory's crossing rule pairs its polyline's segments by their middles on a grid
    (broadphase.near_pairs at h + 2e-9 L, then the boxes): the same pairs as comparing every
    pair of boxes, on a rectangle (sides whose segments share an axis), a figure of eight (a
    crossing) and a coil (turns close together)."""
    from GenCone.core.validity import curves

    if shape == "rectangle":
        pts = [np.array(p, float) for p in ([0, 0, 0], [100, 0, 0], [100, 60, 0], [0, 60, 0], [0, 0, 0])]
        path = Path([nurbs_line(a, b) for a, b in zip(pts, pts[1:])])
    elif shape == "coil":
        path = helix(5.0, 0.5, 12)
    else:
        t = np.linspace(0, 2 * math.pi, 97)
        pts = np.stack([40 * np.sin(t), 20 * np.sin(2 * t), np.zeros_like(t)], axis=1)
        knots, poles = spline_interpolation(t[:-1].tolist() + [t[-1]], pts[:-1], 5, periodic=True)
        path = Path([Nurbs(5, knots, poles, periodic=True)])
    seen = {}
    plain = curves.segment_distance

    def spy(p0, p1, q0, q1):
        seen["pairs"] = {tuple(np.round(np.r_[a, b], 9)) for a, b in zip(p0, q0)}
        return plain(p0, p1, q0, q1)

    L, n = path.length, 1024
    s = np.linspace(0.0, L, n + 1)
    pts = path.point(s)
    lo = np.minimum(pts[:-1], pts[1:]) - 1e-9 * L
    hi = np.maximum(pts[:-1], pts[1:]) + 1e-9 * L
    i, j = np.triu_indices(n, 1)
    gap = np.abs(s[j] - s[i])
    if path.closed:
        gap = np.minimum(gap, L - gap)
    want = np.all((lo[i] <= hi[j]) & (lo[j] <= hi[i]), axis=1) & (gap > 3.5 * L / n)
    expected = {tuple(np.round(np.r_[pts[a], pts[b]], 9)) for a, b in zip(i[want], j[want])}
    curves.segment_distance = spy
    try:
        curves.trajectory_crossings(ConeSpec(path, circle(1.0)), 1e-3)
    finally:
        curves.segment_distance = plain
    assert seen.get("pairs", set()) == expected
    assert (len(expected) > 0) == (shape == "figure of eight")  # the crossing's pairs


def test_aabb_pairs_matches_brute_force():
    rng = np.random.default_rng(7)
    lo = rng.uniform(0, 100, (400, 3))
    hi = lo + rng.uniform(0, 8, (400, 3))
    a, b = aabb_pairs(lo, hi)
    got = set(zip(a.tolist(), b.tolist()))
    i, j = np.triu_indices(400, 1)
    overlap = np.all((lo[i] <= hi[j]) & (lo[j] <= hi[i]), axis=1)
    assert got == set(zip(i[overlap].tolist(), j[overlap].tolist()))


@pytest.mark.parametrize("layout", ["few", "along a line", "in a cube"])
def test_each_broad_phase_matches_brute_force(layout):
    """All pairs compared (few boxes), sort and sweep (boxes along a line: few overlap along
    it) and the grid (boxes filling a cube: every axis overlaps in many pairs) find the same
    pairs as comparing every pair, each once."""
    from GenCone.core.validity import broadphase

    rng = np.random.default_rng(len(layout))
    n = {"few": 200, "along a line": 3000, "in a cube": 3000}[layout]
    if layout == "in a cube":
        lo = rng.uniform(0, 100, (n, 3))
        hi = lo + rng.uniform(0, 12, (n, 3))
    else:
        lo = np.c_[np.linspace(0, 10 * n, n), rng.uniform(0, 5, (n, 2))]
        hi = lo + rng.uniform(0, 25, (n, 3))
    swept = broadphase._sweep_axis(lo, hi)
    assert (n * (n - 1) // 2 <= broadphase._ALL_PAIRS) == (layout == "few")
    if layout != "few":
        assert (swept is not None) == (layout == "along a line")
    a, b = aabb_pairs(lo, hi)
    pairs = list(zip(a.tolist(), b.tolist()))
    i, j = np.triu_indices(n, 1)
    overlap = np.all((lo[i] <= hi[j]) & (lo[j] <= hi[i]), axis=1)
    assert len(pairs) == len(set(pairs)) and set(pairs) == set(zip(i[overlap].tolist(), j[overlap].tolist()))
    assert np.all(a * n + b == np.sort(a * n + b))


@pytest.mark.parametrize("d", [2, 3])
def test_aabb_pairs_with_a_crowd_of_tiny_boxes_matches_brute_force(d):
    """Tiny boxes crowded in one place (a cone closing to a point) get their own grid."""
    rng = np.random.default_rng(d)
    n = 700
    lo = rng.uniform(0, 50, (n, d))
    lo[:250] = rng.uniform(20, 21, (250, d))
    size = np.where(np.arange(n) < 300, rng.uniform(0, 0.05, n), rng.uniform(1, 8, n))
    hi = lo + size[:, None] * rng.uniform(0.5, 1, (n, d))
    a, b = aabb_pairs(lo, hi)
    i, j = np.triu_indices(n, 1)
    overlap = np.all((lo[i] <= hi[j]) & (lo[j] <= hi[i]), axis=1)
    assert len(a) == len(set(zip(a.tolist(), b.tolist())))
    assert set(zip(a.tolist(), b.tolist())) == set(zip(i[overlap].tolist(), j[overlap].tolist()))


@pytest.mark.parametrize("d", [2, 3])
def test_aabb_pair_runs_give_every_pair_once_in_small_runs(monkeypatch, d):
    """Pairs come in runs of a bounded number of candidates (a cone folding through itself has
    a hundred million): each pair in exactly one run, none missing, and aabb_pairs (built from
    the runs) gives the same arrays in the same order whatever the run size."""
    import GenCone.core.validity as validity
    from GenCone.core.validity import broadphase

    rng = np.random.default_rng(10 + d)
    n = 700
    lo = rng.uniform(0, 50, (n, d))
    lo[:250] = rng.uniform(20, 21, (250, d))  # a crowd of tiny boxes: their own grid and the cross pairs
    size = np.where(np.arange(n) < 300, rng.uniform(0, 0.05, n), rng.uniform(1, 8, n))
    hi = lo + size[:, None] * rng.uniform(0.5, 1, (n, d))
    whole = aabb_pairs(lo, hi)
    monkeypatch.setattr(broadphase, "_PAIR_RUN", 37)
    runs = list(validity.aabb_pair_runs(lo, hi))
    assert len(runs) > 10
    pairs = [(a, b) for ra, rb in runs for a, b in zip(ra.tolist(), rb.tolist())]
    i, j = np.triu_indices(n, 1)
    overlap = np.all((lo[i] <= hi[j]) & (lo[j] <= hi[i]), axis=1)
    assert len(pairs) == len(set(pairs))
    assert set(pairs) == set(zip(i[overlap].tolist(), j[overlap].tolist()))
    small = aabb_pairs(lo, hi)
    assert np.array_equal(small[0], whole[0]) and np.array_equal(small[1], whole[1])


PLEATED = """
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, (%d, resource.getrlimit(resource.RLIMIT_AS)[1]))
sys.path.insert(0, %r)
import numpy as np
from GenCone.core.cone import SurfacePatch
from GenCone.core.validity import TOLERANCES, crossings_text, surface_crossings
# an annulus wound 30 times over itself, its turns sloping up and down in turn: they cross
# along one circle, and every triangle's box overlaps those of all the other turns
u = np.linspace(0, 60 * np.pi, 30 * 64 + 1)
U, V = np.meshgrid(u, np.linspace(0, 1, 9), indexing="ij")
poles = np.stack([(1 + V) * np.cos(0.987 * U), (1 + V) * np.sin(0.987 * U), 0.2 * (V - 0.53) * np.cos(U / 2)], axis=-1)
nu, nv = poles.shape[:2]
patch = SurfacePatch(1, np.r_[0.0, np.arange(nu), nu - 1.0], False, 1, np.r_[0.0, np.arange(nv), nv - 1.0], False,
                     poles, (0.0, nu - 1.0), 0)
count = surface_crossings([patch])
assert count >= TOLERANCES.crossings_enough, count
print(crossings_text(count))
"""


def test_the_grid_of_a_sheet_folded_many_times_stays_within_memory():
    """Fuzz case 5323 (a section reaching the centre of curvature of a tight bend, its grid
    crowded with 135 million overlapping triangle pairs) took 9 GB in the grid of the built
    faces, which the guard runs when a rule is downgraded to a warning: the fuzz's 8 GB cap
    stopped it with a MemoryError. The pairs now come in bounded runs and counting stops once
    the crossings are many. Here the same in core terms, in 2.5 GB (it took 9.7 GB before)."""
    import os
    import subprocess
    import sys

    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    run = subprocess.run([sys.executable, "-c", PLEATED % (int(2.5 * 2 ** 30), root)], capture_output=True,
                         text=True, timeout=300, env=env)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.startswith("at least ") and run.stdout.strip().endswith("crossing facets")


def helix_turn_distance(radius, pitch):
    """Closest distance between consecutive turns of the helix (R cos t, R sin t, c t): the
    least |P(t) - P(t + 2 pi + d)| over d, found on a grid and refined."""
    c = pitch / (2 * math.pi)
    d = np.linspace(-0.5, 0.5, 20001)
    for _ in range(3):
        f = 4 * radius ** 2 * np.sin(d / 2) ** 2 + c ** 2 * (2 * math.pi + d) ** 2
        best = d[np.argmin(f)]
        d = np.linspace(best - 2 * (d[1] - d[0]), best + 2 * (d[1] - d[0]), 2001)
    return math.sqrt(f.min())


@pytest.mark.parametrize("gap, touching", [(-0.004, True), (0.03, False), (0.3, False)])
def test_helix_turns_that_just_touch(gap, touching):
    """A tube of radius r along a helix (radius 10 mm, pitch 6 mm), whose turns are D = 5.96 mm
    apart (spine to spine), so the tubes are D - 2r apart: all along the turns, so some rows
    meet there with vertices (the coarse check alone finds a 4 um overlap; the fuzz case 7901
    below is the local contact it misses). 0.03 mm apart (1 % of the section), they pass
    the near look."""
    distance = helix_turn_distance(10.0, 6.0)
    r = 0.5 * (distance - gap)
    found = check_spec(ConeSpec(helix(10.0, 6.0, 2.5), circle(r)))
    assert ("band-overlap" in rules(found)) == touching
    assert rules(found) == (["band-overlap"] if touching else [])


@pytest.mark.parametrize("grow, touching", [(0.003, True), (-0.02, False)])
def test_helix_turns_touching_at_one_place(grow, touching):
    """Fuzz case 7901 in core terms: a helix (radius 16.3 mm, pitch 15.9 mm, 2.97 turns), an
    off-axis circle (radius 5.68 mm, centre 4.73 mm from the spine), rotation-minimising
    frames, in which the circle turns about the spine from one turn to the next. Consecutive
    turns then touch at one place only, by a few um: no section or band of the coarse check
    crosses another there (its 24-point sections are 0.05 mm inside the circle), so the band
    pairs that come within their slack get the fine look, which finds them touching. Grown by
    3 um they cross (the grid oracle on the built faces agrees); shrunk by 20 um they are
    0.03 mm apart and pass."""
    from GenCone.core.cone import build_cone

    k = 0.7947481858566872  # the case's constant profile
    section = one_curve_circle(7.1414592002597255 * k + grow, (-0.35255960440169204 * k, 5.941052371050703 * k))
    spec = ConeSpec(helix(16.3314170404329, 15.916025653875955, 2.9685397022170914), section,
                    frame_mode="RotationMinimizing")
    found = check_spec(spec)
    assert rules(found) == (["band-overlap"] if touching else [])
    if touching:
        f = found[0]
        assert "touches the surface" in f.message and 0.3 < f.p < 0.5
    assert (surface_crossings(build_cone(spec).patches) > 0) == touching


def test_triangle_distances():
    """Against closed forms: parallel triangles 2 apart (vertex over face), skew edges 1 apart,
    a vertex beside an edge, and a vertex on the face (0)."""
    base = np.array([[0, 0, 0], [4, 0, 0], [0, 4, 0]], float)
    cases = [
        (np.array([[1, 1, 2], [5, 1, 9], [1, 5, 9]], float), 2.0),  # vertex (1, 1, 2) over the face
        (np.array([[2, -1, -1], [2, -1, 1], [2, -3, 0]], float), 1.0),  # skew edges: (2, -1, 0) to (2, 0, 0)
        (np.array([[6, -2, 0], [9, -2, 0], [9, -5, 0]], float), math.hypot(2, 2)),  # vertex to vertex (4, 0)
        (np.array([[1, 1, 0], [1, 1, 3], [2, 1, 3]], float), 0.0),  # a vertex on the face
    ]
    got = triangle_distances(np.array([base] * len(cases)), np.array([c for c, _ in cases]))
    assert got == pytest.approx([d for _, d in cases], abs=1e-12)
    # symmetric; against a regular grid of n cuts per side on each triangle (any point of a
    # triangle is within its longest edge / n of a grid point): d <= sampled <= d + slack
    rng = np.random.default_rng(5)
    ta, tb = rng.normal(size=(60, 3, 3)), rng.normal(size=(60, 3, 3)) + [2.5, 0, 0]
    d = triangle_distances(ta, tb)
    assert np.allclose(d, triangle_distances(tb, ta))
    # only those below a bound wanted: exact below it, a lower bound at or above it elsewhere
    below = np.median(d)
    bounded = triangle_distances(ta, tb, below=below)
    assert np.allclose(bounded[d < below], d[d < below])
    assert np.all(bounded[d >= below] >= below - 1e-12) and np.all(bounded <= d + 1e-12)
    assert np.any(bounded[d >= below] < d[d >= below] - 1e-9)  # some were only bounded
    n = 30
    i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
    keep = i + j <= n
    w = np.stack([i[keep], j[keep], n - i[keep] - j[keep]], axis=1) / n
    pa, pb = np.einsum("wk,tkd->twd", w, ta), np.einsum("wk,tkd->twd", w, tb)
    sampled = np.linalg.norm(pa[:, :, None] - pb[:, None, :], axis=3).min(axis=(1, 2))
    edge = lambda t: np.linalg.norm(t - np.roll(t, 1, axis=1), axis=2).max(axis=1)
    apart = ~triangles_cross(ta, tb, 0.0)
    assert apart.sum() > 40
    assert np.all(d[apart] <= sampled[apart] + 1e-12)
    assert np.all(sampled[apart] <= d[apart] + (edge(ta) + edge(tb))[apart] / n + 1e-12)


def test_cross_pairs_in_runs(monkeypatch):
    """Boxes crowding into a few cells (a cone closing to a point) give many candidates: they
    are taken in runs, with the same pairs as at once."""
    from GenCone.core.validity import broadphase

    rng = np.random.default_rng(3)
    slo = rng.normal(size=(300, 3)) * 0.1
    llo = rng.normal(size=(400, 3)) * 0.1
    shi, lhi = slo + 0.05, llo + 0.05
    whole = broadphase._cross_pairs(slo, shi, llo, lhi)
    monkeypatch.setattr(broadphase, "_PAIR_RUN", 50)
    runs = broadphase._cross_pairs(slo, shi, llo, lhi)
    i, j = np.nonzero(np.all((slo[:, None] <= lhi[None]) & (llo[None] <= shi[:, None]), axis=2))
    assert len(i) > 1000
    expected = set(zip(i.tolist(), j.tolist()))
    assert set(zip(*(x.tolist() for x in whole))) == expected == set(zip(*(x.tolist() for x in runs)))


@pytest.mark.parametrize("radius, crosses", [(6.0, False), (16.0, True)])
def test_a_section_beside_a_helix_running_into_the_next_turn(radius, crosses):
    """Fuzz case 2525, in plain arrays: a circle beside a helix (radius 4.5 mm, pitch 17 mm),
    its centre 1.2 radii off the trajectory, on the outside of the bend (no local fold). Of
    radius 6 it clears the next turn; of radius 16 it runs into it, one turn (33 mm) later,
    closer along the cone than two radii: the band check finds it."""
    from GenCone.core.validity import check_points

    t = np.linspace(0.0, 2.5 * 2 * math.pi, 300)
    helix = np.c_[4.5 * np.cos(t), 4.5 * np.sin(t), 17.0 / (2 * math.pi) * t]
    a = np.linspace(0.0, 2 * math.pi, 48, endpoint=False)
    section = np.c_[-1.2 * radius + radius * np.cos(a), radius * np.sin(a)]
    found = check_points(helix, section, smooth_section=True)
    assert ("band-overlap" in rules(found)) == crosses
    assert "local-overlap" not in rules(found)


def test_segment_primitives():
    cross, t = segments_cross_2d(np.array([[0, 0.0]]), np.array([[2, 2.0]]), np.array([[0, 2.0]]),
                                 np.array([[2, 0.0]]), 1e-9)
    assert cross[0] and t[0] == pytest.approx(0.5)
    d, s, u = segment_distance(np.array([[0, 0, 0.0]]), np.array([[1, 0, 0.0]]), np.array([[0.5, -1, 2.0]]),
                               np.array([[0.5, 1, 2.0]]))
    assert d[0] == pytest.approx(2.0) and s[0] == pytest.approx(0.5) and u[0] == pytest.approx(0.5)


# --------------------------------------------------------------------------- plain arrays


@pytest.mark.parametrize("r, folds", [(4.5, False), (5.5, True)])
def test_check_points_finds_the_fold_of_plain_arrays(r, folds):
    """Points of an arc of radius 5 and of a circle of radius r: folds exactly when r > 5."""
    from GenCone.core.validity import check_points

    t = np.linspace(0.0, 2.0, 40)
    trajectory = np.c_[5 * np.cos(t), 5 * np.sin(t), 0 * t]
    a = np.linspace(0.0, 2 * math.pi, 32, endpoint=False)
    section = np.c_[r * np.cos(a), r * np.sin(a)]
    found = check_points(trajectory, section, smooth_section=True)
    assert rules(found) == (["local-overlap"] if folds else [])
    if folds:
        assert all(0.0 <= f.p <= 1.0 and f.s is not None for f in found)


def test_check_points_polyline_corner_and_input_findings():
    from GenCone.core.validity import check_points

    square = [(-1, -1), (1, -1), (1, 1), (-1, 1), (-1, -1)]  # closing point repeated: dropped
    corner = [(0, 0, 0), (0, 0, 20), (20, 0, 20)]
    assert check_points(corner, square, smooth_trajectory=False) == []
    tight = [(0, 0, 0), (0, 0, 1.5), (1.5, 0, 1.5)]  # edges shorter than the section is wide
    assert "local-overlap" in rules(check_points(tight, np.array(square) * 2, smooth_trajectory=False))
    for kwargs, words in [(dict(profile=[(0, 1), (1.5, 1)]), "x must be within 0..1"),
                          (dict(twist=[[0, 0, 0]]), "twist must be a number"),
                          (dict(colour="red"), "unexpected keyword"),
                          (dict(trajectory=[(0, 0, 0), (0, 0, 0)]), "repeats the one before"),
                          (dict(section=[(0, 0), (1, float("nan")), (0, 1)]), "finite"),
                          (dict(frame="Sideways"), "unknown FrameMode")]:
        args = dict(trajectory=corner, section=square)
        args.update(kwargs)
        found = check_points(**args)
        assert [f.rule for f in found] == ["input"] and words in found[0].message, (kwargs, found)


# --------------------------------------------------------------------------- profile turning back

TURNING = [(0.0, 1.0), (0.6, 0.8), (0.45, 0.6), (1.0, 0.4)]  # x goes back from 0.6 to 0.45


@pytest.mark.parametrize("centre, crosses", [(0.0, False), (3.0, True)])
def test_a_profile_turning_back_with_a_section_beside_the_trajectory(centre, crosses):
    """The profile turns back, so the section passes the same place twice at two scales. A
    circle around the trajectory point shrinks inside itself (valid, like a vase); a circle
    beside it (centre 3, radius 2) crosses its first pass: the check says where, and the built
    surface really crosses itself (and does not when centred)."""
    from GenCone.core.cone import build_cone

    spec = ConeSpec(axis(), offset_circle(2.0, centre), PointsProfile(TURNING))
    found = check_spec(spec)
    turned = [f for f in found if "twice" in f.message]
    assert bool(found) == bool(turned) == crosses
    geometry = build_cone(spec)
    assert (surface_crossings(geometry.patches) > 0) == crosses
    if crosses:
        f = turned[0]
        assert f.rule == "global-overlap"
        assert "passes x=" in f.message and "twice" in f.message and "centre the section" in f.message
        x0, x1 = PointsProfile(TURNING).evaluate(np.array([f.p]))[0][0], f.x
        assert x0 == pytest.approx(x1, abs=1e-9)  # the reported p is at the reported place


def test_a_rim_sharper_than_the_angular_tolerance_can_follow_is_reported():
    """TURNING's x turns back at p ~ 0.36 with x'' ~ -11 while the radius shrinks at 1.2 mm a
    unit of p: the exact cone's meridian bends there with a radius of ~1.3 um (curvature
    |X' R'' - R' X''| / |(X', R')|^3 = 1.2 * 1120 / 1.2^3 ~ 780 / mm). A point of the surface
    off by e along it sees an exact normal 780 e rad away: the sampling holds the normals at
    the same parameters within AngularTolerance, and AngleErrorBound reports the rim's share
    honestly (above AngularTolerance), rather than a bound that does not hold; a much tighter
    Tolerance brings it down (e falls, the rim stays: 1.8e-4 -> 5.8e-5 rad at 1e-3 -> 1e-6 mm;
    between them the bound moves with where the samples fall about the rim, 1.8-2.1e-4)."""
    from dataclasses import replace

    from GenCone.core.cone import build_cone

    spec = ConeSpec(axis(), offset_circle(2.0, 0.0), PointsProfile(TURNING))
    geometry = build_cone(spec)
    assert geometry.angle_error_bound > spec.angular_tolerance
    tighter = build_cone(replace(spec, tolerance=1e-6))
    assert tighter.angle_error_bound < 0.5 * geometry.angle_error_bound


# --------------------------------------------------------------------------- end faces


def square_face(side=10.0):
    poly = np.array([[0, 0, 0], [side, 0, 0], [side, side, 0], [0, side, 0]], float)
    c = poly.mean(axis=0)
    return (c, np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]), poly)


def tube_band(centre, axis_dir, radius, length, k=16):
    """Two rows of k points: circles of ``radius`` about a straight axis, ``length`` apart."""
    axis_dir = np.asarray(axis_dir, float) / np.linalg.norm(axis_dir)
    e1 = np.cross(axis_dir, [0.0, 0.0, 1.0] if abs(axis_dir[2]) < 0.9 else [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis_dir, e1)
    a = np.linspace(0, 2 * np.pi, k, endpoint=False)
    ring = radius * (np.cos(a)[:, None] * e1 + np.sin(a)[:, None] * e2)
    c = np.asarray(centre, float)
    return (c - 0.5 * length * axis_dir + ring)[None], (c + 0.5 * length * axis_dir + ring)[None]


@pytest.mark.parametrize("centre, radius, hit, near", [
    ((5.0, 5.0, 0.0), 1.0, True, True),      # through the middle of the face
    ((5.0, 5.0, 1.02), 1.0, False, True),    # 0.02 above it: within the 0.05 margin
    ((5.0, 5.0, 1.2), 1.0, False, False),    # 0.2 above it
    ((10.5, 5.0, 0.0), 0.4, False, False),   # through the plane beside the face
    ((10.44, 5.0, 0.0), 0.4, False, True),   # beside it, within the margin of its side
    ((9.9, 5.0, 0.0), 0.4, True, True),      # across its side
    ((10.04, 5.0, 0.0), 0.03, False, True),  # thinner than the margin, through the plane just beside it
])
def test_face_crossings_of_a_band_and_a_square_face(centre, radius, hit, near):
    """A band of a tube running along x (parallel to the face z = 0, 0 <= x, y <= 10)."""
    from GenCone.core.validity.ends import _face_crossings

    first, second = tube_band(centre, (0.0, 1.0, 0.0), radius, 2.0)
    h, n = _face_crossings(square_face(), first, second, 1e-9, 0.05)
    assert (bool(h[0]), bool(n[0])) == (hit, near)


# --------------------------------------------------------------------------- the tuned constants, pinned
# Each constant of CheckTolerances has a case whose answer is known in closed form and sits just
# inside its threshold (within 5 %), one on each side: the default gives the right answer, and
# the constant moved by 10 % either way (dataclasses.replace) gives the other one.


def row_count(spec, **changed):
    """Rows the check places (all faces' rows), with the tolerances ``changed``."""
    from dataclasses import replace

    from GenCone.core.cone import prepare, validate
    from GenCone.core.validity.rows import place_rows

    tolerances = replace(TOLERANCES, **changed)
    return sum(len(p) for p in place_rows(spec, prepare(spec), validate(spec), tolerances).row_p)


@pytest.mark.parametrize("radius, rows", [(154.6, 130), (171.0, 258)])
def test_row_chord_pinned(radius, rows):
    """Rows along an arc of radius R over 2 rad (two faces of 16 steps of 1/16 rad), circle of
    radius 1: a midpoint row is off its neighbours' average by the sagitta (R + 1)(1 - cos(d/2))
    of its outer point. At d = 1/32 rad that is 0.95 of row_chord (R = 154.6: the halves are
    not refined again, 130 rows) or 1.05 of it (R = 171: refined once more, 258 rows)."""
    spec = ConeSpec(Path(arc(radius, 2.0)), circle(1.0))
    sagitta = (radius + 1.0) * (1.0 - math.cos(1.0 / 64.0))
    assert sagitta == pytest.approx((0.95 if rows == 130 else 1.05) * 0.02, rel=2e-3)  # of the size, 1
    assert row_count(spec) == rows
    moved = TOLERANCES.row_chord * (0.9 if rows == 130 else 1.1)
    assert row_count(spec, row_chord=moved) == (258 if rows == 130 else 130)


@pytest.mark.parametrize("angle, rows", [(6.08, 68), (7.35, 145)])
def test_row_turn_pinned(angle, rows):
    """Rows along an arc of radius 2 (circle of radius 1, sagittae below row_chord): the section
    plane turns by the arc's angle step, 6.08 / 32 = 0.19 rad (0.95 of row_turn: the first
    midpoints are enough, 4 faces x 17 rows) or 7.35 / 35 = 0.21 rad (1.05: refined once more,
    5 faces x 29 rows)."""
    spec = ConeSpec(Path(arc(2.0, angle)), circle(1.0))
    step = angle / (32 if rows == 68 else 35)
    assert step == pytest.approx((0.95 if rows == 68 else 1.05) * 0.2, rel=1e-3)
    assert row_count(spec) == rows
    moved = TOLERANCES.row_turn * (0.9 if rows == 68 else 1.1)
    assert row_count(spec, row_turn=moved) == (132 if rows == 68 else 75)


@pytest.mark.parametrize("faces, rows", [(10, 1290), (12, 780)])
def test_max_rows_pinned(faces, rows):
    """Rows along quarter arcs of radius 300 (faces of 4 steps, circle of radius 1): each round
    halves every step until the sagitta of the outer point is within row_chord (five rounds,
    129 rows a face) unless a round starts with max_rows or more. Ten faces start their fifth
    round with 650 rows (0.90 of max_rows) and end with 1290; twelve stop at 780 (1.08 of it)."""
    spec = ConeSpec(Path(arc(300.0, faces * math.pi / 2)), circle(1.0))
    assert row_count(spec) == rows
    moved = int(round(TOLERANCES.max_rows * (0.9 if faces == 10 else 1.1)))
    assert row_count(spec, max_rows=moved) == (650 if faces == 10 else 1548)


def crossing_planes(n):
    """A horizontal square of 10 mm in n x n spans and a tilted plane across it in n x 1 spans
    (degree 1): they cross along a segment, so every grid finds crossing facets."""
    from GenCone.core.cone import SurfacePatch

    def plane(origin, du, dv, nu, nv):
        u, v = np.linspace(0, 1, nu + 1), np.linspace(0, 1, nv + 1)
        poles = np.asarray(origin) + u[:, None, None] * np.asarray(du) + v[None, :, None] * np.asarray(dv)
        return SurfacePatch(1, np.r_[0.0, u, 1.0], False, 1, np.r_[0.0, v, 1.0], False, poles, (0.0, 1.0), 0)

    return [plane([0.0, 0.0, 0.0], [10.0, 0, 0], [0, 10.0, 0], n, n),
            plane([5.03, 0.0, -1.0], [0.0, 10.0, 0.37], [0.3, 0.0, 2.0], n, 1)]


@pytest.mark.parametrize("spans, coarse, counted", [(15, 186, 372), (17, 210, 210)])
def test_crossings_enough_pinned(spans, coarse, counted):
    """The built-surface grid on two crossing planes: 186 crossing facet pairs on the first grid
    for 15 spans (0.93 of crossings_enough: so few may be the chords of flat triangles, they
    are counted again on a grid twice as fine: 372) and 210 for 17 spans (1.05: a fold,
    counted no further)."""
    from dataclasses import replace

    patches = crossing_planes(spans)
    assert surface_crossings(patches) == counted
    moved = replace(TOLERANCES, crossings_enough=int(round(TOLERANCES.crossings_enough * (0.9 if spans == 15 else 1.1))))
    assert surface_crossings(patches, tolerances=moved) == (coarse if spans == 15 else 2 * coarse)
    if spans == 17:
        assert crossings_text(counted) == "at least 210 crossing facets"


def turns_touch(gap, section=circle, **changed):
    """Whether the check finds consecutive turns of a helix (radius 10 mm, pitch 6 mm, 1.5
    turns) touching, for a tube whose turns are ``gap`` mm apart (spine to spine distance less
    the diameter, exactly), with the tolerances ``changed``. (A shell: the end faces' look,
    which takes most of the time here, does not change what the bands' look finds.)"""
    from dataclasses import replace

    r = 0.5 * (helix_turn_distance(10.0, 6.0) - gap)
    found = check_spec(ConeSpec(helix(10.0, 6.0, 1.5), section(r), solid=False),
                       tolerances=replace(TOLERANCES, **changed))
    assert rules(found) in ([], ["band-overlap"])
    return bool(found)


def test_touch_gives_the_right_answer_where_it_is_known():
    """Turns 0.95 of the touching distance (touch times the size, the tube's radius) apart touch;
    1.3 of it apart they do not. Between 1 and 1.18 the check still finds them touching: its
    finer look keeps its triangles' slack (see the pins)."""
    size = 0.5 * helix_turn_distance(10.0, 6.0)
    assert turns_touch(0.95 * 1e-3 * size)
    assert not turns_touch(1.3 * 1e-3 * size)


# gap (mm) just inside the check's threshold (0.0035096 mm for these turns, measured by bisection),
# the constant moved by 10 % and whether they touch then; the thresholds with the constant moved:
# touch x0.9 0.0032113, x1.1 0.0038079; fine 9 0.003395, 7 0.0036768 (the nearest integers);
# slack_safety x0.9 0.003455, x1.1 0.0035642
TOUCH_PINS = [("touch", 0.00336, 0.9, False), ("touch", 0.00366, 1.1, True),
              ("fine", 0.00345, 9 / 8, False), ("fine", 0.00359, 7 / 8, True),
              ("slack_safety", 0.00348, 0.9, False), ("slack_safety", 0.00354, 1.1, True)]


@pytest.mark.parametrize("name, gap, factor, moved", TOUCH_PINS)
def test_touching_constants_pinned(name, gap, factor, moved):
    """The touching look on the helix's turns: a gap just inside the threshold the defaults
    give (touching below 0.0035096 mm); moving touch, fine (to 9 or 7) or slack_safety by about
    10 % moves the threshold past it (the finer look's remaining slack is slack_safety times
    the measured deviations over fine squared)."""
    assert turns_touch(gap) == (not moved)
    value = getattr(TOLERANCES, name) * factor
    assert turns_touch(gap, **{name: int(round(value)) if name == "fine" else value}) == moved


def notched_circle(r):
    """circle(r) with a side too short to be sampled: the sections' sides then do not line up
    with the check's polygon, so the band slack falls back to band_slack of the size."""
    curves = circle(r).curves
    end = curves[0].ends()[1]
    return Section.from_curves([curves[0], nurbs_line(end, end + 1e-14)] + curves[1:])


@pytest.mark.parametrize("gap, factor, moved", [(0.00562, 0.9, False), (0.0059, 1.1, True)])
def test_band_slack_pinned(gap, factor, moved):
    """With the fallback slack (band_slack of the size for every band) the turns of the helix
    touch below 0.0057588 mm (0.0054796 with band_slack x0.9, 0.0060384 with x1.1)."""
    assert turns_touch(gap, notched_circle) == (not moved)
    assert turns_touch(gap, notched_circle, band_slack=TOLERANCES.band_slack * factor) == moved


@pytest.mark.parametrize("angle, overlaps", [(2.28, False), (2.52, True)])
def test_apart_radii_pinned(angle, overlaps):
    """A circle of radius 6 along an arc of radius 5 folds all along: every section crosses the
    arc's axis, so every two sections overlap. The local rule reports the fold; the sections
    farther apart along the cone than apart_radii section radii (the global look's) are
    reported as overlapping too: over 2.28 rad the ends are 11.4 mm apart along the arc (0.95
    of two radii, only the fold), over 2.52 rad 12.6 mm (1.05: the ends overlap as well)."""
    from dataclasses import replace

    spec = ConeSpec(Path(arc(5.0, angle)), circle(6.0))
    assert rules(check_spec(spec)) == (["global-overlap", "local-overlap"] if overlaps else ["local-overlap"])
    moved = replace(TOLERANCES, apart_radii=TOLERANCES.apart_radii * (1.1 if overlaps else 0.9))
    assert rules(check_spec(spec, tolerances=moved)) == (["local-overlap"] if overlaps else
                                                        ["global-overlap", "local-overlap"])


@pytest.mark.parametrize("ratio, refused", [(0.9995, True), (0.998, False)])
def test_turned_chord_pinned(ratio, refused):
    """A tube of radius r along an arc of radius R = 30 mm: its inner wall, R - r from the axis,
    comes within the touching distance of itself across the bend, and band pairs closer along
    the cone than two radii are compared where the arc has turned between them (chord under
    turned_chord of the way: turned by more than 1.58 rad). The check refuses from
    r/R = 0.99894 on (inner-wall parts 1.58 rad apart 1.42 (R - r) apart); with turned_chord
    x0.9 (2.2 rad: no pair left within two radii) only the fold refuses, from 0.99997; with
    x1.1 (0.49 rad) from 0.99679."""
    from dataclasses import replace

    spec = ConeSpec(Path(arc(30.0, 2.0)), one_curve_circle(ratio * 30.0), solid=False)
    assert bool(check_spec(spec)) == refused
    moved = replace(TOLERANCES, turned_chord=TOLERANCES.turned_chord * (0.9 if refused else 1.1))
    assert bool(check_spec(spec, tolerances=moved)) == (not refused)


def test_a_crossing_only_the_turned_bands_find():
    """A circle of radius 48 beside a helix (radius 4.5 mm, pitch 52 mm), its centre 1.2 radii
    off the trajectory: it runs into the next turn (the built surface crosses itself: 300
    crossing facets on the grid of the built faces) closer along the cone than two radii, where
    the chord is 0.88 of the way: found by the turned bands (turned_chord 0.9), and missed
    with turned_chord x0.9."""
    from dataclasses import replace

    from GenCone.core.bspline import interpolate_uniform

    t = np.linspace(0.0, 2.5 * 2 * math.pi, 300)
    pts = np.c_[4.5 * np.cos(t), 4.5 * np.sin(t), 52.0 / (2 * math.pi) * t]
    knots, poles = spline_interpolation(np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))], pts, 3)
    a = np.linspace(0.0, 2 * math.pi, 48, endpoint=False)
    section = Section.from_curves([interpolate_uniform(np.c_[-57.6 + 48 * np.cos(a), 48 * np.sin(a), 0 * a], closed=True)])
    spec = ConeSpec(Path([Nurbs(3, knots, poles)]), section)
    assert rules(check_spec(spec)) == ["band-overlap"]
    assert check_spec(spec, tolerances=replace(TOLERANCES, turned_chord=0.9 * TOLERANCES.turned_chord)) == []
