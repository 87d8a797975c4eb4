"""The angular criterion's parts in core terms (issue 17): the circle's tangents in closed form,
the exact derivatives by differences, AngularTolerance's input rule and the bound it yields."""

import math
from dataclasses import replace

import numpy as np
import pytest

from GenCone.core.cone import ConeSpec, build_cone, validate
from GenCone.core.sampling import central_difference
from GenCone.core.errors import InputError
from GenCone.core.path import CircularArc, Path
from GenCone.core.sampling import circle_interpolation, circle_tangent_error

from test_sweep_rules import circle
from test_validity import arc, helix


def unit_circle(r=2.5):
    return CircularArc(np.zeros(3), np.array([1.0, 0, 0]), np.array([0, 1.0, 0]), r, 2 * math.pi)


def test_the_circle_s_tangent_error_is_measured_on_the_whole_curve():
    """circle_tangent_error looks at one interval; a dense look round the whole interpolant
    (its tangent against the circle's at each point's angle) finds the same largest angle."""
    from GenCone.core.bspline import evaluate_poles

    arc_ = unit_circle()
    x, knots, poles, _ = circle_interpolation(arc_, 1e-4, 5)
    u = np.linspace(x[0], x[-1], 20001)
    d = evaluate_poles(knots, 5, poles, u, 1)
    exact = np.stack([-d[0][:, 1], d[0][:, 0], np.zeros(len(u))], axis=1)
    dense = np.arctan2(np.linalg.norm(np.cross(d[1], exact), axis=1), np.sum(d[1] * exact, axis=1)).max()
    assert circle_tangent_error(arc_, knots, poles) == pytest.approx(dense, rel=1e-3)


@pytest.mark.parametrize("angle", [1e-3, 1e-4, 1e-5, 1e-6])
def test_the_circle_is_sampled_for_its_tangents(angle):
    """The least n (above what the position asks for) whose tangents are within the angle."""
    arc_ = unit_circle()
    floor = len(circle_interpolation(arc_, 1e-3, 5)[0]) - 1
    x, knots, poles, err = circle_interpolation(arc_, 1e-3, 5, angle_tol=angle)
    n = len(x) - 1
    assert circle_tangent_error(arc_, knots, poles) <= angle and n >= floor
    if n > floor:
        fewer = circle_interpolation(arc_, 1.0, 5, least=n - 1)
        assert len(fewer[0]) - 1 == n - 1 and circle_tangent_error(arc_, fewer[1], fewer[2]) > angle


def test_differences_are_exact_to_rounding_inside_and_at_the_ends():
    f = lambda x: np.stack([np.sin(3 * x), np.cos(2 * x), x ** 3], axis=1)  # noqa: E731
    x = np.array([0.0, 1e-9, 0.5, 1.0, 2.0 - 1e-9, 2.0])
    exact = np.stack([3 * np.cos(3 * x), -2 * np.sin(2 * x), 3 * x ** 2], axis=1)
    assert np.abs(central_difference(f, x, 0.0, 2.0) - exact).max() < 1e-7


def test_central_differences_at_an_end_do_not_read_the_end_itself():
    """At a segment's end that is a joint of the trajectory, p L lands on either curve by
    rounding: the value there may be the other curve's, nanometres off. The one-sided
    difference at the end reads only points inside (FreeCAD's 64-turn helix had an end
    derivative 6e-5 off from one such value, over a step of 1e-6 of the segment)."""
    def f(x):
        values = np.stack([np.sin(3 * x), x ** 2], axis=1)
        values[x >= 1.0] += 3e-9  # the other curve's point at the end, 3 nm off
        values[x <= 0.0] -= 3e-9
        return values
    x = np.array([0.0, 1.0])
    exact = np.stack([3 * np.cos(3 * x), 2 * x], axis=1)
    assert np.abs(central_difference(f, x, 0.0, 1.0) - exact).max() < 1e-7


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf"), "x", None])
def test_a_bad_angular_tolerance_names_the_property(bad):
    spec = ConeSpec(Path(arc(10.0, 2.0)), circle(1.0), angular_tolerance=bad)
    with pytest.raises(InputError, match="AngularTolerance must be a positive angle in radians"):
        validate(spec)


@pytest.mark.parametrize("angular", [1e-3, 1e-4, 1e-5])
def test_the_bound_holds_the_tolerance_and_tightens_with_it(angular):
    spec = ConeSpec(helix(10.0, 6.0, 2.0), circle(2.0), angular_tolerance=angular)
    geometry = build_cone(spec)
    assert 0 < geometry.angle_error_bound <= angular
    loose = build_cone(replace(spec, angular_tolerance=10 * angular))
    assert loose.samples <= geometry.samples


def test_an_angle_that_cannot_be_reached_is_named():
    """An estimate that never falls (a stand-in for normals that cannot converge): the error
    names AngularTolerance and the angle, not the distance, which holds."""
    from GenCone.core.sampling import adaptive_segments

    fn = lambda p: np.stack([p, p ** 2, 0 * p], axis=1)[:, None, :]  # noqa: E731
    stuck = lambda ready: [np.full(len(params) - 1, 1.0) for params, *_ in ready]  # noqa: E731
    with pytest.raises(InputError, match=r"cannot reach AngularTolerance=0.0001 rad: .*normals still 1 rad off"):
        adaptive_segments(fn, [(0.0, 1.0)], 1e-3, 5, angle=(1e-4, stuck, []))


def _plan_circle_tangent_error(plan, radius, key=1):
    """The largest angle between the plan's pieces at key ``key`` (a circle of ``radius`` about
    the origin) and the circle's own tangent (closed form: perpendicular to the radius), over a
    dense look along every piece."""
    from GenCone.core.bspline import evaluate_poles

    worst = 0.0
    for degree, knots, poles in zip(plan.degrees, plan.knots, plan.poles):
        lo, hi = knots[degree], knots[len(knots) - degree - 1]
        d = evaluate_poles(knots, degree, poles[key], np.linspace(lo, hi, 4001), 1)
        assert np.abs(np.linalg.norm(d[0][:, :2], axis=1) - radius).max() < 1e-3  # the piece is on the circle
        exact = np.stack([-d[0][:, 1], d[0][:, 0], np.zeros(len(d[0]))], axis=1)
        s = np.linalg.norm(np.cross(d[1], exact), axis=1)
        worst = max(worst, float(np.arctan2(s, np.abs(np.sum(d[1] * exact, axis=1))).max()))
    return worst


@pytest.mark.parametrize("angle", [1e-4, 1e-6, 1e-7])
def test_the_morph_plan_holds_the_section_tangents(angle):
    """A square morphing into a circle: the plan's pieces at the circle key have tangents
    within the angle asked (measured against the circle's closed form), the plan reports a
    bound that covers them, and a tighter angle takes more poles (the plan's 16 first samples
    a piece are within ~2e-6 rad already: below that, the criterion is what holds it)."""
    from GenCone.core.morph import plan_morph
    from test_sweep_rules import polygon

    square = polygon([(-1, -1), (1, -1), (1, 1), (-1, 1), (-1, -1)])
    keys = [(0.0, square), (1.0, circle(0.9))]
    plan = plan_morph(keys, 1e-3, 5, angle_tol=angle)
    measured = _plan_circle_tangent_error(plan, 0.9)
    assert measured <= plan.angle <= angle
    loose = plan_morph(keys, 1e-3, 5)
    assert loose.angle == 0.0  # no criterion asked, none reported
    if angle <= 1e-6:
        assert _plan_circle_tangent_error(loose, 0.9) > angle  # the criterion is what holds it
        assert sum(len(p[0]) for p in plan.poles) > sum(len(p[0]) for p in loose.poles)


def test_a_morphing_cone_counts_its_section_tangents_in_the_bound():
    """The plan's tangent error reaches the cone's AngleErrorBound (it is the section's part)."""
    from test_sweep_rules import polygon

    square = polygon([(-1, -1), (1, -1), (1, 1), (-1, 1), (-1, -1)])
    spec = ConeSpec(Path(arc(10.0, 2.0)), square, sections=[(1.0, circle(0.9))], angular_tolerance=1e-4)
    geometry = build_cone(spec)
    from GenCone.core.cone import prepare
    plan = prepare(spec).morph
    assert 0 < plan.angle <= geometry.angle_error_bound <= 1e-4


def test_the_slide_share_is_what_keeps_a_rim_buildable(monkeypatch):
    """SLIDE_SHARE < 1: the sampling holds the nearest point's slide (kappa e) up to that share of
    the angle budget. At 1 the whole budget goes to it and a profile turning back in a 1.3 um
    rim (test_validity's TURNING) cannot be built; at the module's value it builds, holds the
    same-parameter part and reports the rest. (The vase example needs it at 0.8 or so: at 0.5
    its bound is 1.18e-4 > 1e-4, tests/freecad/test_fc_examples.py.)"""
    import GenCone.core.cone as cone
    from GenCone.core.laws import PointsProfile
    from test_validity import TURNING, axis, offset_circle

    spec = ConeSpec(axis(), offset_circle(2.0, 0.0), PointsProfile(TURNING))
    assert cone.SLIDE_SHARE == 0.8
    assert build_cone(spec).angle_error_bound > spec.angular_tolerance  # built, the rim reported
    monkeypatch.setattr(cone, "SLIDE_SHARE", 1.0)
    with pytest.raises(InputError, match="cannot reach AngularTolerance"):
        build_cone(spec)
