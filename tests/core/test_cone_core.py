"""The generalized cone kernel without OCC (GenCone.core.cone; thesis III.1, II.3, Annexe 2).

CG(p, S) = T(s) + F(s) . Omega(O(p)) . Pi(p) . S with s = P_x(p) L (thesis (3.1)). Each
SurfacePatch is evaluated here by hand (tensor-product B-spline: first along v over
``v_knots``, then along u over ``u_knots``, both clamped or stored unwrapped) and compared with
closed forms of the exact cone: a ring (torus) is at distance r from its spine circle, a
profiled cylinder has the radius the profile says at the height the profile says, a twisted
square bar is the square turned by the twist at every height.
"""

import math

import numpy as np
import pytest

from GenCone.core.bspline import Nurbs, evaluate_poles, spline_interpolation
from GenCone.core.cone import ConeGeometry, ConeSampler, ConeSpec, Section, build_cone, net_volume, prepare_section
from GenCone.core.errors import InputError, NonPlanarSectionError, OpenSectionError, ProfileError, ValidityError
from GenCone.core.frames import rotate_about
from GenCone.core.laws import ConstantProfile, LinearTwist, PointsProfile
from GenCone.core.path import Path, nurbs_line

W = math.sqrt(0.5)
SLACK = 1.5  # error_bound is measured at sample midpoints; allow this much more between them


# --------------------------------------------------------------------------- curves by hand


def quarter_arcs(radius, center=(0.0, 0.0, 0.0), e1=(1, 0, 0), e2=(0, 1, 0), dim=3):
    """Full circle as 4 rational quadratic quarter arcs (weights 1, sqrt(1/2), 1) in plane (e1, e2)."""
    c, e1, e2 = (np.asarray(v, float) for v in (center, e1, e2))
    arcs = []
    for k in range(4):
        a = k * math.pi / 2
        u = math.cos(a) * e1 + math.sin(a) * e2
        w = -math.sin(a) * e1 + math.cos(a) * e2
        poles = np.array([c + radius * u, c + radius * (u + w), c + radius * w])[:, :dim]
        arcs.append(Nurbs(2, [0, 0, 0, 1, 1, 1], poles, [1.0, W, 1.0]))
    return arcs


def circle_9(radius, center=(0.0, 0.0)):
    """One clamped 9-pole rational quadratic circle, knots [0,0,0,1,1,2,2,3,3,4,4,4] * pi/2."""
    sq = np.array([[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0]], float)
    knots = np.array([0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4], float) * np.pi / 2
    return Nurbs(2, knots, radius * sq + np.asarray(center, float), [1, W, 1, W, 1, W, 1, W, 1])


def square(side):
    """Closed square section centred on the origin, 4 lines, counter-clockwise."""
    h = side / 2
    c = [[h, -h], [h, h], [-h, h], [-h, -h], [h, -h]]
    return [nurbs_line(c[i], c[i + 1]) for i in range(4)]


def surface_points(patch, mu=41, mv=41):
    """Evaluate a SurfacePatch by hand: v first (rows of poles along the section edge), then u.

    Returns (u, points) with points (mu, mv, 3), u over patch.u_range, v over the v domain
    knots[v_degree] .. knots[n_v]; periodic patches are stored unwrapped, so the same plain
    evaluation covers them."""
    nu, nv, _ = patch.poles.shape
    assert len(patch.u_knots) == nu + patch.u_degree + 1
    assert len(patch.v_knots) == nv + patch.v_degree + 1
    v = np.linspace(patch.v_knots[patch.v_degree], patch.v_knots[nv], mv)
    cols = evaluate_poles(patch.v_knots, patch.v_degree, np.swapaxes(patch.poles, 0, 1), v)[0]  # (mv, nu, 3)
    u = np.linspace(patch.u_range[0], patch.u_range[1], mu)
    pts = evaluate_poles(patch.u_knots, patch.u_degree, np.swapaxes(cols, 0, 1), u)[0]  # (mu, mv, 3)
    return u, pts


def all_points(geometry, mu=41, mv=41):
    us, ps = [], []
    for patch in geometry.patches:
        u, pts = surface_points(patch, mu, mv)
        us.append(np.repeat(u, mv))
        ps.append(pts.reshape(-1, 3))
    return np.concatenate(us), np.concatenate(ps)


def assert_covers_unit_interval(geometry):
    """The segments are contiguous from p=0 to p=1 and every patch uses one of them."""
    seg = geometry.segments
    assert seg[0][0] == 0.0 and seg[-1][1] == 1.0
    for (a0, b0), (a1, b1) in zip(seg[:-1], seg[1:]):
        assert b0 == a1 and a0 < b0
    for patch in geometry.patches:
        assert tuple(patch.u_range) in [tuple(s) for s in seg]


# --------------------------------------------------------------------------- rings


def ring_spec(section_curves, R, tol, trajectory=None):
    section = Section.from_curves(section_curves)
    path = trajectory if trajectory is not None else Path(quarter_arcs(R))
    return ConeSpec(path, section, tolerance=tol)


def distance_to_spine(points, R):
    """Distance from points to the circle of radius R about Z in the XY plane (exact)."""
    rho = np.hypot(points[:, 0], points[:, 1])
    return np.hypot(rho - R, points[:, 2])


@pytest.mark.parametrize("tol", [1e-2, 1e-3, 1e-5])
@pytest.mark.parametrize("section", ["4 quarter arcs", "9-pole circle"])
def test_ring_is_at_section_radius_from_the_spine(section, tol):
    """A circle of radius r swept along a circle of radius R (a torus): every surface point is
    at distance r from the spine within Tolerance; it is a ring, so no caps; error_bound is
    within Tolerance and bounds the measured error up to the midpoint slack."""
    R, r = 5.0, 1.0
    curves = quarter_arcs(r, dim=2) if section == "4 quarter arcs" else [circle_9(r)]
    spec = ring_spec(curves, R, tol)
    geometry = build_cone(spec)
    assert isinstance(geometry, ConeGeometry)
    assert geometry.ring is True
    assert (geometry.start_cap, geometry.end_cap) == ("none", "none")
    assert geometry.error_bound <= tol
    assert_covers_unit_interval(geometry)
    u, pts = all_points(geometry)
    err = np.abs(distance_to_spine(pts, R) - r)
    print("ring %s tol=%g: max error %.3g, error_bound %.3g" % (section, tol, err.max(), geometry.error_bound))
    assert err.max() <= tol
    assert err.max() <= SLACK * geometry.error_bound + 1e-12
    # the section at parameter p sits at angle 2 pi p on the spine (arc length P_x(p) L, P_x = p)
    angle = np.arctan2(pts[:, 1], pts[:, 0]) % (2 * math.pi)
    delta = (angle - 2 * math.pi * u + math.pi) % (2 * math.pi) - math.pi
    assert np.abs(delta).max() <= tol / (R - r)


def test_ring_on_a_smooth_periodic_spine_is_periodic_in_u():
    """Spine = periodic quintic B-spline through 12 points of a circle (simple knots, so the
    trajectory is C4 and has no break): the ring is one periodic family of patches (stored
    unwrapped: the last u_degree rows of poles repeat the first), C1 across the seam, and each
    surface point at parameter p is at distance r from the spine point T(s(p)) in the plane
    normal to the spine tangent, within Tolerance."""
    R, r, tol = 4.0, 0.5, 1e-4
    angles = np.arange(13) * 2 * math.pi / 12
    knots, poles = spline_interpolation(
        angles, np.c_[R * np.cos(angles[:-1]), R * np.sin(angles[:-1]), 0 * angles[:-1]], 5, periodic=True
    )
    path = Path([Nurbs(5, knots, poles, periodic=True)])
    assert path.closed and len(path.breaks) == 0
    spec = ring_spec(quarter_arcs(r, dim=2), R, tol, trajectory=path)
    geometry = build_cone(spec)
    assert geometry.ring
    assert len(geometry.segments) == 1
    assert all(patch.u_periodic for patch in geometry.patches)
    assert geometry.error_bound <= tol
    sampler = ConeSampler(spec, prepare_section(spec.section, tol))
    for patch in geometry.patches:
        deg = patch.u_degree
        np.testing.assert_allclose(patch.poles[-deg:], patch.poles[:deg], atol=0)
        ends = evaluate_poles(patch.u_knots, deg, patch.poles, np.array([0.0, 1.0]), 1)
        np.testing.assert_allclose(ends[0][0], ends[0][1], atol=1e-12)
        np.testing.assert_allclose(ends[1][0], ends[1][1], atol=1e-8 * max(1.0, np.abs(ends[1]).max()))
        u, pts = surface_points(patch, 31, 17)
        origin, maps = sampler.placement(u)
        tangent = maps[:, :, 2]
        rel = pts - origin[:, None, :]
        np.testing.assert_allclose(np.linalg.norm(rel, axis=-1), r, atol=tol)
        np.testing.assert_allclose(np.einsum("mvi,mi->mv", rel, tangent), 0.0, atol=tol)


# --------------------------------------------------------------------------- straight cones


def line_spec(section_curves, profile, length=10.0, tol=1e-3, twist=None, solid=True):
    section = Section.from_curves(section_curves)
    kwargs = {} if twist is None else {"twist": twist}
    return ConeSpec(Path([nurbs_line([0, 0, 0], [0, 0, length])]), section, profile, tolerance=tol, solid=solid, **kwargs)


@pytest.mark.parametrize("tol", [1e-2, 1e-4])
def test_cylinder_with_linear_profile_has_linear_radius(tol):
    """Circle r along Z (length L) with profile points (0, 1), (1, 0.5): at parameter p the
    section is at height p L with radius r (1 - p / 2); planar caps at both ends."""
    r, L = 2.0, 10.0
    spec = line_spec(quarter_arcs(r, dim=2), PointsProfile([(0, 1), (1, 0.5)]), L, tol)
    geometry = build_cone(spec)
    assert not geometry.ring
    assert (geometry.start_cap, geometry.end_cap) == ("planar", "planar")
    assert geometry.error_bound <= tol
    u, pts = all_points(geometry)
    np.testing.assert_allclose(pts[:, 2], u * L, atol=tol)
    rho = np.hypot(pts[:, 0], pts[:, 1])
    np.testing.assert_allclose(rho, r * (1 - 0.5 * u), atol=tol)
    # geometric (parameter-free) check: distance to the exact cone line rho = r - r z / (2 L)
    slope = r / (2 * L)
    dist = np.abs(rho - (r - slope * pts[:, 2])) / math.hypot(1.0, slope)
    assert dist.max() <= tol
    assert dist.max() <= SLACK * geometry.error_bound + 1e-12


def test_constant_profile_cylinder_start_and_end_rows():
    """A straight cylinder: the first row of poles lies in z = 0 and the last in z = L, both
    on the circle of radius r (the interpolants are clamped, so they hit the end sections)."""
    r, L, tol = 1.5, 4.0, 1e-4
    geometry = build_cone(line_spec(quarter_arcs(r, dim=2), ConstantProfile(1.0), L, tol))
    for patch in geometry.patches:
        u, pts = surface_points(patch, 3, 50)
        np.testing.assert_allclose(pts[0, :, 2], 0.0, atol=1e-12)
        np.testing.assert_allclose(pts[-1, :, 2], L, atol=1e-12)
        np.testing.assert_allclose(np.hypot(pts[[0, -1], :, 0], pts[[0, -1], :, 1]), r, atol=tol)


def test_twist_of_90_degrees_turns_the_end_row():
    """Square section along Z with LinearTwist(90): the last row of poles is the first row
    rotated by 90 degrees about the axis (and moved by L), and every surface point at height
    z lies on the square turned by 90 z / L degrees."""
    side, L, tol = 2.0, 6.0, 1e-4
    spec = line_spec(square(side), ConstantProfile(1.0), L, tol, twist=LinearTwist(90.0))
    geometry = build_cone(spec)
    assert len(geometry.patches) == 4
    axis = np.array([0.0, 0.0, 1.0])
    for patch in geometry.patches:
        start, end = patch.poles[0], patch.poles[-1]
        np.testing.assert_allclose(start[:, 2], 0.0, atol=1e-12)
        expected = rotate_about(start, axis, math.pi / 2) + [0.0, 0.0, L]
        np.testing.assert_allclose(end, expected, atol=1e-12)
    _, pts = all_points(geometry)
    theta = math.pi / 2 * pts[:, 2] / L
    back = rotate_about(pts, axis, -theta)
    on_square = np.maximum(np.abs(back[:, 0]), np.abs(back[:, 1]))
    assert np.abs(on_square - side / 2).max() <= tol


def test_profile_reaching_zero_gives_a_point_cap():
    """Profile (0, 1) -> (1, 0): a cone with its apex at the end; end_cap 'point', start_cap
    'planar'; the apex row collapses onto the axis end point."""
    r, L, tol = 1.0, 3.0, 1e-4
    geometry = build_cone(line_spec(quarter_arcs(r, dim=2), PointsProfile([(0, 1), (1, 0)]), L, tol))
    assert (geometry.start_cap, geometry.end_cap) == ("planar", "point")
    for patch in geometry.patches:
        np.testing.assert_allclose(patch.poles[-1], np.tile([0.0, 0.0, L], (patch.poles.shape[1], 1)), atol=tol)
    u, pts = all_points(geometry)
    np.testing.assert_allclose(np.hypot(pts[:, 0], pts[:, 1]), r * (1 - u), atol=tol)


def test_profile_starting_at_zero_gives_a_point_start_cap():
    geometry = build_cone(line_spec(quarter_arcs(1.0, dim=2), PointsProfile([(0, 0), (1, 1)]), 2.0, 1e-3))
    assert (geometry.start_cap, geometry.end_cap) == ("point", "planar")


def test_non_monotone_profile_gives_patches_covering_p():
    """A profile going back in x (0 -> 0.6 -> 0.4 -> 1): patches are valid B-splines whose
    u-ranges cover [0, 1]; at parameter p every point is at height P_x(p) L and radius
    r P_y(p) within Tolerance."""
    r, L, tol = 1.0, 5.0, 1e-3
    profile = PointsProfile([(0, 1), (0.6, 1), (0.4, 1.5), (1, 1)])
    geometry = build_cone(line_spec(quarter_arcs(r, dim=2), profile, L, tol))
    assert_covers_unit_interval(geometry)
    assert geometry.error_bound <= tol
    u, pts = all_points(geometry)
    x, y = profile.evaluate(u)
    assert np.any(np.diff(profile.evaluate(np.linspace(0, 1, 101))[0]) < 0)  # really non-monotone
    np.testing.assert_allclose(pts[:, 2], x * L, atol=tol)
    np.testing.assert_allclose(np.hypot(pts[:, 0], pts[:, 1]), r * y, atol=tol)


def test_open_section_without_solid():
    """An open section (one line) swept with solid=False: a ruled strip, no caps, each point
    of the strip at parameter p at height p L."""
    L, tol = 2.0, 1e-4
    spec = line_spec([nurbs_line([-1, 0], [1, 0])], ConstantProfile(1.0), L, tol, solid=False)
    geometry = build_cone(spec)
    assert (geometry.start_cap, geometry.end_cap) == ("none", "none")
    u, pts = all_points(geometry)
    np.testing.assert_allclose(pts[:, 2], u * L, atol=1e-9)
    np.testing.assert_allclose(pts[:, 1], 0.0, atol=1e-12)
    assert pts[:, 0].min() == pytest.approx(-1.0) and pts[:, 0].max() == pytest.approx(1.0)


# --------------------------------------------------------------------------- section preparation


def test_prepare_section_keeps_exact_edges_and_approximates_rational_ones():
    """Lines stay degree-1 exact pieces, a smooth polynomial edge is kept as it is, a rational
    arc is approximated within the tolerance (checked against |q| = r at dense points)."""
    tol = 1e-6
    r = 1.0
    arc = quarter_arcs(r, dim=2)[0]  # (1, 0) -> (0, 1)
    bezier = Nurbs(3, [0, 0, 0, 0, 1, 1, 1, 1], [[0, 1], [-0.5, 1.2], [-1, 0.5], [-1, 0]])
    closing = [nurbs_line([-1, 0], [0, -1]), nurbs_line([0, -1], [1, 0])]
    section = Section.from_curves([arc, bezier] + closing)
    assert section.closed and section.planar
    pieces = prepare_section(section, tol)
    assert [pc.degree for pc in pieces[2:]] == [1, 1]
    assert all(pc.error == 0.0 for pc in pieces[1:])
    assert pieces[1].degree == 3
    np.testing.assert_array_equal(pieces[1].poles[:, :2], bezier.poles)
    piece = pieces[0]
    assert piece.error <= tol
    n = len(piece.poles)
    v = np.linspace(piece.knots[piece.degree], piece.knots[n], 3000)
    q = evaluate_poles(piece.knots, piece.degree, piece.poles, v)[0]
    radial = np.abs(np.linalg.norm(q[:, :2], axis=1) - r)
    assert radial.max() <= SLACK * tol
    np.testing.assert_allclose(q[:, 2], 0.0, atol=0)
    np.testing.assert_allclose(q[[0, -1], :2], [[1, 0], [0, 1]], atol=1e-12)


def test_section_from_curves_detects_closed_and_planar():
    """A closed wire of 2D curves is closed and planar; an open one is not closed."""
    assert Section.from_curves(square(1.0)).closed
    assert not Section.from_curves(square(1.0)[:3]).closed
    assert Section.from_curves([circle_9(1.0)]).closed


def test_section_with_a_gap_raises():
    with pytest.raises(InputError, match="not one connected wire: edge 1 does not end where edge 2 starts"):
        Section.from_curves([nurbs_line([0, 0], [1, 0]), nurbs_line([1.5, 0], [2, 0])])


# --------------------------------------------------------------------------- bad input


def test_open_section_with_solid_raises_open_section_error():
    spec = line_spec([nurbs_line([-1, 0], [1, 0])], ConstantProfile(1.0), solid=True)
    with pytest.raises(OpenSectionError, match="open wire.*set Solid to False"):
        build_cone(spec)


def test_non_planar_section_raises():
    """A closed triangle with one vertex off the section plane (z = 0.5)."""
    a, b, c = [0, 0, 0], [1, 0, 0], [0, 1, 0.5]
    section = Section.from_curves([nurbs_line(a, b), nurbs_line(b, c), nurbs_line(c, a)])
    assert section.closed and not section.planar
    spec = ConeSpec(Path([nurbs_line([0, 0, 0], [0, 0, 1])]), section)
    with pytest.raises(NonPlanarSectionError, match="not planar"):
        build_cone(spec)


@pytest.mark.parametrize("tol", [0.0, -1e-3, float("nan"), float("inf"), "abc", None])
def test_bad_tolerance_raises_input_error(tol):
    spec = line_spec(quarter_arcs(1.0, dim=2), ConstantProfile(1.0))
    spec.tolerance = tol
    with pytest.raises(InputError, match="Tolerance must be"):
        build_cone(spec)


def test_unknown_modes_raise_input_error():
    spec = line_spec(quarter_arcs(1.0, dim=2), ConstantProfile(1.0))
    spec.frame_mode = "Bishop"
    with pytest.raises(InputError, match="unknown FrameMode 'Bishop': use one of Frenet, RotationMinimizing, Fixed, UpVector"):
        build_cone(spec)
    spec = line_spec(quarter_arcs(1.0, dim=2), ConstantProfile(1.0))
    spec.twist_along = "Time"
    with pytest.raises(InputError, match="unknown TwistAlong 'Time': use one of Trajectory, Profile"):
        build_cone(spec)


def test_zero_profile_raises_profile_error():
    with pytest.raises(ProfileError, match="profile is 0 everywhere"):
        build_cone(line_spec(quarter_arcs(1.0, dim=2), ConstantProfile(0.0)))


def test_profile_out_of_range_is_rejected_before_building():
    spec = line_spec(quarter_arcs(1.0, dim=2), PointsProfile([(0, 1), (0.5, 1), (1, 1), (1, 0.5)]))
    with pytest.raises(ProfileError, match="overshoots"):
        build_cone(spec)


def test_closed_trajectory_with_different_end_section_raises_validity_error():
    """Profile (0, 1) -> (1, 0.5) on a full circle: the end section sits where the start one
    does but is smaller, so the end faces overlap: ValidityError mentioning the overlap."""
    spec = ring_spec(quarter_arcs(1.0, dim=2), 5.0, 1e-3)
    spec.profile = PointsProfile([(0, 1), (1, 0.5)])
    with pytest.raises(ValidityError, match="overlap"):
        build_cone(spec)


def test_open_trajectory_whose_profile_ends_where_it_starts_raises_validity_error():
    """On an open trajectory the end sections come with the first samples: a profile that
    goes out to x = 0.8 and back to x = 0.3, where it started, at another scale puts both end
    faces in one plane at one place: the same ValidityError."""
    spec = line_spec(square(2.0), PointsProfile([(0.3, 1.0), (0.8, 1.2), (0.3, 0.6)]))
    with pytest.raises(ValidityError, match="overlap"):
        build_cone(spec)


# --------------------------------------------------------------------------- orientation from the nets


def reversed_curves(curves):
    return [c.reversed() for c in reversed(curves)]


@pytest.mark.parametrize("clockwise", [False, True])
@pytest.mark.parametrize("backward", [False, True])
def test_net_volume_sign_follows_section_and_profile_direction(clockwise, backward):
    """The natural normals S_u x S_v of a counter-clockwise section swept forwards point into
    the solid (net volume about -pi r^2 L); a clockwise section or a profile running from
    x=1 back to x=0 turns them out (+pi r^2 L). The control net is within a few % of the
    surface."""
    r, L = 1.5, 4.0
    curves = quarter_arcs(r, dim=2)
    if clockwise:
        curves = reversed_curves(curves)
    profile = PointsProfile([(1, 1), (0, 1)]) if backward else ConstantProfile()
    volume, scale = net_volume(build_cone(line_spec(curves, profile, L, 1e-4)))
    sign = -1.0 if clockwise == backward else 1.0
    assert volume == pytest.approx(sign * math.pi * r * r * L, rel=0.03)
    assert abs(volume) > 1e-2 * scale


def test_net_volume_of_a_square_prism_is_exact():
    """Straight edges are used exactly, so the net is the prism: -side^2 L to rounding."""
    geometry = build_cone(line_spec(square(2.0), ConstantProfile(), 3.0))
    assert len(geometry.patches) == 4
    assert net_volume(geometry)[0] == pytest.approx(-12.0, rel=1e-12)


def test_net_volume_of_a_ring_and_of_a_cone_closing_to_a_point():
    """A torus (no caps, closed in u): -2 pi^2 R r^2; a cone with an apex (no end cap):
    -pi r^2 L / 3; an open shell has no volume (None)."""
    R, r = 5.0, 1.0
    ring = build_cone(ring_spec(quarter_arcs(r, dim=2), R, 1e-4))
    assert net_volume(ring)[0] == pytest.approx(-2 * math.pi ** 2 * R * r * r, rel=0.03)
    apex = build_cone(line_spec(quarter_arcs(r, dim=2), PointsProfile([(0, 1), (1, 0)]), 3.0, 1e-4))
    assert apex.end_cap == "point"
    assert net_volume(apex)[0] == pytest.approx(-math.pi * 3.0 / 3, rel=0.03)
    shell = build_cone(line_spec(quarter_arcs(r, dim=2), ConstantProfile(), 3.0, solid=False))
    assert net_volume(shell) is None


def test_net_volume_keeps_its_sign_on_a_non_monotone_profile():
    """Going back in x (0 -> 0.6 -> 0.4 -> 1) turns S_u round on the way back, but the surface
    stays one smooth sheet: the natural normals still all point in, and the net volume keeps
    the sign of the forward cone."""
    profile = PointsProfile([(0, 1), (0.6, 1), (0.4, 1.5), (1, 1)])
    volume, scale = net_volume(build_cone(line_spec(quarter_arcs(1.0, dim=2), profile, 5.0, 1e-3)))
    assert volume < -1e-2 * scale


@pytest.mark.parametrize("reverse", [False, True])
def test_outward_point_points_away_from_the_spine_whichever_way_the_patch_runs(reverse):
    """A torus (a circle r = 1 round a circle R = 5): the outward normal at the point found is the
    direction from the spine to it (closed form), and the natural normal S_u x S_v turns round
    with the section's direction while the outward one does not."""
    from dataclasses import replace

    from GenCone.core.cone import outward_point

    geometry = build_cone(ring_spec([circle_9(1.0)], 5.0, 1e-5))
    patch = geometry.patches[0]
    if reverse:
        patch = replace(patch, poles=patch.poles[:, ::-1].copy(), v_knots=(patch.v_knots[-1] - patch.v_knots)[::-1].copy())
    point, out, natural = outward_point(patch)
    rho = np.hypot(point[0], point[1])
    spine = np.array([point[0], point[1], 0.0]) * 5.0 / rho
    radial = (point - spine) / np.linalg.norm(point - spine)
    assert abs(np.linalg.norm(point - spine) - 1.0) < 1e-4
    assert np.linalg.norm(out - radial) < 1e-3
    # the natural normal points out for the patch as built and in for it reversed, or the other way round
    p0, out0, natural0 = outward_point(geometry.patches[0])
    assert (natural @ out > 0) == ((natural0 @ out0 > 0) != reverse)
