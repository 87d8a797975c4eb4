"""Kinks of the pole tracks and the joints of faces (GenCone.core.cone: KINK_POSITION,
KINK_SLOPE, KINK_SPANS, _kinks_kept, JointSlopes' angle condition).

At every knot of a cubic trajectory the tracks of a cone whose frame does not break there (a
round tube, swept in the rotation-minimizing frame) are C1 with a jump of their second
derivative: a kink. The build either samples across it or makes it an edge between two faces
joined C1; which one comes from how fine a spacing the kink asks for, by the errors of a quintic
spline near a kink. Those errors are measured here on (x - k)_+^2 / 2 in closed form, the
decisions on a path with a knot per mm (sampled across: one face over many knots, as Part
Sweep) and on a spine of 7 long spans (kept: fewer samples).
"""

import numpy as np
import pytest

from GenCone.core import cone as cone_module
from GenCone.core.bspline import Nurbs, evaluate_poles, spline_interpolation
from GenCone.core.cone import KINK_POSITION, KINK_SLOPE, ConeSampler, ConeSpec, Section, build_cone, prepare_section
from GenCone.core.path import Path
from test_cone_core import circle_9 as circle
from test_round_tube import cubic_spine


def spline_errors_at_a_kink(offset, n=41):
    """Largest position and first-derivative errors of the quintic interpolant through n
    samples h apart of f = (x - k)_+^2 / 2 (second derivative jumping by 1 at k), k at
    ``offset`` h past the middle sample, over 20001 points."""
    x = np.linspace(0.0, 1.0, n)
    h = x[1]
    k = 0.5 + offset * h
    knots, poles = spline_interpolation(x, np.c_[0.5 * np.maximum(x - k, 0.0) ** 2, 0.0 * x], 5)
    u = np.linspace(0.0, 1.0, 20001)
    value, slope = evaluate_poles(knots, 5, poles, u, 1)
    position = np.abs(value[:, 0] - 0.5 * np.maximum(u - k, 0.0) ** 2).max()
    derivative = np.abs(slope[:, 0] - np.maximum(u - k, 0.0)).max()
    return position / h ** 2, derivative / h


def test_the_kink_constants_are_the_largest_errors_of_a_quintic_spline_at_a_kink():
    """Over the kink's place between two samples, the largest errors are KINK_POSITION J h^2
    and KINK_SLOPE J h, to 10 %: larger constants would keep kinks the sampling crosses
    cheaply, smaller ones cross kinks that then take many rounds of sampling."""
    found = np.array([spline_errors_at_a_kink(offset) for offset in np.linspace(0.0, 1.0, 21)[:-1]])
    position, slope = found.max(axis=0)
    assert position <= KINK_POSITION <= 1.1 * position, position
    assert slope <= KINK_SLOPE <= 1.1 * slope, slope
    # the laws are h^2 and h: the same constants at twice as many samples
    np.testing.assert_allclose(spline_errors_at_a_kink(0.25, 81), spline_errors_at_a_kink(0.25, 41), rtol=0.02)


def wavy(n):
    """A cubic interpolating n points 1 mm apart in x with a gentle 3D wave (a path imported
    from a measurement): a knot per mm, n - 2 kinks."""
    x = np.arange(n, dtype=float)
    pts = np.c_[x, 2.0 * np.sin(0.05 * x), 1.5 * (np.cos(0.031 * x) - 1.0)]
    knots, poles = spline_interpolation(np.linspace(0.0, 1.0, n), pts, 3)
    return Path([Nurbs(3, knots, poles)])


def round_tube(path, r, tol=1e-3):
    return ConeSpec(path, Section.from_curves([circle(r)]), tolerance=tol)


def inner_multiplicities(patch):
    return np.unique(patch.u_knots, return_counts=True)[1][1:-1]


def within_the_tube(spec, geometry, r):
    """Largest | |S - C(s)| - r | and |(S - C(s)) . T| over the patch at 2001 x 37 points, at the
    surface point's own p (the tube of radius r in the plane normal to the tangent)."""
    patch = geometry.patches[0]
    sampler = ConeSampler(spec, prepare_section(spec.section, spec.tolerance))
    u = np.linspace(0.0, 1.0, 2001)
    v = np.linspace(patch.v_knots[5], patch.v_knots[-6], 37)
    rows = evaluate_poles(patch.u_knots, 5, patch.poles.reshape(len(patch.poles), -1), u)[0].reshape(len(u), -1, 3)
    pts = np.stack([evaluate_poles(patch.v_knots, 5, row, v)[0] for row in rows])
    origin, maps = sampler.placement(u)
    rel = pts - origin[:, None, :]
    return np.abs(np.linalg.norm(rel, axis=-1) - r).max(), np.abs(np.einsum("mvi,mi->mv", rel, maps[:, :, 2])).max()


def test_a_path_with_a_knot_per_mm_is_one_face_sampled_across_its_kinks():
    """200 knots, none an edge: one segment with simple knots only, far fewer samples than the
    trajectory has spans (38 measured: kept kinks would cost a face of at least 4 samples each,
    and a first count of 2 samples a span, SPANS_CAP unbounded, gave 400), every point on the
    tube to the tolerance."""
    spec = round_tube(wavy(200), 1.5)
    geometry = build_cone(spec)
    assert len(geometry.segments) == 1
    assert inner_multiplicities(geometry.patches[0]).max() == 1
    assert geometry.samples < 100
    radial, along = within_the_tube(spec, geometry, 1.5)
    assert radial <= 1e-3 and along <= 1e-3
    assert geometry.angle_error_bound <= spec.angular_tolerance


@pytest.mark.parametrize("spans", [None, 1e300])
def test_sharp_kinks_stay_edges_where_that_takes_fewer_samples(monkeypatch, spans):
    """The 7 long spans of the widening helix make kinks whose sampling across takes more
    samples than faces joined C1 there: kept (knots 4 times at the 6 of them). Forced across
    (KINK_SPANS huge), the same tube takes more samples."""
    if spans is not None:
        monkeypatch.setattr(cone_module, "KINK_SPANS", spans)
    geometry = build_cone(round_tube(cubic_spine(), 2.0))
    kept = int(np.count_nonzero(inner_multiplicities(geometry.patches[0]) == 4))
    if spans is None:
        assert kept == 6
        assert geometry.samples < 0.8 * build_cone_forced_across().samples
    else:
        assert kept == 0


def build_cone_forced_across():
    saved = cone_module.KINK_SPANS
    cone_module.KINK_SPANS = 1e300
    try:
        return build_cone(round_tube(cubic_spine(), 2.0))
    finally:
        cone_module.KINK_SPANS = saved


def test_kept_kinks_on_a_gentle_path_would_cost_four_times_the_samples(monkeypatch):
    """The other way round: the path with a knot per mm, its kinks forced to be edges
    (KINK_SPANS 0), takes over three times the samples it takes sampled across."""
    across = build_cone(round_tube(wavy(60), 1.5)).samples
    monkeypatch.setattr(cone_module, "KINK_SPANS", 0.0)
    kept = build_cone(round_tube(wavy(60), 1.5))
    assert np.count_nonzero(inner_multiplicities(kept.patches[0]) == 4) == 58
    assert kept.samples > 3 * across


def test_an_eccentric_circle_in_a_frenet_frame_keeps_the_crease_at_every_knot():
    """A circle 1.5 off the trajectory is no round tube: its Frenet frame breaks at every knot,
    a crease of the exact cone. Giving both faces the mean derivative there (the jump is below
    Tolerance / 2 over the sample spacing) would put both ends' normals off the exact ones by
    1e-3 rad, which no sampling corrects: such a cone could not be built. The joint test spends
    at most JOIN_ANGLE_SHARE of the angle budget, so the creases stay and the normals hold."""
    spec = ConeSpec(wavy(10), Section.from_curves([circle(1.5, (1.5, 0.0))]), tolerance=1e-3)
    geometry = build_cone(spec)
    assert len(geometry.segments) == 9
    assert geometry.angle_error_bound <= spec.angular_tolerance


def test_the_joint_angle_share_is_what_lets_the_eccentric_circle_build(monkeypatch):
    monkeypatch.setattr(cone_module, "JOIN_ANGLE_SHARE", np.inf)
    spec = ConeSpec(wavy(10), Section.from_curves([circle(1.5, (1.5, 0.0))]), tolerance=1e-3)
    with pytest.raises(cone_module.InputError, match="AngularTolerance"):
        build_cone(spec)
