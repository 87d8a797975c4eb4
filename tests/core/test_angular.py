"""The angular criterion's parts in core terms (issue 17): the circle's tangents in closed form,
the exact derivatives by differences, AngularTolerance's input rule and the bound it yields."""

import math
from dataclasses import replace

import numpy as np
import pytest

from GenCone.core.cone import ConeSpec, _central_difference, build_cone, validate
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
    assert np.abs(_central_difference(f, x, 0.0, 2.0) - exact).max() < 1e-7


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
