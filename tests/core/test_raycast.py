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
from GenCone.core.errors import InputError, NonPlanarSectionError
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


@pytest.mark.parametrize("frame", ["Frenet", "RotationMinimizing", "UpVector"])
def test_torus_hits_are_the_quartics_roots(frame):
    """(UpVector with the ring's axis as up: the same frames as Frenet's on a planar circle)"""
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
    with pytest.raises(NonPlanarSectionError, match="third profile"):  # the cone's own rule, named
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


# --------------------------------------------------------------------------- non-planar sections


SKEW = np.array([[2, -2, 0], [2, 2, 0.5], [-2, 2, 0], [-2, -2, 0.5]], float)


def _triangle_hit(o, d, p0, p1, p2):
    e1, e2 = p1 - p0, p2 - p0
    pv = np.cross(d, e2)
    det = e1 @ pv
    if abs(det) < 1e-14:
        return None
    tv = o - p0
    u = tv @ pv / det
    q = np.cross(tv, e1)
    w = d @ q / det
    t = e2 @ q / det
    if u >= 0 and w >= 0 and u + w <= 1 and t >= 0:
        n = np.cross(e1, e2)
        return t, n / np.linalg.norm(n)
    return None


def skew_prism_hits(o, d, length, a3, b3):
    """Closed-form hits of one unit ray with the square of corners SKEW (heights 0, 0.5, 0, 0.5:
    not planar) swept straight up the z axis over ``length`` with the third profile a3 + b3 p
    scaling its heights: each side is the vertical plane over a square's edge, where the point
    at share s along the edge and height z is on the cone at p = (z - a3 h(s)) / (length + b3
    h(s)) (0 <= p <= 1); the ends are GenCone's ruled caps of a 3D section, here triangles from
    the placed corners' centre to each edge."""
    out = []
    for i in range(4):
        a, b = SKEW[i], SKEW[(i + 1) % 4]
        e = b[:2] - a[:2]
        normal = np.array([e[1], -e[0], 0.0]) / np.linalg.norm(e)  # outward: the square runs ccw
        den = d[:2] @ normal[:2]
        if abs(den) < 1e-14:
            continue
        t = (a[:2] - o[:2]) @ normal[:2] / den
        x = o + t * d
        s = (x[:2] - a[:2]) @ e / (e @ e)
        if t < 0 or not 0 <= s <= 1:
            continue
        h = a[2] + s * (b[2] - a[2])
        if 0 <= (x[2] - a3 * h) / (length + b3 * h) <= 1:
            out.append((t, normal))
    for pc, up in ((0.0, -1.0), (1.0, 1.0)):
        corners = SKEW.copy()
        corners[:, 2] = corners[:, 2] * (a3 + b3 * pc) + length * pc
        centre = corners.mean(axis=0)
        for i in range(4):
            hit = _triangle_hit(o, d, centre, corners[i], corners[(i + 1) % 4])
            if hit:
                t, n = hit
                out.append((t, n if n[2] * up > 0 else -n))
    return sorted(out, key=lambda h: h[0])


def test_a_non_planar_section_with_a_third_profile_is_cast_exactly():
    """A square whose corners are at two heights (a 3D section) swept with a third profile
    shrinking its heights to half: its sides are vertical planes cut by the swept heights, its
    ends GenCone's ruled caps; hits, their number and normals agree with the closed forms."""
    length, a3, b3 = 10.0, 1.0, -0.5
    section = Section.from_curves([nurbs_line(SKEW[i], SKEW[(i + 1) % 4]) for i in range(4)])
    spec = ConeSpec(Path([nurbs_line([0, 0, 0], [0, 0, length])]), section,
                    profile3=PointsProfile([(0, a3), (1, a3 + b3)]))
    o, d = rays(1500, 11, target=2.5)
    d /= np.linalg.norm(d, axis=1)[:, None]
    hits = intersect(spec, o, d)
    expected = [skew_prism_hits(o[k], d[k], length, a3, b3) for k in range(len(o))]
    worst, worst_n, total = compare(hits, expected, len(o))
    caps = int(np.sum(hits.edge < 0))
    print("skew prism: %d hits (%d on the caps), distances to %.2g mm, normals to %.2g" % (total, caps, worst, worst_n))
    assert total > 1000 and caps > 100


def grazing_rays(count, depth, radius=2.0):
    """``count`` rays (origins, unit directions) tangent to the cylinder of ``radius`` about z at
    ``depth`` inside its wall (outside for a negative depth), crossing it at heights 3 to 7 and
    rising by up to 0.3 of their length."""
    rng = np.random.default_rng(1)
    phi = rng.uniform(0, 2 * np.pi, count)
    radial = np.c_[np.cos(phi), np.sin(phi), np.zeros(count)]
    d = np.c_[-np.sin(phi), np.cos(phi), rng.uniform(-0.3, 0.3, count)]
    d /= np.linalg.norm(d, axis=1)[:, None]
    return (radius - depth) * radial + np.c_[np.zeros((count, 2)), rng.uniform(3, 7, count)] - 20 * d, d


def waving_ring_spec(radius=2.0, wave=0.5, length=10.0):
    """A circle whose height waves (z = wave sin 2v, each quarter a rational arc with its heights
    a quadratic through the wave's) up the z axis, its heights shrunk to a fifth by the third
    profile: whatever the heights, it lies on the cylinder of its radius."""
    t = np.linspace(0.0, 2 * np.pi, 5)
    quarter = []
    for k in range(4):
        a, b = t[k], t[k + 1]
        m = 0.5 * (a + b)
        pts = np.array([[np.cos(a), np.sin(a)], [np.cos(m) / np.cos(np.pi / 4), np.sin(m) / np.cos(np.pi / 4)],
                        [np.cos(b), np.sin(b)]]) * radius
        z = wave * np.sin(2 * np.array([a, m, b]))
        quarter.append(Nurbs(2, [0, 0, 0, 1, 1, 1], np.c_[pts, z], [1, W, 1]))
    return ConeSpec(Path([nurbs_line([0, 0, 0], [0, 0, length])]), Section.from_curves(quarter),
                    profile3=PointsProfile([(0, 1.0), (1, 0.2)]))


@pytest.mark.parametrize("depth", [1e-3, 1e-5, 1e-8, -1e-6])
def test_rays_grazing_a_cone_cast_as_a_surface_keep_both_hits(depth):
    """The waving ring's cone is cast on a grid (a 3D section), whose triangles sag 2.4e-3 mm
    inside the cylinder: rays ``depth`` inside its wall, tangent to it, still have both hits at
    the cylinder's roots (near misses of the triangles brought onto the surface, then each
    shallow hit's partner across the fold), and rays outside none."""
    spec = waving_ring_spec()
    n = 300
    o, d = grazing_rays(n, depth)
    hits = intersect(spec, o, d)
    counts = np.bincount(hits.ray, minlength=n)
    assert np.all(counts == (2 if depth > 0 else 0)), np.bincount(counts)
    worst = 0.0
    for k in range(n if depth > 0 else 0):
        a = d[k, 0] ** 2 + d[k, 1] ** 2
        b = 2 * (o[k, 0] * d[k, 0] + o[k, 1] * d[k, 1])
        c = o[k, 0] ** 2 + o[k, 1] ** 2 - 4.0
        root = np.sqrt(max(b * b - 4 * a * c, 0.0))
        worst = max(worst, float(np.max(np.abs(hits.distance[hits.ray == k] - [(-b - root) / (2 * a), (-b + root) / (2 * a)]))))
    print("grid cast, grazing %.0e mm deep: hits per ray %s, distances to %.2g mm" % (depth, np.bincount(counts), worst))
    assert worst < 1e-8


def test_a_waving_ring_swept_straight_stays_on_its_cylinder():
    """A circle whose height waves (z = h sin 2v) swept straight along z lies on the cylinder of
    its radius whatever the third profile does to the heights: every side hit is on that
    cylinder, at the parameters it reports, with the cylinder's normal; and each ray that
    crosses the cylinder's wall away from the ends has its two hits there."""
    radius, length = 2.0, 10.0
    spec = waving_ring_spec(radius, 0.5, length)
    o, d = rays(800, 12)
    d /= np.linalg.norm(d, axis=1)[:, None]
    hits = intersect(spec, o, d)
    side = hits.edge >= 0
    r = np.hypot(hits.point[side, 0], hits.point[side, 1])
    radial = np.c_[hits.point[side, :2] / r[:, None], np.zeros(int(side.sum()))]
    assert np.max(np.abs(r - radius)) < 1e-9
    assert np.max(np.linalg.norm(hits.normal[side] - radial, axis=1)) < 1e-8
    walls = 0
    for k in range(len(o)):
        a = d[k, 0] ** 2 + d[k, 1] ** 2
        b = 2 * (o[k, 0] * d[k, 0] + o[k, 1] * d[k, 1])
        c = o[k, 0] ** 2 + o[k, 1] ** 2 - radius ** 2
        disc = b * b - 4 * a * c
        if disc <= 0:
            continue
        roots = [(-b - np.sqrt(disc)) / (2 * a), (-b + np.sqrt(disc)) / (2 * a)]
        z = [o[k, 2] + s * d[k, 2] for s in roots]
        if min(roots) > 0 and all(1.0 < h < length - 1.0 for h in z) and abs(d[k, 2]) < 0.9:
            at = np.flatnonzero((hits.ray == k) & (hits.edge >= 0))
            assert np.allclose(hits.distance[at], roots, atol=1e-9), (k, hits.distance[at], roots)
            walls += 1
    print("waving ring: %d side hits on the cylinder to %.2g mm, %d rays through its wall checked" % (
        int(side.sum()), float(np.max(np.abs(r - radius))), walls))
    assert walls > 100


def bilinear_hits(o, d, q00, q01, q10, q11):
    """Closed-form hits (distance, unit normal) of a ray with the bilinear patch X(p, s) through
    the corners q_ps: (X - o) x d = 0 gives two equations a p s + b p + c s + e = 0, whose p
    solve a quadratic once s is eliminated."""
    def along(x):  # the components of x x d in two directions across the ray
        u = np.cross(d, [1.0, 0, 0] if abs(d[0]) < 0.9 else [0, 1.0, 0])
        u /= np.linalg.norm(u)
        w = np.cross(d, u)
        return np.array([x @ u, x @ w])
    # X = q00 + p (q10 - q00) + s (q01 - q00) + p s (q11 - q10 - q01 + q00)
    e = along(q00 - o)
    b = along(q10 - q00)
    c = along(q01 - q00)
    a = along(q11 - q10 - q01 + q00)
    # s = -(b0 p + e0) / (a0 p + c0); then (a1 p + c1) s + b1 p + e1 = 0
    coeffs = [b[1] * a[0] - a[1] * b[0], e[1] * a[0] + b[1] * c[0] - a[1] * e[0] - c[1] * b[0], e[1] * c[0] - c[1] * e[0]]
    out = []
    for p in np.roots(coeffs) if abs(coeffs[0]) > 1e-14 else [-coeffs[2] / coeffs[1]]:
        if abs(np.imag(p)) > 1e-12:
            continue
        p = float(np.real(p))
        # s from whichever equation has the larger coefficient of s there
        k = 0 if abs(a[0] * p + c[0]) >= abs(a[1] * p + c[1]) else 1
        if abs(a[k] * p + c[k]) < 1e-14:
            continue  # (the ray along the patch's s lines there: a tangency the rays here never make)
        s = -(b[k] * p + e[k]) / (a[k] * p + c[k])
        if not (0 <= p <= 1 and 0 <= s <= 1):
            continue
        x = q00 + p * (q10 - q00) + s * (q01 - q00) + p * s * (q11 - q10 - q01 + q00)
        t = (x - o) @ d
        if t >= 0:
            n = np.cross(q10 - q00 + s * (q11 - q10 - q01 + q00), q01 - q00 + p * (q11 - q10 - q01 + q00))
            out.append((t, n / np.linalg.norm(n)))
    return out


def test_a_morph_of_3d_sections_is_cast_exactly():
    """The skew square morphing into itself at half the size (its poles' vectors parallel: the
    morph scales them by 1 - p / 2) up the z axis with a third profile of 1: each side is the
    bilinear patch through its edge's ends at both key sections, each end the ruled triangles
    from its key section's centre; hits, their number and normals agree with the closed forms."""
    length = 10.0
    start = Section.from_curves([nurbs_line(SKEW[i], SKEW[(i + 1) % 4]) for i in range(4)])
    end = Section.from_curves([nurbs_line(0.5 * SKEW[i], 0.5 * SKEW[(i + 1) % 4]) for i in range(4)])
    spec = ConeSpec(Path([nurbs_line([0, 0, 0], [0, 0, length])]), start, profile3=PointsProfile([(0, 1.0), (1, 1.0)]),
                    sections=[(1.0, end)])
    o, d = rays(600, 13, target=2.5)
    d /= np.linalg.norm(d, axis=1)[:, None]
    hits = intersect(spec, o, d)
    top = 0.5 * SKEW + [0, 0, length]
    expected = []
    for k in range(len(o)):
        found = []
        for i in range(4):
            j = (i + 1) % 4
            for t, n in bilinear_hits(o[k], d[k], SKEW[i], SKEW[j], top[i], top[j]):
                found.append((t, n if n[:2] @ (SKEW[i, :2] + SKEW[j, :2]) > 0 else -n))
        for corners, up in ((SKEW, -1.0), (top, 1.0)):
            centre = corners.mean(axis=0)
            for i in range(4):
                hit = _triangle_hit(o[k], d[k], centre, corners[i], corners[(i + 1) % 4])
                if hit:
                    found.append((hit[0], hit[1] if hit[1][2] * up > 0 else -hit[1]))
        expected.append(sorted(found, key=lambda h: h[0]))
    worst, worst_n, total = compare(hits, expected, len(o))
    print("morph of 3D sections: %d hits, distances to %.2g mm, normals to %.2g" % (total, worst, worst_n))
    assert total > 400


# --------------------------------------------------------------------------- every frame, twist, two profiles


@pytest.mark.parametrize("frame", ["Frenet", "RotationMinimizing", "Fixed", "UpVector"])
def test_every_frame_sweeps_a_circle_up_a_line_into_the_cylinder(frame):
    spec = ConeSpec(Path([nurbs_line([0, 0, 0], [0, 0, 10])]), Section.from_curves([circle(2.0)]), frame_mode=frame,
                    up_vector=(0.0, 1.0, 0.0))
    o, d = rays(400, 21)
    d /= np.linalg.norm(d, axis=1)[:, None]
    hits = intersect(spec, o, d)
    worst, worst_n, total = compare(hits, [frustum_hits(o[k], d[k], 2.0, 2.0, 10.0) for k in range(len(o))], len(o))
    assert total > 300


def _bar_level(x, length, half):
    """The twisted, doubly profiled square bar's level function at points x (m, 3): negative
    inside, 0 on its side; its placement in closed form (z = p L, the square turned by 90 p
    degrees, its x scaled by 1 + 0.3 p and its y by 1 - 0.4 p)."""
    p = x[:, 2] / length
    theta = 0.5 * np.pi * p
    c, s = np.cos(theta), np.sin(theta)
    u = c * x[:, 0] + s * x[:, 1]
    v = -s * x[:, 0] + c * x[:, 1]
    return np.maximum(np.abs(u) / (1 + 0.3 * p), np.abs(v) / (1 - 0.4 * p)) - half


def test_a_twisted_bar_with_two_profiles_meets_the_rays_where_brute_force_does():
    """A square bar up a line, turned by 90 degrees, its x scaled by the profile 1 -> 1.3 and
    its y by the second profile 1 -> 0.6: the hits on its side are the roots of its level
    function (in closed form) along each ray, found by dense sampling and bisection (rays that
    come within 1e-3 of touching it left out: their roots are too close to tell apart), and its
    ends the squares at z = 0 and L."""
    from GenCone.core.laws import LinearTwist

    length, half = 10.0, 1.0
    spec = ConeSpec(Path([nurbs_line([0, 0, 0], [0, 0, length])]), Section.from_curves(square(2 * half)),
                    profile=PointsProfile([(0, 1.0), (1, 1.3)]), profile2=PointsProfile([(0, 1.0), (1, 0.6)]),
                    twist=LinearTwist(90.0))
    o, d = rays(300, 22, target=1.5)
    d /= np.linalg.norm(d, axis=1)[:, None]
    hits = intersect(spec, o, d)
    checked = worst = 0.0
    checked = 0
    for k in range(len(o)):
        # the ray's stretch between the planes z = 0 and L
        t0, t1 = sorted(((0.0 - o[k, 2]) / d[k, 2], (length - o[k, 2]) / d[k, 2]))
        t0 = max(t0, 0.0)
        if t1 <= t0:
            continue
        t = np.linspace(t0, t1, 20001)
        f = _bar_level(o[k] + t[:, None] * d[k], length, half)
        interior = (np.abs(np.diff(np.sign(np.diff(f)))) > 0)  # the level's turning points
        if np.any(np.abs(f[1:-1][interior]) < 1e-3) or abs(f[0]) < 1e-6 or abs(f[-1]) < 1e-6:
            continue
        roots = []
        for i in np.flatnonzero(np.sign(f[:-1]) != np.sign(f[1:])):
            a, b = t[i], t[i + 1]
            fa = f[i]
            for _ in range(80):
                m = 0.5 * (a + b)
                fm = _bar_level((o[k] + m * d[k])[None], length, half)[0]
                a, b, fa = (m, b, fm) if np.sign(fm) == np.sign(fa) else (a, m, fa)
            roots.append(0.5 * (a + b))
        # the ends: where the ray crosses z = 0 or L inside the bar's square there
        for z in (0.0, length):
            tz = (z - o[k, 2]) / d[k, 2]
            if tz >= 0 and _bar_level((o[k] + tz * d[k])[None], length, half)[0] < 0:
                roots.append(tz)
        roots.sort()
        at = np.flatnonzero(hits.ray == k)
        assert len(at) == len(roots), (k, hits.distance[at], roots)
        if len(at):
            worst = max(worst, float(np.max(np.abs(hits.distance[at] - roots))))
        checked += 1
    print("twisted bar with two profiles: %d rays checked, %d hits, distances to %.2g mm" % (
        checked, len(hits.ray), worst))
    assert checked > 200 and worst < 1e-9


@pytest.mark.parametrize("depth", [1e-4, 1e-6, 1e-8, -1e-8, -1e-4])
def test_rays_grazing_a_cylinder_keep_both_hits(depth):
    """Rays passing ``depth`` inside a cylinder's wall (outside when negative), tangent to it
    at random angles and tilted along it: inside the section polyline's sag (1.5e-4 mm here)
    an inscribed polyline may not cross the ray's curve at all, or cross it twice near a vertex;
    the near misses and shallow crossings are seeded from the section's tangency to the ray
    (GRAZE_SINE: at 0.005 instead of 0.05 a twelfth of the rays 3e-5 mm deep keep one hit),
    so every grazing ray has both hits, at the closed form's distances, and a ray missing the
    wall by 1e-8 mm has none."""
    spec = line_spec([circle(2.0)])
    n = 1000
    o, d = grazing_rays(n, depth)
    hits = intersect(spec, o, d)
    counts = np.bincount(hits.ray, minlength=n)
    assert np.all(counts == (2 if depth > 0 else 0)), np.bincount(counts)
    if depth > 0:
        # (a tangent ray's hits are ill-conditioned: rounding over the root of the depth)
        worst, _, _ = compare(hits, [frustum_hits(o[k], d[k], 2.0, 2.0, 10.0) for k in range(n)], n, tol=1e-8)
        print("grazing %.0e mm deep: %d rays with both hits, distances to %.2g mm" % (depth, n, worst))
