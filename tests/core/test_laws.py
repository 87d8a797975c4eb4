"""Sweep laws (GenCone.core.laws): the profile P(p) and the twist O (thesis III.1.2, III.1.3).

The rules of the profile (thesis III.1.2.1, l.773-808): 0 <= P_x <= 1, P_y >= 0, a C0 curve
(vertices are breaks); the twist given by points must be monotone in x (III.1.3.2). Bad laws
raise ProfileError with a message that says what and where.
"""

import math
import re

import numpy as np
import pytest

from GenCone.core.bspline import Nurbs
from GenCone.core.errors import InputError, ProfileError
from GenCone.core import laws
from GenCone.core.laws import (ConstantProfile, CurveProfile, LinearTwist, MatchedProfile, PointsProfile, PointsTwist,
                               ProfileLaw)
from GenCone.core.path import nurbs_line


# --------------------------------------------------------------------------- ConstantProfile


@pytest.mark.parametrize("value", [0.0, 0.5, 1.0, 7.25])
def test_constant_profile(value):
    """P(p) = (p, value) for every p; check() accepts it."""
    law = ConstantProfile(value)
    p = np.linspace(0, 1, 17)
    x, y = law.evaluate(p)
    np.testing.assert_array_equal(x, p)
    np.testing.assert_array_equal(y, np.full_like(p, value))
    law.check()
    assert law.breaks == ()


@pytest.mark.parametrize("value", [-0.1, float("nan"), float("inf")])
def test_constant_profile_rejects_bad_scale(value):
    with pytest.raises(ProfileError, match="finite number >= 0"):
        ConstantProfile(value)


# --------------------------------------------------------------------------- PointsProfile


@pytest.mark.parametrize("n", [2, 3, 4, 6, 11])
def test_points_profile_interpolates_at_uniform_p(n):
    """Point i of n is reached at p = i / (n - 1) (uniform parameters, thesis Annexe 2)."""
    rng = np.random.default_rng(n)
    x = np.linspace(0, 1, n)
    y = rng.uniform(0.5, 2.0, n)
    law = PointsProfile(np.c_[x, y])
    px, py = law.evaluate(np.arange(n) / (n - 1))
    np.testing.assert_allclose(px, x, atol=1e-13)
    np.testing.assert_allclose(py, y, atol=1e-13)
    law.check()


def test_two_point_profile_is_a_line():
    """With 2 points the profile is the segment between them: linear in p."""
    law = PointsProfile([(0, 1), (1, 0.5)])
    p = np.linspace(0, 1, 21)
    x, y = law.evaluate(p)
    np.testing.assert_allclose(x, p, atol=1e-14)
    np.testing.assert_allclose(y, 1 - 0.5 * p, atol=1e-14)


def test_points_profile_has_natural_ends():
    """Natural ends (thesis Annexe 2 case 1): the second derivative in p vanishes at p = 0
    and p = 1 (checked by one-sided finite differences of evaluate)."""
    law = PointsProfile([(0, 1.0), (0.2, 2.0), (0.7, 0.4), (1.0, 1.5)])
    h = 1e-5
    for p0, sign in [(0.0, 1), (1.0, -1)]:
        p = p0 + sign * h * np.arange(3)
        x, y = law.evaluate(p)
        for v in (x, y):
            second = (v[0] - 2 * v[1] + v[2]) / h**2
            assert abs(second) < 1e-2, second
    # and it is not trivially zero inside: the law bends
    _, y = law.evaluate(np.array([1 / 3 - h, 1 / 3, 1 / 3 + h]))
    assert abs((y[0] - 2 * y[1] + y[2]) / h**2) > 1.0


def test_points_profile_clamps_p():
    """p outside [0, 1] evaluates as the nearest end."""
    law = PointsProfile([(0, 1), (0.5, 2), (1, 1)])
    x, y = law.evaluate(np.array([-0.5, 0.0, 1.0, 1.5]))
    np.testing.assert_allclose(x, [0, 0, 1, 1], atol=1e-14)
    np.testing.assert_allclose(y, [1, 1, 1, 1], atol=1e-14)


def test_non_monotone_profile_is_allowed():
    """A profile may go back in x (thesis III.1.2.1, non-monotone profiles): no error."""
    law = PointsProfile([(0, 1), (0.6, 1), (0.4, 1.5), (1, 1)])
    law.check()
    x, _ = law.evaluate(np.linspace(0, 1, 101))
    assert np.any(np.diff(x) < 0)


def test_check_reports_x_overshoot_between_points():
    """Points inside 0..1 whose spline leaves 0 <= x <= 1: check() raises, naming the excess
    and saying the curve overshoots between points 3 and 4."""
    law = PointsProfile([(0, 1), (0.5, 1), (1, 1), (1, 0.5)])
    with pytest.raises(ProfileError, match=r"0 <= x <= 1.*overshoots between points 3 and 4") as info:
        law.check()
    x_reported = float(re.search(r"but x=([0-9.]+)", str(info.value)).group(1))
    x_max = law.evaluate(np.linspace(0, 1, 20001))[0].max()
    assert x_reported == pytest.approx(x_max, rel=1e-4)
    assert x_reported > 1.0


def test_check_reports_negative_y_overshoot_with_its_value():
    """y = (1, 0, 0, 1) at uniform p: by the thesis system V_1 = 1, V_4 = 1 and, by symmetry,
    V_2 = V_3 = v with (1 + 5 v) / 6 = 0, so v = -1/5; mid-way the uniform cubic is
    (V_1 + 23 V_2 + 23 V_3 + V_4) / 48 = -0.15 < 0: check() raises with y=-0.15 at p=0.5."""
    law = PointsProfile([(0, 1), (0.3, 0), (0.6, 0), (1, 1)])
    with pytest.raises(ProfileError, match=r"y >= 0.*y=-0\.15 at p=0\.5 .*overshoots between points 2 and 3"):
        law.check()


@pytest.mark.parametrize(
    "points, message",
    [
        ([(0, 1), (1.2, 1)], r"profile point 2 has x=1\.2: x must be within 0\.\.1"),
        ([(-0.1, 1), (1, 1)], r"profile point 1 has x=-0\.1"),
        ([(0, 1), (0.5, -0.2), (1, 1)], r"profile point 2 has y=-0\.2: y \(the scale\) must be >= 0"),
        ([(0, 1), (float("nan"), 1), (1, 1)], r"profile point 2 is not a finite number"),
        ([(0, 1), (0.5, float("inf"))], r"profile point 2 is not a finite number"),
        ([(0, 1), (0.5, 1), (0.5, 1), (1, 1)], r"profile points 2 and 3 are the same point"),
        ([(0, 1)], r"at least 2 points, got 1"),
        ([], r"at least 2 points|pairs of numbers"),
        ([(0, "a"), (1, 1)], r"pairs of numbers"),
        ([(0,), (1,)], r"pairs of numbers"),
    ],
    ids=["x>1", "x<0", "y<0", "nan", "inf", "duplicate", "one-point", "no-point", "text", "single-column"],
)
def test_points_profile_rejects_bad_points(points, message):
    """Every rule broken by the points themselves is a ProfileError (an InputError) naming
    the point (1-based) and what to do."""
    with pytest.raises(ProfileError, match=message):
        PointsProfile(points)
    with pytest.raises(InputError):
        PointsProfile(points)


class _NaNLaw(ProfileLaw):
    """A law that is undefined in the middle (a real subclass, not a mock)."""

    def evaluate(self, p):
        p = np.atleast_1d(np.asarray(p, float))
        y = np.where(np.abs(p - 0.5) < 0.01, np.nan, 1.0)
        return p.copy(), y


def test_check_rejects_non_finite_law():
    with pytest.raises(ProfileError, match="not a finite curve"):
        _NaNLaw().check()


def test_check_names_the_law():
    """The name passed to check() appears in the message (e.g. 'second profile')."""
    law = CurveProfile([nurbs_line([0, 1], [1.0, -0.5])])
    with pytest.raises(ProfileError, match=r"the second profile must keep y >= 0.*y=-0\.5 at p=1 "):
        law.check("second profile")


# --------------------------------------------------------------------------- CurveProfile


def test_curve_profile_is_oriented_from_smaller_x():
    """Two lines given from x=1 to x=0 are reversed: the profile starts at (0, 1); p is the
    normalised arc length; the vertex is a break at its arc-length fraction."""
    a = nurbs_line([1.0, 0.5], [0.5, 1.0])  # length sqrt(0.5)
    b = nurbs_line([0.5, 1.0], [0.0, 1.0])  # length 0.5
    law = CurveProfile([a, b])
    total = 0.5 + math.sqrt(0.5)
    assert len(law.breaks) == 1
    assert law.breaks[0] == pytest.approx(0.5 / total, rel=1e-12)
    x, y = law.evaluate(np.array([0.0, law.breaks[0], 1.0]))
    np.testing.assert_allclose(np.c_[x, y], [[0, 1], [0.5, 1], [1, 0.5]], atol=1e-12)
    # arc length parametrisation: on the first (flat) run x = p * total
    p = np.linspace(0, law.breaks[0], 9)
    np.testing.assert_allclose(law.evaluate(p)[0], p * total, atol=1e-12)
    law.check()


def test_curve_profile_keeps_a_well_oriented_curve():
    """A curve already running towards larger x is not reversed; 3D curves drop z."""
    law = CurveProfile([Nurbs(1, [0, 0, 1, 1], [[0.0, 0.2, 5.0], [1.0, 0.8, 5.0]])])
    x, y = law.evaluate(np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(x, [0, 0.5, 1], atol=1e-13)
    np.testing.assert_allclose(y, [0.2, 0.5, 0.8], atol=1e-13)
    assert law.breaks == ()


def test_curve_profile_out_of_range_is_caught_by_check():
    """A sketched profile that runs past x = 1: check() raises, reporting x=1.5 at p=1."""
    law = CurveProfile([nurbs_line([0, 1], [1.5, 1])])
    with pytest.raises(ProfileError, match=r"x=1\.5 at p=1; move the profile at least 0\.5 inside"):
        law.check()


# --------------------------------------------------------------------------- twist


@pytest.mark.parametrize("degrees", [0.0, 90.0, -270.0, 720.0])
def test_linear_twist(degrees):
    """O(q) = radians(degrees) * q: LinearTwist(90) is pi/2 at q = 1."""
    law = LinearTwist(degrees)
    q = np.linspace(0, 1, 9)
    np.testing.assert_allclose(law.evaluate(q), math.radians(degrees) * q, rtol=1e-15, atol=1e-15)
    assert law.total_range == pytest.approx(abs(math.radians(degrees)))


def test_linear_twist_90_is_half_pi():
    assert LinearTwist(90).evaluate(1.0)[0] == pytest.approx(math.pi / 2, rel=1e-15)


def test_linear_twist_rejects_non_finite():
    with pytest.raises(ProfileError, match="finite number of degrees"):
        LinearTwist(float("nan"))


@pytest.mark.parametrize("n", [2, 3, 4, 7])
def test_points_twist_interpolates_its_points(n):
    """The twist through (x, degrees) passes through every point (in radians), is constant
    outside [x_0, x_last] and its total range is the spread of the angles."""
    rng = np.random.default_rng(n)
    x = np.sort(rng.uniform(0.05, 0.95, n))
    x[0], x[-1] = 0.1, 0.9
    deg = rng.uniform(-180, 180, n)
    law = PointsTwist(np.c_[x, deg])
    np.testing.assert_allclose(law.evaluate(x), np.radians(deg), atol=1e-12)
    np.testing.assert_allclose(law.evaluate(np.array([0.0, 0.05])), [math.radians(deg[0])] * 2, atol=1e-12)
    np.testing.assert_allclose(law.evaluate(np.array([0.95, 1.0])), [math.radians(deg[-1])] * 2, atol=1e-12)
    assert law.total_range == pytest.approx(math.radians(deg.max() - deg.min()))


def test_points_twist_reproduces_a_linear_law():
    """Points on a line give the linear twist (cubic interpolation reproduces lines)."""
    x = np.array([0.0, 0.2, 0.5, 0.9, 1.0])
    law = PointsTwist(np.c_[x, 90 * x])
    q = np.linspace(0, 1, 41)
    np.testing.assert_allclose(law.evaluate(q), LinearTwist(90).evaluate(q), atol=1e-12)


@pytest.mark.parametrize(
    "points", [[(0, 0), (0.5, 10), (0.5, 20)], [(0, 0), (0.6, 10), (0.4, 20), (1, 0)]], ids=["repeated", "backwards"]
)
def test_points_twist_needs_increasing_x(points):
    """Non-increasing x: ProfileError saying x must increase, naming the offending point."""
    with pytest.raises(ProfileError, match=r"twist points must have increasing x.*point 3 has x="):
        PointsTwist(points)


@pytest.mark.parametrize(
    "points, message",
    [
        ([(0, 0)], "at least 2 points"),
        ([(0, 0), (1.5, 10)], r"twist point 2 has x=1\.5: x must be within 0\.\.1"),
        ([(0, 0), (float("nan"), 10)], "twist point 2 is not a finite number"),
    ],
)
def test_points_twist_rejects_bad_points(points, message):
    with pytest.raises(ProfileError, match=message):
        PointsTwist(points)


def test_a_part_of_a_profile_is_the_profile_over_that_stretch():
    """PartProfile (a branch's cone between its limit sections): at every p' its point, put back
    on the whole branch (x = a + x' (b - a)), is the whole profile's point at that x; it runs the
    whole stretch (x' from 0 to 1); reversed, it is the profile of the branch drawn backwards."""
    from GenCone.core.laws import PartProfile, PointsProfile

    whole = PointsProfile([(0, 1.0), (0.3, 0.8), (0.7, 0.9), (1, 0.4)])
    a, b = 0.15, 0.8
    part = PartProfile(whole, a, b)
    p = np.linspace(0, 1, 201)
    x, y = part.evaluate(p)
    assert abs(x[0]) < 1e-12 and abs(x[-1] - 1) < 1e-12 and np.all(np.diff(x) > 0)
    q = np.linspace(0, 1, 20001)
    wx, wy = whole.evaluate(q)
    np.testing.assert_allclose(y, np.interp(a + x * (b - a), wx, wy), atol=1e-6)
    back = PartProfile(whole, 1 - b, 1 - a, reverse=True)
    xb, yb = back.evaluate(p)
    np.testing.assert_allclose(yb[::-1], y, atol=1e-9)
    np.testing.assert_allclose(1 - xb[::-1], x, atol=1e-9)
    assert abs(PartProfile(whole, 0, 1).largest(0.5, 1.0) - float(np.max(wy[wx >= 0.5]))) < 1e-3


def test_a_branch_profile_must_go_forward():
    from GenCone.core.errors import ProfileError
    from GenCone.core.laws import PartProfile, PointsProfile

    with pytest.raises(ProfileError, match="must go forward along its branch.*turning back"):
        PartProfile(PointsProfile([(0, 1), (0.7, 1), (0.5, 0.8), (1, 0.5)]), 0.1, 0.9)
    with pytest.raises(ProfileError, match="x rising from 0 to 1 \\(from x=0.2"):
        PartProfile(PointsProfile([(0.2, 1), (1, 0.5)]), 0.1, 0.9)


def test_a_part_of_a_twist_is_the_twist_over_that_stretch():
    from GenCone.core.laws import LinearTwist, PartTwist, PointsTwist

    law = PointsTwist([(0, 0), (0.5, 40), (1, 90)])
    part = PartTwist(law, 0.2, 0.7)
    q = np.linspace(0, 1, 11)
    np.testing.assert_allclose(part.evaluate(q), law.evaluate(0.2 + 0.5 * q), atol=1e-15)
    back = PartTwist(LinearTwist(90), 0.3, 1.0, reverse=True)  # the branch run from its far end
    np.testing.assert_allclose(back.evaluate(q), -np.radians(90) * (1 - (0.3 + 0.7 * q)), atol=1e-15)


class _Counted:
    """A law that counts the evaluations asked of it."""

    def __init__(self, law):
        self.law, self.calls = law, 0

    def evaluate(self, p):
        self.calls += 1
        return self.law.evaluate(p)


@pytest.mark.parametrize("seed", range(6))
def test_matched_profile_inversion_is_exact_and_fast(seed):
    """MatchedProfile reads the other profile where its x is the main one's: x(p) = x solved on
    each monotone piece (turning points included) to rounding, as a plain bisection of 60 steps
    would (the reference, written here), in at most 10 rounds of evaluations where the bisection
    takes 55 (the table's 65 samples and the bisection every fourth step set that count)."""
    rng = np.random.default_rng(seed)
    xs = np.sort(np.concatenate([[0.0, 1.0], rng.uniform(0.0, 1.0, 6)]))
    law = PointsProfile(list(zip(xs, rng.uniform(0.2, 2.0, len(xs)))))
    cuts = [0.0] + [t for t, _ in laws.turning_points(law)] + [1.0]
    for a, b in zip(cuts[:-1], cuts[1:]):
        xa, xb = law.evaluate(np.array([a, b]))[0]
        target = rng.uniform(min(xa, xb) - 0.01, max(xa, xb) + 0.01, 400)
        counted = _Counted(law)
        p = MatchedProfile._solve(counted, a, b, target)
        assert counted.calls <= 11  # (the table, then at most 10 rounds here)
        lo, hi = np.full(len(target), a), np.full(len(target), b)
        rising = xb >= xa
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            below = (law.evaluate(mid)[0] < target) == rising
            lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
        ref = 0.5 * (lo + hi)
        x_p = law.evaluate(p)[0]
        assert np.all(np.abs(x_p - np.clip(target, min(xa, xb), max(xa, xb))) < 2e-15)
        h = 1e-6
        slope = np.abs(law.evaluate(ref + h)[0] - law.evaluate(ref - h)[0]) / (2 * h)
        steep = slope > 0.05  # (where x is flat, by a turning point, p is only known to sqrt(eps))
        assert np.all(np.abs(p - ref)[steep] < 1e-13)
