"""Rays against the exact cone (GenCone.core.raycast, thesis V), judged by closed forms: a
cylinder and a frustum (the quadrics of a ray and a round tube or cone about the z axis, with
their planar caps), a torus (the quartic of a ray and a ring, solved by numpy's polynomial roots)
and a square bar (the slab method on its box). Hits agree with them to 1e-9 mm, and so do the
normals (the closed forms' gradients)."""

import math

import numpy as np
import pytest

from GenCone.core.bspline import Nurbs
from GenCone.core.cone import ConeSpec, Section
from GenCone.core.errors import InputError
from GenCone.core.laws import PointsProfile
from GenCone.core.path import Path, nurbs_line
from GenCone.core.raycast import intersect

W = math.sqrt(0.5)


def circle(radius):
    sq = np.array([[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0]], float)
    knots = np.array([0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4], float) * np.pi / 2
    return Nurbs(2, knots, np.c_[radius * sq, np.zeros(9)], [1, W, 1, W, 1, W, 1, W, 1])


def square(side):
    h = side / 2
    c = [[h, -h, 0], [h, h, 0], [-h, h, 0], [-h, -h, 0], [h, -h, 0]]
    return [nurbs_line(c[i], c[i + 1]) for i in range(4)]


def rays(count, seed, box=6.0, target=2.0, height=(0.0, 10.0)):
    """Rays from points on a sphere-ish shell aimed at random points near the cone."""
    rng = np.random.default_rng(seed)
    origins = rng.normal(size=(count, 3))
    origins = box * 3 * origins / np.linalg.norm(origins, axis=1)[:, None]
    origins[:, 2] += 0.5 * sum(height)
    aims = np.c_[rng.uniform(-target, target, (count, 2)), rng.uniform(*height, count)]
    return origins, aims - origins


def frustum_hits(o, d, r0, r1, length, caps=True):
    """Closed-form hits (distance, normal) of one unit ray with the solid frustum r(z) = r0 +
    (r1 - r0) z / L, 0 <= z <= L, about the z axis."""
    k = (r1 - r0) / length
    # x^2 + y^2 = (r0 + k z)^2 along o + t d
    a = d[0] ** 2 + d[1] ** 2 - (k * d[2]) ** 2
    b = 2 * (o[0] * d[0] + o[1] * d[1] - (r0 + k * o[2]) * k * d[2])
    c = o[0] ** 2 + o[1] ** 2 - (r0 + k * o[2]) ** 2
    out = []
    for t in np.roots([a, b, c]):
        if abs(t.imag) > 1e-12 or t.real < 0:
            continue
        t = t.real
        x = o + t * d
        if 0 <= x[2] <= length and r0 + k * x[2] > 0:
            g = np.array([2 * x[0], 2 * x[1], -2 * (r0 + k * x[2]) * k])
            out.append((t, g / np.linalg.norm(g)))
    if caps:
        for z, r, n in ((0.0, r0, [0, 0, -1.0]), (length, r1, [0, 0, 1.0])):
            if abs(d[2]) > 1e-15:
                t = (z - o[2]) / d[2]
                x = o + t * d
                if t >= 0 and x[0] ** 2 + x[1] ** 2 < r * r:
                    out.append((t, np.array(n)))
    return sorted(out, key=lambda h: h[0])


def compare(hits, expected, count, tol=1e-9):
    worst, worst_n, total = 0.0, 0.0, 0
    for k in range(count):
        at = np.flatnonzero(hits.ray == k)
        want = expected[k]
        assert len(at) == len(want), "ray %d: %d hits, %d expected (%s vs %s)" % (
            k, len(at), len(want), hits.distance[at], [w[0] for w in want])
        for j, (t, n) in zip(at, want):
            worst = max(worst, abs(hits.distance[j] - t))
            worst_n = max(worst_n, float(np.linalg.norm(hits.normal[j] - n)))
        total += len(at)
    assert worst < tol and worst_n < max(1e-7, tol), (worst, worst_n)
    return worst, worst_n, total


def line_spec(section, profile=None, length=10.0, solid=True):
    kwargs = {} if profile is None else {"profile": profile}
    return ConeSpec(Path([nurbs_line([0, 0, 0], [0, 0, length])]), Section.from_curves(section), solid=solid, **kwargs)


def test_cylinder_hits_are_the_quadrics_roots():
    """(4500 rays: more than one block of BLOCK, whose hits keep their rays' indices)"""
    spec = line_spec([circle(2.0)])
    o, d = rays(4500, 1)
    d /= np.linalg.norm(d, axis=1)[:, None]
    hits = intersect(spec, o, d)
    worst, worst_n, total = compare(hits, [frustum_hits(o[k], d[k], 2.0, 2.0, 10.0) for k in range(len(o))], len(o))
    assert total > 4500  # most rays go through: two hits each
    assert len(intersect(spec, np.zeros((0, 3)), np.zeros((0, 3))).ray) == 0
    print("cylinder: %d hits, distance error %.2g mm, normal %.2g" % (total, worst, worst_n))


def test_frustum_hits_are_the_quadrics_roots():
    spec = line_spec([circle(2.0)], PointsProfile([(0, 1.0), (1, 0.5)]))
    o, d = rays(400, 2)
    d /= np.linalg.norm(d, axis=1)[:, None]
    hits = intersect(spec, o, d)
    worst, worst_n, total = compare(hits, [frustum_hits(o[k], d[k], 2.0, 1.0, 10.0) for k in range(len(o))], len(o))
    print("frustum: %d hits, distance error %.2g mm, normal %.2g" % (total, worst, worst_n))


def test_rays_across_a_straight_tube_lie_in_one_section_plane():
    """A ray square to the axis runs along every section plane (R_F undefined): the thesis'
    special case, the line in the one plane that holds it."""
    spec = line_spec([circle(2.0)])
    o = np.array([[-10.0, 0.5, 3.0], [-10.0, 2.5, 3.0], [0.3, -8.0, 7.25]])
    d = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    hits = intersect(spec, o, d)
    assert hits.of(1) == []
    for k in (0, 2):
        want = frustum_hits(o[k], d[k], 2.0, 2.0, 10.0)
        got = hits.of(k)
        assert len(got) == 2 and all(abs(g[0] - w[0]) < 1e-9 for g, w in zip(got, want))


def torus_hits(o, d, big, small):
    """Hits (distance, normal) of a unit ray with the torus of spine circle radius ``big`` in the
    xy plane and tube radius ``small``: (|x|^2 + R^2 - r^2)^2 = 4 R^2 (x^2 + y^2)."""
    od, oo = o @ d, o @ o
    k = oo + big ** 2 - small ** 2
    # (t^2 + 2 od t + k)^2 - 4 R^2 ((ox + t dx)^2 + (oy + t dy)^2)
    quartic = np.polynomial.polynomial.polypow([k, 2 * od, 1.0], 2)
    planar = 4 * big ** 2 * np.array([o[0] ** 2 + o[1] ** 2, 2 * (o[0] * d[0] + o[1] * d[1]), d[0] ** 2 + d[1] ** 2])
    quartic[:3] -= planar
    out = []
    for t in np.roots(quartic[::-1]):
        if abs(t.imag) > 1e-7 or t.real < 0:
            continue
        t = t.real
        for _ in range(3):  # polish the root on the quartic itself
            f = np.polynomial.polynomial.polyval(t, quartic)
            df = np.polynomial.polynomial.polyval(t, np.polynomial.polynomial.polyder(quartic))
            t -= f / df
        x = o + t * d
        rho = math.hypot(x[0], x[1])
        spine = np.array([x[0] * big / rho, x[1] * big / rho, 0.0])
        out.append((t, (x - spine) / np.linalg.norm(x - spine)))
    out.sort(key=lambda h: h[0])
    merged = []
    for h in out:  # a double root (a ray tangent to the torus) once
        if not merged or abs(h[0] - merged[-1][0]) > 1e-6:
            merged.append(h)
    return merged


def ring_path(radius):
    knots = np.array([0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4], float) * np.pi / 2
    sq = np.array([[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0]], float)
    return Path([Nurbs(2, knots, np.c_[radius * sq, np.zeros(9)], [1, W, 1, W, 1, W, 1, W, 1])])


@pytest.mark.parametrize("frame", ["Frenet", "RotationMinimizing"])
def test_torus_hits_are_the_quartics_roots(frame):
    spec = ConeSpec(ring_path(6.0), Section.from_curves([circle(1.5)]), frame_mode=frame)
    o, d = rays(300, 3, box=8.0, target=7.0, height=(-1.5, 1.5))
    d /= np.linalg.norm(d, axis=1)[:, None]
    expected = [torus_hits(o[k], d[k], 6.0, 1.5) for k in range(len(o))]
    # rays that graze the torus (a double root) are left out: their count is ill-posed
    clear = [k for k in range(len(o)) if all(abs(np.dot(n, d[k])) > 1e-3 for _, n in expected[k])]
    hits = intersect(spec, o[clear], d[clear])
    worst, worst_n, total = compare(hits, [expected[k] for k in clear], len(clear))
    assert total > 300
    print("torus (%s): %d hits, distance error %.2g mm, normal %.2g" % (frame, total, worst, worst_n))


def test_square_bar_hits_are_the_slab_methods():
    spec = line_spec(square(3.0))
    o, d = rays(300, 4)
    d /= np.linalg.norm(d, axis=1)[:, None]
    hits = intersect(spec, o, d)
    lo, hi = np.array([-1.5, -1.5, 0.0]), np.array([1.5, 1.5, 10.0])
    for k in range(len(o)):
        with np.errstate(divide="ignore"):
            t0, t1 = (lo - o[k]) / d[k], (hi - o[k]) / d[k]
        near, far = np.max(np.minimum(t0, t1)), np.min(np.maximum(t0, t1))
        got = hits.distance[hits.ray == k]
        if near < far and far > 0:
            assert len(got) == 2 and abs(got[0] - near) < 1e-9 and abs(got[1] - far) < 1e-9
        else:
            assert len(got) == 0


def test_bad_rays_and_cones_not_covered_yet_are_refused_by_name():
    spec = line_spec([circle(2.0)])
    with pytest.raises(InputError, match="zero or non-finite direction"):
        intersect(spec, [0, 0, 0], [0, 0, 0])
    with pytest.raises(InputError, match="as many origins as directions"):
        intersect(spec, [[0, 0, 0], [1, 1, 1]], [[1, 0, 0]])
    bent = Section.from_curves([Nurbs(2, [0, 0, 0, 1, 1, 1], [[2, 0, 0], [0, 3, 1], [-2, 0, 0]]),
                                nurbs_line([-2, 0, 0], [2, 0, 0])])
    with pytest.raises(InputError, match="non-planar section"):
        intersect(ConeSpec(spec.trajectory, bent), [0, 0, -5], [0, 0, 1])


def test_a_third_profile_changes_nothing_on_a_planar_section():
    """Even a third profile of 0 (the placement's z column vanishes): the planes are the same."""
    from GenCone.core.laws import PointsProfile as P

    plain = line_spec([circle(2.0)])
    flat = ConeSpec(plain.trajectory, plain.section, profile3=P([(0, 0.0), (1, 0.0)]))
    o, d = rays(200, 6)
    d /= np.linalg.norm(d, axis=1)[:, None]
    a, b = intersect(plain, o, d), intersect(flat, o, d)
    assert np.array_equal(a.ray, b.ray) and np.max(np.abs(a.distance - b.distance)) < 1e-12


def test_a_morph_from_a_circle_to_a_smaller_one_is_the_frustum_between_them():
    """Thesis III.2.3.2.1's morph of two concentric circles scales the pole vectors linearly:
    the cone is the frustum r(z) = 2 - z / 10, within the morph plan's own error (the circles'
    polynomial pieces, here 1e-7)."""
    spec = ConeSpec(Path([nurbs_line([0, 0, 0], [0, 0, 10])]), Section.from_curves([circle(2.0)]),
                    sections=[(1.0, Section.from_curves([circle(1.0)]))], tolerance=1e-7)
    o, d = rays(300, 5)
    d /= np.linalg.norm(d, axis=1)[:, None]
    hits = intersect(spec, o, d)
    expected = [frustum_hits(o[k], d[k], 2.0, 1.0, 10.0) for k in range(len(o))]
    # (the ray meets the cone at a slant: the distance along it grows by 1 / sin of its angle)
    clear = [k for k in range(len(o)) if all(abs(np.dot(n, d[k])) > 0.05 for _, n in expected[k])]
    sub = intersect(spec, o[clear], d[clear])
    worst, worst_n, total = compare(sub, [expected[k] for k in clear], len(clear), tol=2e-6 / 0.05)
    assert total > 300 and len(hits.ray) >= total
    print("morph: %d hits, distance error %.2g mm, normal %.2g" % (total, worst, worst_n))


def test_a_back_and_forth_profile_is_hit_on_both_of_its_walls():
    """A vase-like profile that goes up to the rim and back down inside (thesis V.4's case of a
    profile that is not monotone, which GenCone needs no split for: it marches along p). Judged
    by brute force on the profile law itself: the roots in p of |ray(z(p)) - axis| - r y(p),
    bracketed on 20 000 samples and bisected, plus the two caps."""
    profile = PointsProfile([(0.0, 1.0), (0.5, 1.3), (1.0, 1.1), (0.7, 0.8), (0.3, 0.6)])
    spec = line_spec([circle(2.0)], profile)
    rng = np.random.default_rng(8)
    o = np.c_[rng.uniform(-12, 12, (150, 2)), rng.uniform(-3, 13, 150)]
    aim = np.c_[rng.uniform(-2, 2, (150, 2)), rng.uniform(0, 10, 150)]
    d = aim - o
    d /= np.linalg.norm(d, axis=1)[:, None]
    hits = intersect(spec, o, d)
    ps = np.linspace(0, 1, 20001)

    def f(k, p):
        x, y = profile.evaluate(p)
        x = np.clip(x, 0.0, 1.0)  # (GenCone's sections stay on the trajectory where x overshoots it)
        t = (10.0 * x - o[k, 2]) / d[k, 2]
        q = o[k] + t[:, None] * d[k]
        return np.hypot(q[:, 0], q[:, 1]) - 2.0 * y, t

    checked = 0
    for k in range(len(o)):
        values, ts = f(k, ps)
        want = []
        for i in np.flatnonzero(np.sign(values[:-1]) != np.sign(values[1:])):
            a, b = ps[i], ps[i + 1]
            for _ in range(60):
                m = 0.5 * (a + b)
                if np.sign(f(k, np.array([m]))[0][0]) == np.sign(values[i]):
                    a = m
                else:
                    b = m
            t = f(k, np.array([a]))[1][0]
            if t > 0:
                want.append(t)
        for pc in (0.0, 1.0):  # the caps: the plane z(pc), inside r y(pc)
            x, y = profile.evaluate(np.array([pc]))
            t = (10.0 * x[0] - o[k, 2]) / d[k, 2]
            q = o[k] + t * d[k]
            if t > 0 and math.hypot(q[0], q[1]) < 2.0 * y[0]:
                want.append(t)
        want.sort()
        got = hits.distance[hits.ray == k]
        assert len(got) == len(want), (k, got, want)
        if want:
            assert np.max(np.abs(got - np.array(want))) < 1e-8, (k, got, want)
            checked += len(want)
    assert checked > 200
