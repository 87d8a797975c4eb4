"""The tube certificate (GenCone.core.validity.certificate): it proves cones valid without the
check's rules, so every cone it proves must pass the full check, and it must never prove a cone
whose truth is known to be invalid (closed forms: a bend tighter than the section, helix turns
closer than the tube's diameter, hairpin legs)."""

import math
from dataclasses import replace

import numpy as np
import pytest

from GenCone.core.bspline import Nurbs, spline_interpolation
from GenCone.core.cone import ConeSpec, Section, prepare
from GenCone.core.laws import LinearTwist, OrientationLaw, PointsProfile, ProfileLaw
from GenCone.core.path import Path, nurbs_line
from GenCone.core.validity import TOLERANCES, check_spec
from GenCone.core.validity.certificate import certify

from test_sweep_rules import circle, polygon
from test_validity import arc, helix, helix_turn_distance, offset_circle


def cert(spec, **changed):
    return certify(spec, prepare(spec), float(spec.tolerance), replace(TOLERANCES, **changed))


def path_through(points, degree=3):
    pts = np.asarray(points, dtype=float)
    t = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))]
    knots, poles = spline_interpolation(t, pts, degree)
    return Path([Nurbs(degree, knots, poles)])


# --------------------------------------------------------------------------- proved or not, against the truth


@pytest.mark.parametrize("ratio, proved", [(0.2, True), (0.3, True), (1.0, False), (1.2, False)])
def test_a_bend_tighter_than_the_section_is_never_proved(ratio, proved):
    """A circle of radius r on an arc of radius R = 10 folds from r = R on (the centre of
    curvature): the certificate proves the thin tubes and never r >= R."""
    spec = ConeSpec(Path(arc(10.0, 2.0)), circle(ratio * 10.0))
    assert cert(spec).valid == proved


@pytest.mark.parametrize("radius, proved", [(2.0, True), (2.9, True), (2.9865, False), (3.1, False)])
def test_helix_turns_closer_than_the_diameter_are_never_proved(radius, proved):
    """A tube along a helix (radius 10, pitch 6): turns D = 5.973 mm apart. r = 3.1 (2r > D:
    they overlap) and r = 2.9865 (2 (r + Tolerance) > D: the built surfaces may meet) are never
    proved; r = 2.9 (0.17 mm apart: the far test shortens its intervals until it proves them
    apart) and r = 2 are."""
    path = helix(10.0, 6.0, 2.5)
    assert helix_turn_distance(10.0, 6.0) == pytest.approx(5.973, abs=0.001)
    found = cert(ConeSpec(path, circle(radius)))
    assert found.valid == proved
    if not proved:
        assert "comes back near itself" in found.reason


@pytest.mark.parametrize("legs, proved", [(3.0, False), (4.5, False), (24.0, True)])
def test_hairpin_legs_closer_than_the_diameter_are_never_proved(legs, proved):
    """Up 50 mm, round a half circle, down again ``legs`` mm away: tubes of radius 2 overlap
    at 3 mm, nearly touch at 4.5 (0.5 mm apart, within the far test's slack), and are proved
    apart at 24 (a bend of radius 12: a tighter one is more than the near test proves)."""
    half = legs / 2
    path = Path([nurbs_line([half, 0, 0], [half, 50, 0])] + arc(half, math.pi, centre=(0.0, 50.0))
                + [nurbs_line([-half, 50, 0], [-half, 0, 0])])
    found = cert(ConeSpec(path, circle(2.0), frame_mode="RotationMinimizing"))
    assert found.valid == proved, found.reason


def test_the_section_reach_counts_every_scale():
    """A bulge of the profile (y up to 5 at mid-length) makes the section reach 5 r: the tube
    of r = 1 on an arc of radius 10 is proved, the same with the bulge is not (5 mm is more than
    the near test proves on a bend of 10)."""
    spec = ConeSpec(Path(arc(10.0, 2.0)), circle(1.0))
    assert cert(spec).valid
    bulge = PointsProfile([(0, 1), (0.25, 2.5), (0.5, 5.0), (0.75, 2.5), (1, 1)])
    found = cert(replace(spec, profile=bulge))
    assert not found.valid and found.radius > 5.0
    second = cert(replace(spec, profile2=bulge))
    assert not second.valid and second.radius > 5.0


@pytest.mark.parametrize("make, reason", [
    (lambda s: replace(s, sections=[(1.0, circle(0.8))]), "morphing"),
    (lambda s: replace(s, orientation=OrientationLaw([(0.0, 0.0, 0.0, 0.0), (1.0, 10.0, 0.0, 0.0)])), "orientation"),
    (lambda s: replace(s, frame_mode="Fixed"), "Fixed"),
    (lambda s: replace(s, trajectory=Path(arc(10.0, 2 * math.pi)), profile=PointsProfile([(0, 1), (1, 1.2)])),
     "does not close into a ring"),
    (lambda s: replace(s, trajectory=Path([nurbs_line([0, 0, 0], [10, 0, 0]), nurbs_line([10, 0, 0], [10, 10, 0])])), "corners"),
    (lambda s: replace(s, profile=PointsProfile([(0, 1), (0.7, 1), (0.5, 1), (1, 1)])), "turns back"),
])
def test_what_the_certificate_leaves_to_the_full_check(make, reason):
    spec = ConeSpec(Path(arc(10.0, 2.0)), circle(1.0))
    assert cert(spec).valid
    found = cert(make(spec))
    assert not found.valid and reason in found.reason


@pytest.mark.parametrize("r, proved", [(1.0, True), (3.0, True), (10.0, False), (12.0, False)])
def test_a_torus_is_proved_round_its_loop(r, proved):
    """A circle of radius r round a closed circle of radius 10 (a torus: valid for r < 10, the
    section reaching the axis at r = 10): the thin rings are proved, r >= 10 never."""
    spec = ConeSpec(Path(arc(10.0, 2 * math.pi)), circle(r), frame_mode="RotationMinimizing")
    assert cert(spec).valid == proved


def peanut(waist):
    """A closed planar cubic through 12 points of a peanut-shaped loop whose two lobes come
    ``waist`` mm apart at its waist, far along the loop from each other."""
    t = np.linspace(0.0, 2 * math.pi, 13)[:-1]
    x = 30 * np.cos(t)
    y = (0.5 * waist + 12 * (1 + np.cos(2 * t))) * np.sin(t)
    pts = np.stack([x, y, np.zeros_like(t)], axis=1)
    knots, poles = spline_interpolation(np.arange(13.0), pts, 3, periodic=True)
    return Path([Nurbs(3, knots, poles, periodic=True)])


@pytest.mark.parametrize("waist, proved", [(3.0, False), (30.0, True)])
def test_a_loop_pinched_at_its_waist_is_never_proved(waist, proved):
    """Round a peanut-shaped loop whose lobes pass ``waist`` mm apart: tubes of radius 2
    overlap at a waist of 3 mm (far along the loop: the far test, across the closing point's
    wrap), and are proved at 30."""
    path = peanut(waist)
    gap = float(np.min(np.linalg.norm(path.point(np.linspace(0, path.length, 4001))[:, None, :2]
                                      - np.array([[0.0, 0.0]]), axis=2)))
    assert gap == pytest.approx(0.5 * waist, rel=0.2)  # the loop passes the origin on either side
    found = cert(ConeSpec(path, circle(2.0), frame_mode="RotationMinimizing"))
    assert found.valid == proved, found.reason


def random_cone(rng):
    """A random smooth cone in the certificate's scope: a cubic through 5-9 points of a random
    walk (steps of 10-40 mm), a circle, offset circle or polygon of 0.2-3 mm, a constant or
    rising points profile, a twist, any of three frames."""
    n = int(rng.integers(5, 10))
    steps = rng.normal(size=(n - 1, 3)) * rng.uniform(10, 40)
    pts = np.vstack([[0, 0, 0], np.cumsum(steps, axis=0)])
    path = path_through(pts)
    r = float(rng.uniform(0.2, 3.0))
    kind = int(rng.integers(3))
    section = (circle(r) if kind == 0 else offset_circle(r, 0.3 * r, -0.2 * r) if kind == 1
               else polygon([(r, 0), (0, 0.7 * r), (-r, 0.2 * r), (-0.5 * r, -0.8 * r)]))
    spec = ConeSpec(path, section, frame_mode=str(rng.choice(["Frenet", "RotationMinimizing", "UpVector"])),
                    twist=LinearTwist(float(rng.uniform(-180, 180))), up_vector=(0.3, 0.4, 0.866))
    if rng.random() < 0.5:
        xs = np.array([0.25, 0.5, 0.75]) + rng.uniform(-0.05, 0.05, 3)
        spec = replace(spec, profile=PointsProfile([(0, 1)] + [(x, rng.uniform(0.6, 1.4)) for x in xs] + [(1, 1)]))
    return spec


def test_every_proved_cone_passes_the_full_check():
    """120 random cones: each one the certificate proves, the check's own rules (run without
    the certificate) find valid too; and the certificate proves a good share of them."""
    rng = np.random.default_rng(16)
    proved = refused_by_rules = 0
    for _ in range(120):
        spec = random_cone(rng)
        try:
            found = cert(spec)
        except Exception as err:  # noqa: BLE001 - inputs the generator got wrong: the input rules' business
            assert check_spec(spec) and check_spec(spec)[0].rule == "input", err
            continue
        if found.valid:
            proved += 1
            rules = check_spec(spec, certificate=False)
            refused_by_rules += bool(rules)
            assert rules == [], (found, rules)
    assert proved >= 20 and refused_by_rules == 0


def test_the_check_uses_the_certificate():
    """A proved cone: check_spec returns at once what the rules would have (nothing)."""
    spec = ConeSpec(helix(15.0, 15.0, 2.0), circle(2.5))
    assert cert(spec).valid
    assert check_spec(spec) == [] == check_spec(spec, certificate=False)


# --------------------------------------------------------------------------- the tuned constants, pinned
# Each constant moved by 10 % either way flips the answer on a case just inside its threshold
# (the boundary found by bisection with the defaults): the certificate is sensitive to each, so
# none can drift unnoticed.


def boundary(make, lo, hi, **changed):
    """The largest value in [lo, hi] that ``make`` turns into a proved cone (bisection)."""
    assert cert(make(lo), **changed).valid and not cert(make(hi), **changed).valid
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if cert(make(mid), **changed).valid else (lo, mid)
    return lo


def on_arc(r):
    return ConeSpec(Path(arc(10.0, 2.0)), circle(r))


def test_the_curvature_safety_pinned():
    """On an arc of radius 10 the near test decides: the largest proved radius (4.05 mm) moves
    by more than 3 % when the curvature's safety factor moves by 10 %."""
    r = boundary(on_arc, 1.0, 9.0)
    assert 3.5 < r < 4.5
    value = TOLERANCES.cert_curvature_safety
    assert cert(on_arc(0.97 * r)).valid and not cert(on_arc(0.97 * r), cert_curvature_safety=1.1 * value).valid
    assert not cert(on_arc(1.03 * r)).valid and cert(on_arc(1.03 * r), cert_curvature_safety=0.9 * value).valid


def test_the_window_pinned_by_the_near_test():
    """The same boundary moves in by more than 3 % when the window grows by 10 % (the near test
    covers more of the bend; shortened, the far test fails: below)."""
    r = boundary(on_arc, 1.0, 9.0)
    assert cert(on_arc(0.97 * r)).valid
    assert not cert(on_arc(0.97 * r), cert_window=1.1 * TOLERANCES.cert_window).valid


def test_the_window_leaves_the_far_test_room_on_a_line():
    """On a straight line the far test passes with the default window, and fails with it 10 %
    shorter: pairs of intervals nearer than the far test's distance would be measured."""
    spec = ConeSpec(Path([nurbs_line([0, 0, 0], [100, 0, 0])]), circle(2.0))
    assert cert(spec).valid
    found = cert(spec, cert_window=0.9 * TOLERANCES.cert_window)
    assert not found.valid and "comes back near itself" in found.reason


def test_the_step_pinned():
    """On the helix of radius 10 and pitch 6 (turns 5.973 mm apart) the far test's first round
    proves tubes up to r = 2.65 mm, where D = h + 2 (r + Tol) with h = cert_step (r + Tol):
    just inside that the default proves it in one round of ceil(L / h) intervals, 10 % coarser
    needs a second round of shorter ones; just outside, the default needs the second round and
    10 % finer proves it in one."""
    path = helix(10.0, 6.0, 2.5)
    make = lambda r: ConeSpec(path, circle(r))  # noqa: E731

    def rounds(r, step):
        found = cert(make(r), cert_step=step)
        assert found.valid
        first = math.ceil(path.length / (step * (r + 1e-3)))
        return 1 if found.intervals == first else 2

    bound = 5.973 / (2 + TOLERANCES.cert_step) - 1e-3  # D = (2 + step) (r + Tol), touch aside
    step = TOLERANCES.cert_step
    assert rounds(0.996 * bound, step) == 1 and rounds(0.996 * bound, 1.1 * step) == 2
    assert rounds(1.004 * bound, step) == 2 and rounds(1.004 * bound, 0.9 * step) == 1


class WaveProfile(ProfileLaw):
    """x(p) = p + a sin(2 pi p) / (2 pi), y = 1: x' = 1 + a cos(2 pi p) >= 1 - a."""

    def __init__(self, a):
        self.a = a

    def evaluate(self, p):
        p = np.atleast_1d(np.asarray(p, dtype=float))
        return p + self.a * np.sin(2 * np.pi * p) / (2 * np.pi), np.ones_like(p)


@pytest.mark.parametrize("least, proved", [(0.0475, False), (0.0525, True)])
def test_the_pace_pinned(least, proved):
    """A profile whose pace x'(p) falls to 0.95 or 1.05 of cert_pace (of its mean, 1)."""
    spec = ConeSpec(Path(arc(10.0, 2.0)), circle(1.0), profile=WaveProfile(1.0 - least))
    assert cert(spec).valid == proved
    moved = TOLERANCES.cert_pace * (0.9 if not proved else 1.1)
    assert cert(spec, cert_pace=moved).valid == (not proved)


def test_the_block_grid_finds_every_close_pair():
    """The far test's grid of block centres (broadphase.near_pairs, a grid past _NEAR_ALL
    points, which the trajectory's crossing rule uses too) keeps every pair within the
    distance that brute force finds (2000 random points)."""
    from GenCone.core.validity.broadphase import _NEAR_ALL, near_pairs

    rng = np.random.default_rng(3)
    pts = rng.uniform(0.0, 10.0, (2000, 3))
    assert len(pts) > _NEAR_ALL
    i, j = near_pairs(pts, 0.7)
    got = set(zip(i.tolist(), j.tolist()))
    d = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
    want = {(a, b) for a, b in zip(*np.nonzero(d <= 0.7)) if a <= b}
    assert want <= got


@pytest.mark.parametrize("radius, proved", [(2.0, True), (3.1, False)])
def test_a_long_coil_s_turns_are_found_on_the_grid(radius, proved):
    """A 40-turn helix (radius 10, pitch 6): over 256 blocks, so the block pairs come from the
    grid; r = 3.1 overlaps the next turn all along, r = 2 is proved."""
    from GenCone.core.validity.broadphase import _NEAR_ALL

    found = cert(ConeSpec(helix(10.0, 6.0, 40, per_turn=12), circle(radius)))
    assert found.valid == proved
    assert found.intervals / 10 > _NEAR_ALL
