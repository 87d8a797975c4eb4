"""Round tubes in a Frenet frame are one C1 surface (GenCone.core.cone: round_section,
Prepared.frames, _kink_candidates, JointSlopes, _join_c1; GenCone.core.bspline: end slopes).

At every knot of a cubic B-spline the torsion jumps, so the Frenet frame turns about the
tangent at a different rate on each side and the pole tracks of a section are only C0 there:
the surface needs an edge. A circle centred on the trajectory looks the same however it is
turned, so GenCone sweeps it in the rotation-minimizing frame, which does not turn; its tracks
are then C1 (kinks: their second derivative jumps), and where the kinks are sharp the faces are
sampled apart with a common end derivative and joined C1. Tested against definitions: the
derivative an interpolant takes at its ends, the joined curve against its two pieces, the
tracks' one-sided derivatives, and the tube's points against the circle of radius r about the
tangent at their own arc length.
"""

import math

import numpy as np
import pytest

from GenCone.core.bspline import Nurbs, evaluate_poles, spline_interpolation, spline_interpolations
from GenCone.core.cone import (ConeSampler, ConeSpec, Section, _break_kinds, _join_c1, _kink_candidates,
                               build_cone, prepare, prepare_section, round_section)
from GenCone.core.laws import CurveProfile, LinearTwist, OrientationLaw, PointsProfile
from GenCone.core.path import Path, nurbs_line
from test_cone_core import W, square
from test_cone_core import circle_9 as circle


def cubic_spine(n=8):
    """The cubic through n points of a widening helix, knots at the points: C2, with a jump of
    the torsion at each of its n - 2 interior knots."""
    t = np.linspace(0.0, 1.25 * 2 * np.pi, n)
    rad = 20.0 + 5.0 * np.sin(0.8 * t)
    pts = np.c_[rad * np.cos(t), rad * np.sin(t), 4.0 * t]
    knots, poles = spline_interpolation(np.linspace(0.0, 1.0, n), pts, 3)
    return Path([Nurbs(3, knots, poles)])


def tube(section_curves, tol=1e-5, **kwargs):
    return ConeSpec(cubic_spine(), Section.from_curves(section_curves), tolerance=tol, **kwargs)


def one_sided(sampler, p, h=1e-6):
    """Left and right derivatives of every pole track at p (second-order one-sided)."""
    g = sampler.tracks(np.array([p - 2 * h, p - h, p, p + h, p + 2 * h]))
    left = (3 * g[2] - 4 * g[1] + g[0]) / (2 * h)
    right = (-3 * g[2] + 4 * g[3] - g[4]) / (2 * h)
    return left, right


def test_interpolants_take_the_end_slopes_they_are_given():
    x = np.linspace(0.0, 1.0, 9)
    y = np.c_[np.sin(3 * x), np.cos(2 * x)]
    slopes = (np.array([5.0, -1.0]), np.array([0.5, 2.0]))
    for knots, poles in [spline_interpolation(x, y, 5, slopes=slopes),
                         spline_interpolations([x, x[:6]], [y, y[:6]], 5, [slopes, None])[0]]:
        d = evaluate_poles(knots, 5, poles, np.array([0.0, 1.0]), 1)
        np.testing.assert_allclose(d[0], y[[0, -1]], atol=1e-13)
        np.testing.assert_allclose(d[1][0], slopes[0], atol=1e-11)
        np.testing.assert_allclose(d[1][1], slopes[1], atol=1e-11)
        np.testing.assert_allclose(evaluate_poles(knots, 5, poles, x)[0], y, atol=1e-13)
    # without slopes, the ends are the polynomial's: not these
    knots, poles = spline_interpolation(x, y, 5)
    assert np.abs(evaluate_poles(knots, 5, poles, np.array([0.0]), 1)[1][0] - slopes[0]).max() > 1


def test_two_interpolants_with_a_common_end_slope_join_into_one_c1_curve():
    f = lambda x: np.c_[np.sin(3 * x), x ** 3, np.exp(x)]  # noqa: E731
    df = lambda x: np.c_[3 * np.cos(3 * x), 3 * x ** 2, np.exp(x)]  # noqa: E731
    xa, xb = np.linspace(0.0, 0.4, 7), np.linspace(0.4, 1.0, 9)
    d = df(np.array([0.4]))[0]
    ka, pa = spline_interpolation(xa, f(xa), 5, slopes=(None, d))
    kb, pb = spline_interpolation(xb, f(xb), 5, slopes=(d, None))
    segments, fits = _join_c1([(0.0, 0.4), (0.4, 1.0)], [(xa, ka, pa, 1e-9), (xb, kb, pb, 2e-9)], [1])
    assert segments == [(0.0, 1.0)]
    params, knots, poles, err = fits[0]
    np.testing.assert_array_equal(params, np.concatenate([xa, xb[1:]]))
    assert err == 2e-9
    assert len(poles) == len(pa) + len(pb) - 2 and len(knots) == len(poles) + 6
    assert np.count_nonzero(knots == 0.4) == 4  # C1: the joint knot 4 times for degree 5
    u = np.linspace(0.0, 1.0, 401)
    joined = evaluate_poles(knots, 5, poles, u, 1)
    apart = np.where((u <= 0.4)[:, None], evaluate_poles(ka, 5, pa, u)[0], evaluate_poles(kb, 5, pb, u)[0])
    np.testing.assert_allclose(joined[0], apart, atol=1e-12)
    both = evaluate_poles(knots, 5, poles, np.array([0.4 - 1e-9, 0.4 + 1e-9]), 1)[1]
    np.testing.assert_allclose(both[0], both[1], atol=1e-6)
    np.testing.assert_allclose(both[0], d, atol=1e-6)


def test_round_section_is_a_centred_circle_in_a_frenet_frame():
    assert round_section(tube([circle(2.0)])) == pytest.approx(2.0)
    assert round_section(tube([circle(2.0, (0.5, 0.0))])) is None  # off centre: its roll shows
    assert round_section(tube(square(2.0))) is None
    assert round_section(tube([circle(2.0)], frame_mode="RotationMinimizing")) is None
    assert round_section(tube([circle(2.0)], profile2=PointsProfile([(0, 1), (1, 2)]))) is None


def test_orientation_keys_that_only_roll_a_centred_circle_are_dropped():
    """A turn about the tangent leaves a centred circle on itself: such keys go (the cone is
    then a round tube), in every frame mode; keys that tilt it, or a section that shows its roll
    (off centre, a square, a second profile), keep them."""
    rolled = OrientationLaw([(0, 0, 0, 0), (0.5, 0, 0, 90), (1, 0, 0, 30)])
    assert rolled.roll_only
    assert not OrientationLaw([(0, 0, 0, 0), (0.5, 1e-3, 0, 90)]).roll_only
    assert not OrientationLaw([(0, 0, 0, 0), (0.5, 0, 1e-3, 0)]).roll_only
    spec = tube([circle(2.0)], orientation=rolled)
    assert spec.orientation is None and round_section(spec) == pytest.approx(2.0)
    assert tube([circle(2.0)], orientation=rolled, frame_mode="Fixed").orientation is None
    for kept in (tube([circle(2.0)], orientation=OrientationLaw([(0, 0, 0, 0), (1, 5, 0, 0)])),
                 tube([circle(2.0, (0.5, 0.0))], orientation=rolled),
                 tube(square(2.0), orientation=rolled),
                 tube([circle(2.0)], orientation=rolled, profile2=PointsProfile([(0, 1), (1, 2)]))):
        assert kept.orientation is not None


def test_a_round_tube_is_swept_in_the_rmf_whose_tracks_are_c1_where_frenet_is_not():
    """At the spine's knots the square's tracks (plain Frenet) turn by a visible angle; the
    circle's, swept in the rotation-minimizing frame (its roll is free), keep their direction
    to 1e-6, and those knots are the kinks the build looks at (C1 tracks, not edges)."""
    path = cubic_spine()
    knots = np.unique(path.curves[0].knots)[1:-1]
    for section, smooth in (([circle(2.0)], True), (square(2.0), False)):
        spec = tube(section)
        prepared = prepare(spec)
        assert prepared.round_tube == smooth
        assert prepared.frames.mode == ("RotationMinimizing" if smooth else "Frenet")  # the cubic breaks Frenet
        sampler = ConeSampler(spec, prepare_section(spec.section, 1e-6), prepared=prepared)
        kinks = _kink_candidates(spec, prepared.frames)
        if smooth:
            np.testing.assert_allclose(kinks, path.arc_length_of(0, knots), atol=1e-9)
        else:
            assert len(kinks) == 0  # the Frenet frame itself breaks there
        for s in path.arc_length_of(0, knots):
            left, right = one_sided(sampler, s / path.length)
            jump = np.linalg.norm(left - right, axis=-1).max() / np.linalg.norm(left, axis=-1).max()
            assert (jump < 1e-6) if smooth else (jump > 1e-4), jump


def test_a_round_tube_ignores_the_twist_that_cannot_change_it():
    """Twisted or not, the round tube's poles are the same (its frame is the RMF, not turned)."""
    plain = build_cone(tube([circle(2.0)], tol=1e-4))
    twisted = build_cone(tube([circle(2.0)], tol=1e-4, twist=LinearTwist(90.0)))
    np.testing.assert_array_equal(plain.patches[0].poles, twisted.patches[0].poles)


@pytest.mark.parametrize("tol", [1e-3, 1e-6])
def test_a_round_tube_on_a_cubic_spine_is_one_surface_at_radius_r(tol):
    """One patch, C1 at the spine's knots (knot 4 times), every point at distance r from the
    section centre in the plane normal to the tangent, at its own p (the tube of radius r)."""
    spec = tube([circle(2.0)], tol=tol)
    geometry = build_cone(spec)
    assert len(geometry.segments) == 1 and len(geometry.patches) == 1
    patch = geometry.patches[0]
    inner, counts = np.unique(patch.u_knots[6:-6], return_counts=True)
    assert counts.max() == 4 and np.count_nonzero(counts == 4) == 6
    sampler = ConeSampler(spec, prepare_section(spec.section, tol))
    u = np.unique(np.concatenate([np.linspace(0.0, 1.0, 301), inner, 0.5 * (inner[:-1] + inner[1:])]))
    v = np.linspace(patch.v_knots[5], patch.v_knots[-6], 37)
    rows = evaluate_poles(patch.u_knots, 5, patch.poles.reshape(len(patch.poles), -1), u)[0]
    rows = rows.reshape(len(u), -1, 3)
    pts = np.stack([evaluate_poles(patch.v_knots, 5, row, v)[0] for row in rows])
    origin, maps = sampler.placement(u)
    rel = pts - origin[:, None, :]
    assert np.abs(np.linalg.norm(rel, axis=-1) - 2.0).max() <= tol
    assert np.abs(np.einsum("mvi,mi->mv", rel, maps[:, :, 2])).max() <= tol
    assert geometry.error_bound <= tol


def test_a_square_tube_on_the_same_spine_keeps_an_edge_at_every_knot():
    geometry = build_cone(tube(square(2.0), tol=1e-3))
    assert len(geometry.segments) == 7


def test_breaks_of_the_profile_stay_edges_of_a_round_tube():
    """A profile with a corner at p = 0.5 cuts the tube there whatever the roll does."""
    corner = CurveProfile([nurbs_line([0.0, 1.0], [0.5, 1.5]), nurbs_line([0.5, 1.5], [1.0, 1.0])])
    spec = tube([circle(2.0)], profile=corner)
    sampler = ConeSampler(spec, prepare_section(spec.section, 1e-5))
    kinks = _kink_candidates(spec, sampler.frames)
    breaks, soft = _break_kinds(spec, spec.trajectory.length, np.union1d(sampler.frames.breaks, kinks), kinks)
    hard = [b for b, flag in zip(breaks, soft) if not flag]
    assert hard == [pytest.approx(0.5)]
    assert sum(soft) == 6
    geometry = build_cone(spec)
    assert len(geometry.segments) == 2
    assert geometry.segments[0][1] == pytest.approx(0.5)


@pytest.mark.parametrize("section", ["round", "square"])
def test_a_steady_profile_crosses_the_joints_where_the_general_search_finds_them(section):
    """Without a profile x(p) = p, so the profile crosses a joint of the trajectory at p =
    joint / L, which _break_kinds takes directly; a profile through two points (the same
    straight x(p), evaluated as a cubic) goes through the search on the grid. Both give the
    same breaks and kinds (kinks of a round tube, hard breaks of a square's Frenet frame)."""
    curves = [circle(2.0)] if section == "round" else square(2.0)
    found = []
    for profile in (None, PointsProfile([(0.0, 1.0), (1.0, 1.0)])):
        spec = tube(curves) if profile is None else tube(curves, profile=profile)
        assert spec.profile.identity_x == (profile is None)
        sampler = ConeSampler(spec, prepare_section(spec.section, 1e-5))
        kinks = _kink_candidates(spec, sampler.frames)
        found.append(_break_kinds(spec, spec.trajectory.length, np.union1d(sampler.frames.breaks, kinks), kinks))
    (direct, kinds), (searched, kinds2) = found
    assert len(direct) == 6
    np.testing.assert_allclose(direct, searched, rtol=0, atol=1e-12)
    assert kinds == kinds2 == ([True] * 6 if section == "round" else [False] * 6)


def two_arcs(ratio, radius=30.0):
    """A quarter circle of radius 30 and, tangent to it at (30, 0), a quarter circle of radius
    30 * ratio turning the same way: the curvature jumps by (1 - 1/ratio) / 30 at the joint."""
    def arc(center, r, a0):
        c = np.asarray(center, float)
        u = np.array([math.cos(a0), math.sin(a0), 0.0])
        w = np.array([-math.sin(a0), math.cos(a0), 0.0])
        return Nurbs(2, [0, 0, 0, 1, 1, 1], np.array([c + r * u, c + r * (u + w), c + r * w]), [1.0, W, 1.0])
    second = radius * ratio
    return Path([arc([0, 0, 0], radius, -math.pi / 2), arc([radius - second, 0, 0], second, 0.0)])


@pytest.mark.parametrize("ratio, faces", [(1 + 1e-7, 1), (1.2, 2)])
def test_a_joint_where_the_tracks_barely_turn_is_not_an_edge(ratio, faces):
    """At a joint of two arcs the tracks of a square are C0; where the jump of their
    derivative is far below the tolerance (radii 30 and 30.000003) the faces join C1 into one,
    where it is not (30 and 36) the joint stays an edge. Either way the interpolated pole
    tracks stay within the tolerance of the exact ones, at 2001 points."""
    tol = 1e-4
    spec = ConeSpec(two_arcs(ratio), Section.from_curves(square(2.0)), tolerance=tol)
    geometry = build_cone(spec)
    assert len(geometry.segments) == faces
    sampler = ConeSampler(spec, prepare_section(spec.section, tol / 2))
    for patch in geometry.patches[:4]:
        u = np.linspace(*patch.u_range, 2001)
        exact = sampler.tracks(u)[:, sampler.slices[patch.section_index]]
        fitted = evaluate_poles(patch.u_knots, 5, patch.poles, u)[0]
        assert np.linalg.norm(fitted - exact, axis=-1).max() <= tol


def test_the_turning_of_a_helix_is_its_angle():
    """sqrt(kappa^2 + tau^2) = 1 / sqrt(R^2 + c^2) along (R cos t, R sin t, c t): the frame
    turns by t_end over the whole helix, by t_end / 2 over its first half."""
    t = np.linspace(0.0, 4 * np.pi, 161)
    knots, poles = spline_interpolation(t, np.c_[15 * np.cos(t), 15 * np.sin(t), 2.4 * t], 5)
    path = Path([Nurbs(5, knots, poles)])
    total = path.turning(np.array([path.length / 2, path.length]))
    np.testing.assert_allclose(total, [2 * np.pi, 4 * np.pi], rtol=1e-3)
    line = Path([nurbs_line([0, 0, 0], [0, 0, 10])])
    assert line.turning(np.array([10.0]))[0] == 0.0


def test_a_round_tube_keeps_a_frenet_frame_that_does_not_break():
    """On a helix (one quintic through 161 points of it: its Frenet frame turns steadily, no
    knot breaks it) the round tube keeps the Frenet frame, cheaper than the RMF's nodes."""
    t = np.linspace(0.0, 4 * np.pi, 161)
    knots, poles = spline_interpolation(t, np.c_[15 * np.cos(t), 15 * np.sin(t), 2.4 * t], 5)
    spec = ConeSpec(Path([Nurbs(5, knots, poles)]), Section.from_curves([circle(2.0)]))
    prepared = prepare(spec)
    assert prepared.round_tube and prepared.frames.mode == "Frenet" and prepared.frames.pointwise
