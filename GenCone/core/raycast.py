"""Rays against the exact generalized cone (thesis V), pure numpy: every intersection of many rays
at once with the cone of a :class:`~GenCone.core.cone.ConeSpec` itself, not with its B-spline
approximation.

The thesis' method (V.2.1): at each parameter p of the profile the section lies in the plane
through T(x(p)) spanned by the placed section's axes; the ray o + l d meets that plane at one
l(p), and that point, taken back into the section's own coordinates by the inverse of the
placement (the thesis' Pi^-1 Omega^-1 and the frame, here the map A(p) of
:meth:`ConeSampler.placement`), traces the planar curve R_F(p). The ray hits the cone where R_F
meets the section curve S(v): a planar curve-curve intersection (V.2.2), here

* located on polylines of both curves (the ray's curve sampled along p, refined where it nears
  the section until its steps are short next to the section's size; the section sampled per
  knot span), pairs of crossing segments giving the seeds, and
* solved by Newton on R_F(p) = S(v) with the exact placement and the exact section (its
  rational B-splines as given), to rounding: the hit then lies on the exact cone.

A ray that grazes the cone crosses the section twice within the polyline's sag of a tangency,
where the polyline may show no crossing or two that lead Newton to one hit: segments of R_F
within twice that sag of the polyline, and crossings at a shallow angle, are seeded on both sides
of the point where the section runs parallel to R_F (the quadratic model there), so both hits
are found down to rays 1e-8 mm deep.

Marching along p instead of the trajectory makes non-monotone profiles (back and forth, V.4)
need no split: the planes at the p where the profile turns back are visited in turn. Planar end
caps of a solid are the planes at p = 0 and 1 inside the section.

A morphing cone's section moves with p (the key sections made compatible and blended,
:mod:`GenCone.core.morph`): the polylines are the section's at the grid's parameters, each ray
segment tried against both of its step's, with extra seeds where the ray's curve runs within a
step's motion of the section (a ray sliding along a shrinking cone).

A non-planar section (a third profile scaling its z along the trajectory) is not in the plane
R_F lives in: its cone is cast as a surface instead (:func:`_grid_block`), its exact points
X(p, v) sampled on a grid whose triangles give the seeds, then Newton on X(p, v) = o + l d.
A morph of 3D sections is cast so too, its section at each p the morph's own. On that grid a
grazing ray can pass between the triangles and the surface: near misses are brought onto the
surface along the ray, and shallow hits get their partners across the fold
(:func:`_grid_hits`).
"""

from dataclasses import dataclass

import numpy as np

from .bspline import basis_derivatives, find_span
from .cone import ConeSampler, end_section, prepare, require_planar_sections, section_centre
from .errors import InputError

#: the ray's curve R_F is sampled along p at least this many times, then refined (halving the
#: steps) where its segments near the section until they are at most REFINE_SHARE of the
#: section's size: finer than any section feature the seeds must tell apart
SAMPLES = 256
REFINE_SHARE = 1.0 / 32.0
#: at most this many halvings of a step (2^-20 of 1/SAMPLES: far below any feature of a profile)
MAX_DEPTH = 20
#: the section's polyline: this many points per knot span of each curve (its sag, 7.5e-5 of
#: the radius for a quarter circle a span, is where a grazing ray's curve may miss the inscribed
#: polyline: those near misses are seeded from the tangency, :func:`_graze_seeds`)
SPAN_POINTS = 64
#: crossings of the ray's curve with the section's polyline at an angle whose sine is below
#: this are seeded as grazes too (:func:`_graze_seeds`)
GRAZE_SINE = 0.05
#: Newton's iterations on R_F(p) = S(v)
NEWTON_STEPS = 30
#: the general caster's grid (cones of a non-planar section, :func:`_grid_block`): rows along p,
#: points a knot span of each section edge, cells a run of the broad phase, and the slack of its
#: triangles' edges (a share of a cell)
GRID_ROWS = 256
GRID_SPAN_POINTS = 16
GRID_RUN = 16
GRID_SLACK = 0.02
#: a planar junction hole's boundary: this many polyline points a Bezier curve for the inside test
REGION_POINTS = 256
#: two hits of one ray nearer than this many Tolerances, one on a branch's exact cone and one on
#: a junction's patch, are one hit through their seam
SEAM_SHARE = 10.0
#: rays are cast in blocks of this many (the ray's curve on the grid: 30 MB a block)
BLOCK = 4096


@dataclass
class RayHits:
    """The hits of a batch of rays, sorted by ray then distance: ``ray`` (k,) the index of the
    ray, ``distance`` (k,) along it (its direction taken as a unit vector), ``point`` (k, 3),
    ``normal`` (k, 3) the cone's outward unit normal, ``p`` (k,) the profile parameter, ``edge``
    (k,) the section edge's index (-1 on the start cap, -2 on the end cap) and ``v`` (k,) its
    parameter (nan on a cap)."""

    ray: np.ndarray
    distance: np.ndarray
    point: np.ndarray
    normal: np.ndarray
    p: np.ndarray
    edge: np.ndarray
    v: np.ndarray

    def of(self, k):
        """The (distance, point) pairs of ray ``k``."""
        at = np.flatnonzero(self.ray == k)
        return list(zip(self.distance[at].tolist(), self.point[at]))


class _Cone:
    """The exact cone of a spec as the ray casting reads it: placements, the section's edges (its
    curves, or a morph's pieces whose poles move with p) and their polylines."""

    def __init__(self, spec, prepared=None):
        self.spec = spec
        self.caps = (True, True)
        self.planar = all(sec.planar for sec in [spec.section] + [sec for _, sec in spec.sections or []])
        require_planar_sections(spec)  # a 3D section needs a third profile, refused as the build refuses it
        prepared = prepared if prepared is not None else prepare(spec)
        self.sampler = ConeSampler(spec, None, None, prepared)
        self.morph = prepared.morph if spec.sections else None
        if self.morph is not None:
            # a morph's own section at p (the key sections made compatible, within the tolerance,
            # then blended: GenCone.core.morph), the one its cone is the exact sweep of
            m = self.morph
            sizes = [pl.shape[1] for pl in m.poles]
            starts = np.cumsum([0] + sizes)
            self.edges = [(d, np.asarray(k, float), slice(a, b)) for d, k, a, b in
                          zip(m.degrees, m.knots, starts[:-1], starts[1:])]
            domains = [(k[d], k[len(k) - d - 1]) for d, k, _ in self.edges]
        else:
            self.curves = spec.section.curves
            domains = [c.domain for c in self.curves]
        self.domains = domains
        edges, params, owners, pairs = [], [], [], []
        first = 0
        self.edge_knots = []
        for index, (lo, hi) in enumerate(domains):
            if self.morph is not None:
                d, k, _ = self.edges[index]
                knots = np.unique(k[d:len(k) - d])
            else:
                knots, _ = self.curves[index].distinct_knots()
            knots = knots[(knots >= lo) & (knots <= hi)]
            self.edge_knots.append(knots)
            t = np.concatenate([np.linspace(a, b, SPAN_POINTS, endpoint=False) for a, b in zip(knots[:-1], knots[1:])]
                               + [[hi]])
            edges.append(np.full(len(t), index))
            params.append(t)
            owners.append(np.full(len(t) - 1, index))
            pairs.append(np.stack([np.arange(len(t) - 1), np.arange(1, len(t))], axis=1) + first)
            first += len(t)
        self.sample_edge = np.concatenate(edges)
        self.sample_v = np.concatenate(params)
        self.segment_edge = np.concatenate(owners)
        self.segment_pairs = np.concatenate(pairs)
        self.segment_params = self.sample_v[self.segment_pairs]
        # the polylines: one for a fixed section, one per grid parameter for a morph
        self.grid = np.linspace(0.0, 1.0, SAMPLES + 1)
        if self.morph is None:
            points = self.polyline(0.0)
            self.polylines = points[None]
        else:
            self.polylines = np.stack([self.polyline(p) for p in self.grid])
        # how far the polyline moves in one grid step at most (a morph's; 0 for a fixed section)
        self.motion = float(np.max(np.linalg.norm(np.diff(self.polylines, axis=0), axis=2))) if len(
            self.polylines) > 1 else 0.0
        flat = self.polylines.reshape(-1, 2)
        self.box = (flat.min(axis=0), flat.max(axis=0))
        self.size = float(np.max(self.box[1] - self.box[0]))
        # the polyline's sag (its segments' midpoints off the section's, at both ends of a morph):
        # a ray's curve nearer a segment than twice that without crossing it is seeded too (a
        # ray grazing the cone)
        mid = 0.5 * (self.segment_params[:, 0] + self.segment_params[:, 1])
        sag = 0.0
        for index, p in ((0, 0.0), (-1, 1.0)):
            chord = 0.5 * (self.polylines[index][self.segment_pairs[:, 0]] + self.polylines[index][self.segment_pairs[:, 1]])
            curve = self.section_at(self.segment_edge, mid, np.full(len(mid), p))[1][:, :2]
            sag = max(sag, float(np.max(np.linalg.norm(curve - chord, axis=1))))
        self.graze = 2.0 * sag + 1e-9 * max(self.size, 1.0)
        points = self.polylines[0]
        area = 0.5 * np.sum(points[:-1, 0] * points[1:, 1] - points[1:, 0] * points[:-1, 1])
        self.ccw = area > 0

    def polyline(self, p):
        """The section's sample points (k, 2) at one parameter p, in order round the edges."""
        return self.section_at(self.sample_edge, self.sample_v, np.full(len(self.sample_v), float(p)))[1][:, :2]

    def segments(self, index=0):
        """The polyline's segments (K, 2, 2) at grid parameter ``index`` (the fixed one's: 0)."""
        return self.polylines[index][self.segment_pairs]

    def section_at(self, edge, v, p=None):
        """The section's parameters v (m,) on their edges (m,) clamped to the edges' domains,
        with the points and derivatives there, (m, 3) each, at profile parameters p (m,) (a
        fixed section ignores them)."""
        v = np.array(v, dtype=float)
        s, ds = np.zeros((len(v), 3)), np.zeros((len(v), 3))
        if self.morph is not None:
            # the morph's poles at each distinct p once (a polyline has one p for all its points)
            levels, which = np.unique(np.asarray(p, dtype=float), return_inverse=True)
            poles = self.morph.tracks_poles(levels)  # (distinct p, K, 3)
        for index in np.unique(edge):
            at = np.flatnonzero(edge == index)
            lo, hi = self.domains[index]
            v[at] = np.clip(v[at], lo, hi)
            if self.morph is None:
                s[at], ds[at] = self.curves[index].evaluate(v[at], nd=1)[:2]
                continue
            degree, knots, cols = self.edges[index]
            n = cols.stop - cols.start
            spans = find_span(knots, degree, n, v[at])
            basis = basis_derivatives(knots, degree, spans, v[at], 1)  # (m, 2, degree + 1)
            take = cols.start + spans[:, None] - degree + np.arange(degree + 1)[None, :]
            local = poles[which[at][:, None], take]  # (m, degree + 1, 3)
            s[at] = np.einsum("mr,mri->mi", basis[:, 0], local)
            ds[at] = np.einsum("mr,mri->mi", basis[:, 1], local)
        return v, s, ds

    def inside(self, pts, p):
        """Whether each planar point is inside the closed section's polyline at p (a scalar)
        (crossing rule)."""
        poly = self.polylines[0] if self.morph is None else self.polyline(p)
        x, y = pts[:, 0:1], pts[:, 1:2]
        x0, y0, x1, y1 = poly[:-1, 0], poly[:-1, 1], poly[1:, 0], poly[1:, 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            crosses = ((y0 > y) != (y1 > y)) & (x < x0 + (y - y0) * (x1 - x0) / (y1 - y0))
        return (np.sum(crosses, axis=1) % 2 == 1) & np.all(np.isfinite(pts), axis=1)

    def placement(self, p):
        """Origins and maps of the section planes at p; the map's third column, which a planar
        section never reads (its z is 0), is the plane's unit normal, so that the map stays
        invertible wherever the plane is defined (a third profile of 0 would make it singular)."""
        origin, maps = self.sampler.placement(np.asarray(p, dtype=float))
        if not self.planar:  # a 3D section's z is placed along its third column (the third profile's)
            return origin, maps
        normal = np.cross(maps[:, :, 0], maps[:, :, 1])
        size = np.linalg.norm(normal, axis=1)
        ok = size > 0
        maps = maps.copy()
        maps[ok, :, 2] = normal[ok] / size[ok, None]
        return origin, maps

    def local_ray(self, p, o, d):
        """The rays (o, d) in the section's coordinates at parameters p: A^-1 (o - T), A^-1 d
        (nan where the placement is singular: an apex)."""
        origin, maps = self.placement(p)
        inv = _inverse3(maps)
        return np.einsum("mij,mj->mi", inv, o - origin), np.einsum("mij,mj->mi", inv, d)

    def grid_rays(self, grid, o, d):
        """:meth:`local_ray` of every ray at every parameter of ``grid``, (n, m, 3) each: the
        placements made once for all rays."""
        origin, maps = self.placement(grid)
        inv = _inverse3(maps)
        lo = np.einsum("mij,nmj->nmi", inv, o[:, None, :] - origin[None, :, :], optimize=True)
        ld = np.einsum("mij,nj->nmi", inv, d, optimize=True)
        return lo, ld

    def plane_points(self, p, o, d):
        """R_F(p) for rays (o, d) at parameters p (all (m,)-aligned): the points (m, 2) in the
        section's coordinates, the ray distances l (m,) there, nan where the ray runs along the
        plane or the placement is singular (an apex)."""
        pts, lam, self.last_slope = _projected(*self.local_ray(p, o, d))
        return pts, lam


def _projected(lo, ld):
    """(R_F points, distances, slopes) from rays in section coordinates (..., 3): where each
    meets the plane z = 0, nan where it runs along it; the slope is the ray's rate across the
    planes (R_F has a pole where it changes sign)."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        lam = -lo[..., 2] / ld[..., 2]
        pts = lo[..., :2] + lam[..., None] * ld[..., :2]
    bad = ~np.isfinite(lam) | ~np.all(np.isfinite(pts), axis=-1)
    pts[bad] = np.nan
    lam[bad] = np.nan
    return pts, lam, ld[..., 2]


def _inverse3(maps):
    """Inverses of (m, 3, 3) matrices by their adjugates (nan where singular): numpy's batched
    inv costs 35 us a matrix here (LAPACK per matrix), this 0.1 us."""
    a = maps
    cof = np.stack([np.cross(a[:, 1], a[:, 2]), np.cross(a[:, 2], a[:, 0]), np.cross(a[:, 0], a[:, 1])], axis=2)
    det = np.einsum("mi,mi->m", a[:, 0], cof[:, :, 0])
    ok = np.isfinite(det) & (np.abs(det) > 1e-300)
    out = np.full_like(maps, np.nan)
    out[ok] = cof[ok] / det[ok, None, None]
    return out


def _near_box(a, b, box, margin):
    lo, hi = box[0] - margin, box[1] + margin
    smin = np.fmin(a, b)
    smax = np.fmax(a, b)
    return np.all((smax >= lo) & (smin <= hi), axis=1) & np.all(np.isfinite(a) & np.isfinite(b), axis=1)


def _run_boxes(segs, group):
    """The section's segments (K, 2, 2) in runs of ``group``: each run's first index and box."""
    runs = np.arange(0, len(segs), group)
    lo = np.minimum.reduceat(np.minimum(segs[:, 0], segs[:, 1]), runs, axis=0)
    hi = np.maximum.reduceat(np.maximum(segs[:, 0], segs[:, 1]), runs, axis=0)
    return runs, lo, hi


def _run_members(i, run, runs, group, count):
    """The (i, segment) pairs of every (i, run) pair the broad phase kept."""
    i = np.repeat(i, group)
    k = (runs[run][:, None] + np.arange(group)[None, :]).reshape(-1)
    inside = k < count
    return i[inside], k[inside]


def _segment_pairs(a, b, segs, group=SPAN_POINTS // 4, chunk=8192, graze=0.0):
    """(i, k, s, t) of every crossing of segment i (a[i] -> b[i]) with section segment k, at
    the shares s and t along them. Broad phase: the section's segments in runs of ``group``,
    each run's box against each segment's box, then the pairs in the runs that overlap.

    ``graze`` > 0: also the pairs that do not cross but come within ``graze`` of each other, s
    then -1 (the ray's segment ends are both seeds) and t the share of the section segment's
    point nearest to it: a ray grazing the cone crosses the section twice within its
    polyline's sag of a tangency, where the inscribed polyline need not cross at all."""
    runs, lo_run, hi_run = _run_boxes(segs, group)
    lo_run, hi_run = lo_run - graze, hi_run + graze
    out = []
    q0, q1 = segs[:, 0], segs[:, 1]
    e = q1 - q0
    for start in range(0, len(a), chunk):
        pa, pb = a[start:start + chunk], b[start:start + chunk]
        smin, smax = np.minimum(pa, pb), np.maximum(pa, pb)
        near = np.all((smax[:, None, :] >= lo_run[None]) & (smin[:, None, :] <= hi_run[None]), axis=2)
        i, k = _run_members(*np.nonzero(near), runs, group, len(segs))
        if not len(i):
            continue
        p0 = pa[i]
        rr = pb[i] - p0
        ek = e[k]
        den = rr[:, 0] * ek[:, 1] - rr[:, 1] * ek[:, 0]
        w = q0[k] - p0
        with np.errstate(divide="ignore", invalid="ignore"):
            s = (w[:, 0] * ek[:, 1] - w[:, 1] * ek[:, 0]) / den
            t = (w[:, 0] * rr[:, 1] - w[:, 1] * rr[:, 0]) / den
        hit = (s >= -1e-9) & (s <= 1 + 1e-9) & (t >= -1e-9) & (t <= 1 + 1e-9)
        out.append((i[hit] + start, k[hit], s[hit], t[hit]))
        if graze > 0:
            m = np.flatnonzero(~hit)
            gap, share = _segment_gap(p0[m], pb[i[m]], q0[k[m]], q1[k[m]])
            close = gap <= graze
            m = m[close]
            out.append((i[m] + start, k[m], np.full(len(m), -1.0), share[close]))
    if not out:
        return (np.zeros(0, int),) * 2 + (np.zeros(0),) * 2
    return tuple(np.concatenate([o[j] for o in out]) for j in range(4))


def _segment_gap(a, b, q0, q1):
    """(distance, t) between non-crossing 2D segments a -> b and q0 -> q1 (arrays (m, 2)): the
    least of the four end-to-segment distances, and the share t along q0 -> q1 of the nearest
    point of q's to a's."""
    def foot(x, u, v):
        e = v - u
        w = np.clip(np.einsum("mi,mi->m", x - u, e) / np.maximum(np.einsum("mi,mi->m", e, e), 1e-300), 0.0, 1.0)
        return np.linalg.norm(x - (u + w[:, None] * e), axis=1), w

    da, ta = foot(a, q0, q1)
    db, tb = foot(b, q0, q1)
    dq0, _ = foot(q0, a, b)
    dq1, _ = foot(q1, a, b)
    gap = np.minimum(np.minimum(da, db), np.minimum(dq0, dq1))
    t = np.where(dq0 <= gap, 0.0, np.where(dq1 <= gap, 1.0, np.where(da <= db, ta, tb)))
    return gap, t


def _pairs_by_grid(cone, a, b, p0, p1):
    """:func:`_segment_pairs` of the ray's segments (a -> b, over parameters p0 to p1, within one
    step of the grid) with the section's polyline; a morph's section moves with p, so each
    segment is tried against the polylines at both ends of its grid step (a crossing near one
    end can be inside the other's), the seeds found twice made one after Newton."""
    if cone.morph is None:
        pairs = [(np.arange(len(a)), np.zeros(len(a), dtype=int))]
    else:
        lo = np.clip(np.floor(np.asarray(p0) * SAMPLES + 1e-9).astype(int), 0, SAMPLES)
        hi = np.clip(np.ceil(np.asarray(p1) * SAMPLES - 1e-9).astype(int), 0, SAMPLES)
        pairs = [(np.arange(len(a)), lo), (np.arange(len(a)), hi)]
    out = []
    for rows, index in pairs:
        for g in np.unique(index):
            at = rows[index == g]
            i, k, s, t = _segment_pairs(a[at], b[at], cone.segments(g), graze=cone.graze)
            out.append((at[i], k, s, t))
    if not out:
        return (np.zeros(0, int),) * 2 + (np.zeros(0),) * 2
    return tuple(np.concatenate([o[j] for o in out]) for j in range(4))


def _ends_of_near_misses(i, k, s, t):
    """The near misses' rows (s = -1) as two seeds, at both ends of the ray's segment."""
    graze = s < 0
    if not np.any(graze):
        return i, k, s, t
    return (np.r_[i, i[graze]], np.r_[k, k[graze]], np.r_[np.where(graze, 0.0, s), np.ones(int(graze.sum()))],
            np.r_[t, t[graze]])


def _graze_seeds(cone, a, b, p0, p1, edge, v):
    """Two seeds (p, v) for each near miss of a ray's segment (a -> b over p0..p1) with the
    section near v: where the section runs parallel to the segment (phi'(v*) = 0 for phi the
    section's signed distance to the segment's line, by Newton) the two crossings of a grazing
    ray lie about v* +- sqrt(2 |phi(v*)| / |phi''(v*)|) (the quadratic model), each taken back
    to p by its foot on the segment; Newton on the exact cone then keeps the real ones."""
    e = b - a
    length = np.maximum(np.linalg.norm(e, axis=1), 1e-300)
    n = np.stack([-e[:, 1], e[:, 0]], axis=1) / length[:, None]
    pm = 0.5 * (p0 + p1)
    h = 1e-6 * np.maximum(1.0, np.abs(v))
    for _ in range(8):
        v, sv, dv = cone.section_at(edge, v, pm)
        dv2 = (cone.section_at(edge, v + h, pm)[2] - cone.section_at(edge, v - h, pm)[2]) / (2 * h)[:, None]
        g1 = np.einsum("mi,mi->m", n, dv[:, :2])
        g2 = np.einsum("mi,mi->m", n, dv2[:, :2])
        ok = np.abs(g2) > 1e-300
        v = np.where(ok, v - np.where(ok, g1 / np.where(ok, g2, 1.0), 0.0), v)
    v, sv, dv = cone.section_at(edge, v, pm)
    dv2 = (cone.section_at(edge, v + h, pm)[2] - cone.section_at(edge, v - h, pm)[2]) / (2 * h)[:, None]
    phi = np.einsum("mi,mi->m", n, sv[:, :2] - a)
    curv = np.abs(np.einsum("mi,mi->m", n, dv2[:, :2]))
    with np.errstate(divide="ignore", invalid="ignore"):
        half = np.sqrt(2.0 * np.abs(phi) / curv)
    half = np.where(np.isfinite(half), half, 0.0)
    out_p, out_v = [], []
    for sign in (-1.0, 1.0):
        vs = v + sign * half
        vs, x, _ = cone.section_at(edge, vs, pm)
        share = np.clip(np.einsum("mi,mi->m", x[:, :2] - a, e) / length ** 2, 0.0, 1.0)
        out_p.append(p0 + share * (p1 - p0))
        out_v.append(vs)
    return np.concatenate(out_p), np.concatenate(out_v)


def _near_section_seeds(cone, pts, grid, chunk=4096):
    """A morph's extra seeds (ray, p, v, edge): the grid samples of the rays' curves R_F (pts:
    (n, m, 2)) nearer the section at their p than twice the most its polyline moves in a grid
    step. A ray that runs along a morphing cone (the section shrinking as fast as the ray
    closes in) has a crossing that no polyline of one p shows; Newton from these finds it, and
    the seeds of one hit are made one after it."""
    near = 2.0 * cone.motion + 1e-9 * max(cone.size, 1.0)
    lo, hi = cone.box[0] - near, cone.box[1] + near
    group = SPAN_POINTS // 4
    out = []
    for g in range(len(grid)):
        x = pts[:, g]
        rays = np.flatnonzero(np.all((x >= lo) & (x <= hi), axis=1))
        if not len(rays):
            continue
        segs = cone.segments(g)
        runs, run_lo, run_hi = _run_boxes(segs, group)
        run_lo, run_hi = run_lo - near, run_hi + near
        for start in range(0, len(rays), chunk):
            r = rays[start:start + chunk]
            xr = x[r]
            # broad phase: the runs of segments whose grown box holds the point
            i, k = _run_members(*np.nonzero(np.all((xr[:, None, :] >= run_lo[None]) & (xr[:, None, :] <= run_hi[None]),
                                                   axis=2)), runs, group, len(segs))
            if not len(i):
                continue
            q0, e = segs[k, 0], segs[k, 1] - segs[k, 0]
            w = xr[i] - q0
            t = np.clip(np.einsum("ki,ki->k", w, e) / np.maximum(np.einsum("ki,ki->k", e, e), 1e-300), 0.0, 1.0)
            dist = np.linalg.norm(w - t[:, None] * e, axis=1)
            keep = dist <= near
            i, k, t, dist = i[keep], k[keep], t[keep], dist[keep]
            if not len(i):
                continue
            order = np.lexsort((dist, i))  # the nearest segment of each point first
            i, k, t = i[order], k[order], t[order]
            first = np.r_[True, np.diff(i) != 0]
            i, k, t = i[first], k[first], t[first]
            out.append((r[i], np.full(len(i), grid[g]), cone.segment_params[k, 0] + t * (
                cone.segment_params[k, 1] - cone.segment_params[k, 0]), cone.segment_edge[k]))
    if not out:
        return np.zeros(0, int), np.zeros(0), np.zeros(0), np.zeros(0, int)
    return tuple(np.concatenate([o[j] for o in out]) for j in range(4))


def _newton(cone, o, d, p, v, edge):
    """Newton on R_F(p) = S_edge(v) from the seeds (p, v); returns (p, v, converged)."""
    size = max(cone.size, 1e-300)
    h = 1e-6
    done = np.zeros(len(p), dtype=bool)
    for _ in range(NEWTON_STEPS):
        todo = np.flatnonzero(~done)
        if not len(todo):
            break
        pt, vt, et = p[todo], v[todo], edge[todo]
        hp = np.where(pt + h <= 1.0, h, -h)
        r0, _ = cone.plane_points(pt, o[todo], d[todo])
        r1, _ = cone.plane_points(pt + hp, o[todo], d[todo])
        dr = (r1 - r0) / hp[:, None]
        vt, s, ds = cone.section_at(et, vt, pt)
        if cone.morph is not None:  # the section moves with p too
            dr = dr - (cone.section_at(et, vt, pt + hp)[1][:, :2] - s[:, :2]) / hp[:, None]
        s, ds = s[:, :2], ds[:, :2]
        g = r0 - s
        jac = np.stack([dr, -ds], axis=2)  # columns: d/dp, d/dv
        det = jac[:, 0, 0] * jac[:, 1, 1] - jac[:, 0, 1] * jac[:, 1, 0]
        ok = np.isfinite(det) & (np.abs(det) > 1e-300) & np.all(np.isfinite(g), axis=1)
        step = np.zeros((len(todo), 2))
        step[ok] = np.linalg.solve(jac[ok], g[ok][:, :, None])[:, :, 0]
        p[todo] = np.clip(pt - step[:, 0], 0.0, 1.0)
        v[todo] = vt - step[:, 1]
        done[todo[~ok]] = True
        done[todo[ok & (np.linalg.norm(g, axis=1) <= 1e-13 * size) & (np.abs(step[:, 0]) <= 1e-15)]] = True
    v, s, _ = cone.section_at(edge, v, p)
    r, _ = cone.plane_points(p, o, d)
    converged = np.linalg.norm(r - s[:, :2], axis=1) <= 1e-9 * max(size, 1.0)
    return p, v, converged


def _surface(cone, p, v, edge):
    """Exact points and outward unit normals of the cone's side at (p, v) on the section edges."""
    _, s, ds = cone.section_at(edge, v, p)
    origin, maps = cone.placement(p)
    point = origin + np.einsum("mij,mj->mi", maps, s)
    # S_p by central differences (one-sided at the ends): 1e-10 relative, far below the hits'
    # tolerance of 1e-9 mm, the normal's error about as much
    h = 1e-5
    lo_p, hi_p = np.maximum(p - h, 0.0), np.minimum(p + h, 1.0)
    o0, m0 = cone.placement(lo_p)
    o1, m1 = cone.placement(hi_p)
    s0 = s1 = s
    if cone.morph is not None:
        s0, s1 = cone.section_at(edge, v, lo_p)[1], cone.section_at(edge, v, hi_p)[1]
    along = (o1 + np.einsum("mij,mj->mi", m1, s1) - o0 - np.einsum("mij,mj->mi", m0, s0)) / (hi_p - lo_p)[:, None]
    across = np.einsum("mij,mj->mi", maps, ds)
    normal = np.cross(along, across)
    # outward: on the side of the section's outward in-plane normal, placed
    out2 = np.stack([ds[:, 1], -ds[:, 0], np.zeros(len(p))], axis=1) * (1.0 if cone.ccw else -1.0)
    flip = np.einsum("mi,mi->m", normal, np.einsum("mij,mj->mi", maps, out2)) < 0
    normal[flip] *= -1.0
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    return point, normal


def _in_plane_hits(cone, o, d, grid, lo, ld):
    """(ray, p, v, edge) of the hits of rays that lie in a section plane (V.2.1's special case:
    the ray parallel to the planes about p*, where R_F is not defined, and in the plane at p*;
    a ray across a straight tube): p* found by bisection where the ray's height over the planes
    changes sign while it runs along them, then the line in that plane against the section."""
    along = np.abs(ld[..., 2]) <= 1e-9 * np.linalg.norm(ld, axis=2)
    change = (np.sign(lo[:, :-1, 2]) != np.sign(lo[:, 1:, 2])) | (lo[:, :-1, 2] == 0)
    r_idx, step = np.nonzero(along[:, :-1] & along[:, 1:] & change & np.isfinite(lo[:, :-1, 2]) & np.isfinite(lo[:, 1:, 2]))
    if not len(r_idx):
        return None
    a, b = grid[step].copy(), grid[step + 1].copy()
    fa = lo[r_idx, step, 2]
    for _ in range(60):  # bisection to rounding
        mid = 0.5 * (a + b)
        fm = cone.local_ray(mid, o[r_idx], d[r_idx])[0][:, 2]
        left = np.sign(fm) == np.sign(fa)
        a, fa = np.where(left, mid, a), np.where(left, fm, fa)
        b = np.where(left, b, mid)
    p = 0.5 * (a + b)
    lo_p, ld_p = cone.local_ray(p, o[r_idx], d[r_idx])
    # the line in the plane, clipped to the section's box grown by its size, against the polyline
    scale = np.linalg.norm(ld_p[:, :2], axis=1)
    centre = 0.5 * (cone.box[0] + cone.box[1])
    mu_mid = np.einsum("mi,mi->m", centre - lo_p[:, :2], ld_p[:, :2]) / scale ** 2
    half = 2.0 * cone.size / scale
    out = []
    steps = 64
    ts = np.linspace(-1.0, 1.0, steps + 1)
    mus = mu_mid[:, None] + half[:, None] * ts[None, :]
    pts = lo_p[:, None, :2] + mus[..., None] * ld_p[:, None, :2]
    sa, sb = pts[:, :-1].reshape(-1, 2), pts[:, 1:].reshape(-1, 2)
    owner = np.repeat(np.arange(len(r_idx)), steps)
    i, k, s, t = _ends_of_near_misses(*_pairs_by_grid(cone, sa, sb, np.repeat(p, steps), np.repeat(p, steps)))
    if not len(i):
        return None
    w = owner[i]
    edge = cone.segment_edge[k]
    v = cone.segment_params[k, 0] + t * (cone.segment_params[k, 1] - cone.segment_params[k, 0])
    mu = mus[w, i % steps] + s * (mus[w, i % steps + 1] - mus[w, i % steps])
    base, direction = lo_p[w, :2], ld_p[w, :2]
    for _ in range(NEWTON_STEPS):  # base + mu direction = S(v): linear in mu
        v, sv, dv = cone.section_at(edge, v, p[w])
        sv, dv = sv[:, :2], dv[:, :2]
        g = base + mu[:, None] * direction - sv
        jac = np.stack([direction, -dv], axis=2)
        det = jac[:, 0, 0] * jac[:, 1, 1] - jac[:, 0, 1] * jac[:, 1, 0]
        ok = np.abs(det) > 1e-300
        delta = np.zeros((len(w), 2))
        delta[ok] = np.linalg.solve(jac[ok], g[ok][:, :, None])[:, :, 0]
        mu, v = mu - delta[:, 0], v - delta[:, 1]
    v, sv, _ = cone.section_at(edge, v, p[w])
    good = np.linalg.norm(base + mu[:, None] * direction - sv[:, :2], axis=1) <= 1e-9 * max(cone.size, 1.0)
    return r_idx[w][good], p[w][good], v[good], edge[good]


def _grid_seeds(points, params_u, params_v, o, d, slack=GRID_SLACK, graze=None):
    """Seeds (ray, u, v) where the rays (o, d: (n, 3), unit) cross the triangles of a sampled
    surface: ``points`` (R + 1, C + 1, 3) at the parameters ``params_u`` (R + 1,) by
    ``params_v`` (C + 1,), each cell (i, j) two triangles. Broad phase: each row of cells' box,
    grown by the row's largest step between samples (a bound of the cells' bulge off their
    triangles), against each ray (the slab test), then runs of GRID_RUN cells of the rows the
    ray meets, then the triangles (Moller-Trumbore), their edges widened by ``slack`` so that a
    ray through a triangle's edge is found from both sides (the seeds of one hit made one after
    Newton).

    ``graze`` (R,): a row's distance within which a ray that passes a triangle without crossing
    it is a near miss (a ray grazing the surface between its triangles and itself): such seeds
    come back with ``near`` True, their (u, v) the triangle's point nearest the ray. Returns
    (ray, u, v, near)."""
    rows, cols = points.shape[0] - 1, points.shape[1] - 1
    a, b = points[:-1, :-1], points[1:, :-1]
    c, e = points[:-1, 1:], points[1:, 1:]
    cell_lo = np.minimum(np.minimum(a, b), np.minimum(c, e))
    cell_hi = np.maximum(np.maximum(a, b), np.maximum(c, e))
    step = np.maximum(np.linalg.norm(b - a, axis=2), np.linalg.norm(c - a, axis=2)).max(axis=1)  # (R,)
    grow = (0.5 * step)[:, None]
    row_lo, row_hi = cell_lo.min(axis=1) - grow, cell_hi.max(axis=1) + grow
    runs = np.arange(0, cols, GRID_RUN)
    run_lo = np.minimum.reduceat(cell_lo, runs, axis=1) - grow[:, None]
    run_hi = np.maximum.reduceat(cell_hi, runs, axis=1) + grow[:, None]

    def meets(ro, rd, lo, hi):
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / rd
            t0, t1 = (lo - ro) * inv, (hi - ro) * inv
        t0 = np.where(np.isnan(t0), -np.inf, t0)
        t1 = np.where(np.isnan(t1), np.inf, t1)
        near = np.max(np.minimum(t0, t1), axis=-1)
        far = np.min(np.maximum(t0, t1), axis=-1)
        return (near <= far) & (far >= 0)

    empty = np.zeros(0, int), np.zeros(0), np.zeros(0), np.zeros(0, bool)
    ray, row = np.nonzero(meets(o[:, None, :], d[:, None, :], row_lo[None], row_hi[None]))
    if not len(ray):
        return empty
    out = []
    chunk = 4096
    for start in range(0, len(ray), chunk):
        r, i = ray[start:start + chunk], row[start:start + chunk]
        hit = meets(o[r][:, None, :], d[r][:, None, :], run_lo[i], run_hi[i])  # (k, runs)
        k, run = np.nonzero(hit)
        r, i = r[k], i[k]
        j = (runs[run][:, None] + np.arange(GRID_RUN)[None, :]).reshape(-1)
        r, i = np.repeat(r, GRID_RUN), np.repeat(i, GRID_RUN)
        inside = j < cols
        r, i, j = r[inside], i[inside], j[inside]
        for tri in (0, 1):
            # triangle (a, b, c) with its parameters' corners, or (b, e, c)
            if tri == 0:
                p0, p1, p2 = a[i, j], b[i, j], c[i, j]
                u0, v0, du1, dv1, du2, dv2 = i, j, 1, 0, 0, 1
            else:
                p0, p1, p2 = b[i, j], e[i, j], c[i, j]
                u0, v0, du1, dv1, du2, dv2 = i + 1, j, 0, 1, -1, 1
            e1, e2 = p1 - p0, p2 - p0
            pv = np.cross(d[r], e2)
            det = np.einsum("mi,mi->m", e1, pv)
            with np.errstate(divide="ignore", invalid="ignore"):
                inv = 1.0 / det
                tv = o[r] - p0
                beta = np.einsum("mi,mi->m", tv, pv) * inv
                qv = np.cross(tv, e1)
                gamma = np.einsum("mi,mi->m", d[r], qv) * inv
                lam = np.einsum("mi,mi->m", e2, qv) * inv
                ok = (np.isfinite(inv) & (beta >= -slack) & (gamma >= -slack) & (beta + gamma <= 1 + slack)
                      & (lam >= -slack * np.linalg.norm(e1, axis=1)))
            near = np.zeros(len(r), dtype=bool)
            if graze is not None:
                m = np.flatnonzero(~ok)
                gap, nb, ng = _triangle_gap(p0[m], p1[m], p2[m], o[r[m]], d[r[m]])
                close = gap <= graze[i[m]]
                m = m[close]
                near[m] = True
                beta = np.where(near, 0.0, beta)
                gamma = np.where(near, 0.0, gamma)
                beta[m], gamma[m] = nb[close], ng[close]
            take = ok | near
            if not np.any(take):
                continue
            beta, gamma = np.clip(beta[take], 0.0, 1.0), np.clip(gamma[take], 0.0, 1.0)
            ui = u0[take] + beta * du1 + gamma * du2
            vj = v0[take] + beta * dv1 + gamma * dv2
            out.append((r[take], np.interp(ui, np.arange(rows + 1), params_u), np.interp(vj, np.arange(cols + 1), params_v),
                        near[take]))
    if not out:
        return empty
    return tuple(np.concatenate([x[q] for x in out]) for q in range(4))


def _triangle_gap(p0, p1, p2, o, d):
    """(distance, beta, gamma): how far each ray (o, d, unit) passes from its triangle (p0, p1,
    p2), measured across the ray (in the plane normal to it), and the barycentric coordinates
    of the triangle's point nearest it there (on its boundary: the rays given miss it)."""
    def across(x):
        rel = x - o
        return rel - np.einsum("mi,mi->m", rel, d)[:, None] * d

    a, b, c = across(p0), across(p1), across(p2)
    best = np.full(len(a), np.inf)
    beta, gamma = np.zeros(len(a)), np.zeros(len(a))
    for u, v, to_bg in ((a, b, lambda w: (w, 0.0 * w)), (a, c, lambda w: (0.0 * w, w)),
                        (b, c, lambda w: (1.0 - w, w))):
        e = v - u
        w = np.clip(-np.einsum("mi,mi->m", u, e) / np.maximum(np.einsum("mi,mi->m", e, e), 1e-300), 0.0, 1.0)
        dist = np.linalg.norm(u + w[:, None] * e, axis=1)
        better = dist < best
        nb, ng = to_bg(w)
        best = np.where(better, dist, best)
        beta, gamma = np.where(better, nb, beta), np.where(better, ng, gamma)
    return best, beta, gamma


def _grid_hits(evaluate, points, params_u, params_v, o, d, bounds, size, centre=None):
    """(ray, u, v) of every hit of the rays with the exact surface ``evaluate`` sampled at
    ``points`` over ``params_u`` x ``params_v`` (:func:`_grid_seeds`): the triangles' crossings
    and near misses (within twice the grid's sag, the cells' centres off their corners' mean),
    near misses first brought onto the surface along the ray (Levenberg-Marquardt on the ray's
    distance to X(u, v)), then Newton on X(u, v) = o + l d; and for a hit where the ray runs at
    a shallow angle to the surface (the sine below GRAZE_SINE), its partner across the fold the
    ray grazes (the quadratic model along the direction in (u, v) the ray's distance changes
    least in), which a grazing ray's seeds can all miss."""
    if centre is None:  # (the surface at the cells' centres: a cone's side gives its own, by rows)
        um = 0.5 * (params_u[:-1] + params_u[1:])
        vm = 0.5 * (params_v[:-1] + params_v[1:])
        uu, vv = np.meshgrid(um, vm, indexing="ij")
        centre = evaluate(uu.ravel(), vv.ravel())[0].reshape(len(um), len(vm), 3)
    corners = 0.25 * (points[:-1, :-1] + points[1:, :-1] + points[:-1, 1:] + points[1:, 1:])
    graze = 2.0 * np.linalg.norm(centre - corners, axis=2).max(axis=1) + 1e-9 * max(size, 1.0)
    ray, u, v, near = _grid_seeds(points, params_u, params_v, o, d, graze=graze)
    if not len(ray):
        return ray, u, v
    (ua, ub), (va, vb) = bounds
    if np.any(near):
        nu, nv, ok = _onto_ray(evaluate, o[ray[near]], d[ray[near]], u[near], v[near], bounds, size)
        u[near], v[near] = nu, nv
        keep = ~near
        keep[np.flatnonzero(near)[ok]] = True
        ray, u, v = ray[keep], u[keep], v[keep]
    u, v, ok = _grid_newton(evaluate, o[ray], d[ray], u, v, bounds, size)
    bad = np.flatnonzero(~ok)
    if len(bad):
        # a seed by a fold (the ray nearly tangent there), from which Newton runs off (or onto
        # a bound, the fold's other root on a neighbouring face): again from seeds moved by a
        # hundredth and a tenth of the domain each way, the converged ones kept (their
        # duplicates go with the hits'); the other failures are seeds of the triangles' slack
        # whose hit is elsewhere
        _, fu, fv = evaluate(u[bad], v[bad])
        fn = np.cross(fu, fv)
        bad = bad[np.abs(np.einsum("mi,mi->m", fn, d[ray[bad]])) < GRAZE_SINE * np.maximum(
            np.linalg.norm(fn, axis=1), 1e-300)]
    if len(bad):
        extra = []
        for du, dv in ((0, 1), (0, -1), (1, 0), (-1, 0)):
            for share in (1e-2, 1e-1):
                su = np.clip(u[bad] + du * share * (ub - ua), ua, ub)
                sv = np.clip(v[bad] + dv * share * (vb - va), va, vb)
                su, sv, fine = _grid_newton(evaluate, o[ray[bad]], d[ray[bad]], su, sv, bounds, size)
                extra.append((ray[bad][fine], su[fine], sv[fine]))
        ray, u, v = (np.concatenate([x[ok]] + [e[q] for e in extra]) for q, x in enumerate((ray, u, v)))
    else:
        ray, u, v = ray[ok], u[ok], v[ok]
    # partners of shallow hits across the fold
    x, xu, xv = evaluate(u, v)
    n = np.cross(xu, xv)
    sine = np.abs(np.einsum("mi,mi->m", n, d[ray])) / np.maximum(np.linalg.norm(n, axis=1), 1e-300)
    shallow = np.flatnonzero(sine < GRAZE_SINE)
    if len(shallow):
        r = ray[shallow]
        found = []
        # a partner the grid did not show is within a cell or two of its fold: farther steps
        # (a flat surface, where the model's step runs off) are not tried
        reach = 2.0 * max(np.max(np.diff(params_u)), np.max(np.diff(params_v)))
        for factor in (1.0, 2.0, 0.5):  # (the model's step, and farther and nearer: Newton near a fold is touchy)
            su, sv, step = _partner(evaluate, o[r], d[r], u[shallow], v[shallow], xu[shallow], xv[shallow], bounds,
                                    factor)
            near = np.flatnonzero(np.abs(step) <= factor * reach)
            su, sv, ok = _grid_newton(evaluate, o[r[near]], d[r[near]], su[near], sv[near], bounds, size)
            found.append((r[near][ok], su[ok], sv[ok]))
        ray, u, v = (np.concatenate([x] + [f[q] for f in found]) for q, x in enumerate((ray, u, v)))
    return ray, u, v


def _across(x, o, d):
    rel = x - o
    return rel - np.einsum("mi,mi->m", rel, d)[:, None] * d


def _onto_ray(evaluate, o, d, u, v, bounds, size, steps=40):
    """(u, v, converged): Levenberg-Marquardt on the ray's distance to X(u, v) from the seeds;
    converged where the distance reaches 0 (the ray meets the surface there)."""
    (ua, ub), (va, vb) = bounds
    mu = np.full(len(u), 1e-3)
    x, xu, xv = evaluate(u, v)
    g = _across(x, o, d)
    cost = np.einsum("mi,mi->m", g, g)
    for _ in range(steps):
        ju, jv = _across(xu + o, o, d), _across(xv + o, o, d)  # (the derivatives across the ray)
        a11, a12, a22 = (np.einsum("mi,mi->m", ju, ju), np.einsum("mi,mi->m", ju, jv), np.einsum("mi,mi->m", jv, jv))
        b1, b2 = -np.einsum("mi,mi->m", ju, g), -np.einsum("mi,mi->m", jv, g)
        d11, d22 = a11 * (1 + mu), a22 * (1 + mu)
        det = d11 * d22 - a12 * a12
        with np.errstate(divide="ignore", invalid="ignore"):
            du = (b1 * d22 - a12 * b2) / det
            dv = (d11 * b2 - a12 * b1) / det
        du, dv = np.where(np.isfinite(du), du, 0.0), np.where(np.isfinite(dv), dv, 0.0)
        nu, nv = np.clip(u + du, ua, ub), np.clip(v + dv, va, vb)
        nx, nxu, nxv = evaluate(nu, nv)
        ng = _across(nx, o, d)
        ncost = np.einsum("mi,mi->m", ng, ng)
        better = ncost < cost
        u, v = np.where(better, nu, u), np.where(better, nv, v)
        x, xu, xv = (np.where(better[:, None], a_, b_) for a_, b_ in ((nx, x), (nxu, xu), (nxv, xv)))
        g = np.where(better[:, None], ng, g)
        cost = np.where(better, ncost, cost)
        mu = np.where(better, mu / 3.0, mu * 4.0)
    return u, v, np.sqrt(cost) <= 1e-9 * max(size, 1.0)


def _partner(evaluate, o, d, u, v, xu, xv, bounds, factor=1.0):
    """(u, v, s): the seed of a shallow hit's partner across the fold: along the direction w
    in (u, v) in which the ray's distance to the surface changes least (the smallest singular
    vector of the derivatives across the ray), at s = -2 sigma / (e . H_ww) (times ``factor``)
    by the quadratic model g(s) = s sigma e + s^2 H_ww / 2 of that distance (s inf where the
    surface is flat along w)."""
    (ua, ub), (va, vb) = bounds
    ju, jv = _across(xu + o, o, d), _across(xv + o, o, d)
    a11, a12, a22 = np.einsum("mi,mi->m", ju, ju), np.einsum("mi,mi->m", ju, jv), np.einsum("mi,mi->m", jv, jv)
    # the smaller eigenvalue of [[a11, a12], [a12, a22]] and its eigenvector
    tr, det = a11 + a22, a11 * a22 - a12 * a12
    lam = 0.5 * tr - np.sqrt(np.maximum(0.25 * tr * tr - det, 0.0))
    w = np.stack([a12, lam - a11], axis=1)
    alt = np.stack([lam - a22, a12], axis=1)
    w = np.where((np.linalg.norm(w, axis=1) < np.linalg.norm(alt, axis=1))[:, None], alt, w)
    w /= np.maximum(np.linalg.norm(w, axis=1), 1e-300)[:, None]
    sigma = np.sqrt(np.maximum(lam, 0.0))
    jw = ju * w[:, :1] + jv * w[:, 1:]
    e = jw / np.maximum(np.linalg.norm(jw, axis=1), 1e-300)[:, None]
    scale = np.maximum(ub - ua, vb - va)
    h = 1e-4 * scale
    g0 = _across(evaluate(u, v)[0], o, d)
    gp = _across(evaluate(u + h * w[:, 0], v + h * w[:, 1])[0], o, d)
    gm = _across(evaluate(u - h * w[:, 0], v - h * w[:, 1])[0], o, d)
    hww = (gp - 2.0 * g0 + gm) / h ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        step = -2.0 * factor * sigma / np.einsum("mi,mi->m", e, hww)
    step = np.where(np.isfinite(step), step, np.inf)
    move = np.where(np.isfinite(step), step, 0.0)
    return np.clip(u + move * w[:, 0], ua, ub), np.clip(v + move * w[:, 1], va, vb), step


def _grid_newton(evaluate, o, d, u, v, bounds, size):
    """Newton on X(u, v) = o + l d (``evaluate(u, v)`` -> X, X_u, X_v, (m, 3) each) from the
    seeds, (u, v) kept in ``bounds`` ((u0, u1), (v0, v1)); returns (u, v, converged)."""
    (ua, ub), (va, vb) = bounds
    done = np.zeros(len(u), dtype=bool)
    for _ in range(NEWTON_STEPS):
        todo = np.flatnonzero(~done)
        if not len(todo):
            break
        x, xu, xv = evaluate(u[todo], v[todo])
        w = x - o[todo]
        lam = np.einsum("mi,mi->m", w, d[todo])
        g = w - lam[:, None] * d[todo]  # off the ray
        inv = _inverse3(np.stack([xu, xv, -d[todo]], axis=2))
        step = np.einsum("mij,mj->mi", inv, g)
        bad = ~np.all(np.isfinite(step), axis=1)
        step[bad] = 0.0
        u[todo] = np.clip(u[todo] - step[:, 0], ua, ub)
        v[todo] = np.clip(v[todo] - step[:, 1], va, vb)
        done[todo[bad]] = True
        done[todo[(np.linalg.norm(g, axis=1) <= 1e-13 * size) & (np.abs(step[:, 0]) <= 1e-14) & (
            np.abs(step[:, 1]) <= 1e-14 * max(1.0, vb - va))]] = True
    x, _, _ = evaluate(u, v)
    w = x - o
    off = w - np.einsum("mi,mi->m", w, d)[:, None] * d
    return u, v, np.linalg.norm(off, axis=1) <= 1e-9 * max(size, 1.0)


def _grid_block(cone, o, d):
    """The hits (ray, p, v, edge, point, normal, distance lists) of a cone of a non-planar
    section (a third profile scaling its z along the trajectory): the section is not in the
    plane R_F lives in, so its points are cast as a surface: the exact cone X(p, v) = T(p) +
    A(p) S(v) sampled on a grid (GRID_ROWS along p, GRID_SPAN_POINTS a knot span of each edge),
    its triangles giving the seeds, then Newton on the exact X. A solid's ends are the caps
    GenCone builds for a 3D section (:func:`GenCone.core.cone.ruled_caps`): ruled from the exact
    section's centre (:func:`GenCone.core.cone.section_centre`) placed at that end to the section."""
    size = max(cone.size, 1e-300)
    grid_p = np.linspace(0.0, 1.0, GRID_ROWS + 1)
    origin, maps = cone.placement(grid_p)
    mid_p = 0.5 * (grid_p[:-1] + grid_p[1:])
    origin_m, maps_m = cone.placement(mid_p)
    h = 1e-5
    out = []

    def side(edge):
        def evaluate(p, v):
            # X_p by a one-sided difference: Newton's steps need it roughly, the hit's residual
            # is the exact X's (and its normal is _surface's, by central differences)
            e = np.full(len(v), edge)
            v, s, ds = cone.section_at(e, v, p)
            hp = np.where(p + h <= 1.0, h, -h)
            s1 = s if cone.morph is None else cone.section_at(e, v, p + hp)[1]  # a morph's section moves
            tp, mp = cone.placement(p)
            t1, m1 = cone.placement(p + hp)
            x = tp + np.einsum("mij,mj->mi", mp, s)
            xp = (t1 + np.einsum("mij,mj->mi", m1, s1) - x) / hp[:, None]
            return x, xp, np.einsum("mij,mj->mi", mp, ds)
        return evaluate

    def params_of(edge):
        lo, hi = cone.domains[edge]
        knots = cone.edge_knots[edge]
        return np.concatenate([np.linspace(a, b, GRID_SPAN_POINTS, endpoint=False) for a, b in zip(knots[:-1], knots[1:])]
                              + [[hi]])

    for edge, (lo, hi) in enumerate(cone.domains):
        vs = params_of(edge)
        rows = np.repeat(grid_p, len(vs))
        _, s, _ = cone.section_at(np.full(len(rows), edge), np.tile(vs, len(grid_p)), rows)  # (a morph's at each p)
        points = origin[:, None, :] + np.einsum("rij,rcj->rci", maps, s.reshape(len(grid_p), len(vs), 3))
        # the cells' centres, placed a row at a time (a placement per point would cost a profile
        # inversion each)
        vm = 0.5 * (vs[:-1] + vs[1:])
        rows_m = np.repeat(mid_p, len(vm))
        _, sm, _ = cone.section_at(np.full(len(rows_m), edge), np.tile(vm, len(mid_p)), rows_m)
        centre = origin_m[:, None, :] + np.einsum("rij,rcj->rci", maps_m, sm.reshape(len(mid_p), len(vm), 3))
        ray, p, v = _grid_hits(side(edge), points, grid_p, vs, o, d, ((0.0, 1.0), (lo, hi)), size, centre)
        if not len(ray):
            continue
        e = np.full(len(ray), edge)
        point, normal = _surface(cone, p, v, e)
        out.append((ray, p, v, e, point, normal))
    spec = cone.spec
    if spec.solid and spec.section.closed and not spec.trajectory.closed:
        for which, pc in ((-1, 0.0), (-2, 1.0)):
            if not cone.caps[-1 - which]:
                continue
            t_end, m_end = cone.placement(np.array([pc]))
            centre = t_end[0] + m_end[0] @ section_centre(end_section(spec, pc == 1.0))
            x = spec.profile.evaluate(np.array([pc, pc + (1e-6 if pc == 0 else -1e-6)]))[0]
            into = np.sign(x[1] - x[0])
            axis = cone.sampler.frames.at(np.array([float(np.clip(x[0], 0.0, 1.0)) * spec.trajectory.length]))[0, :, 2]
            for edge, (lo, hi) in enumerate(cone.domains):
                def evaluate(w, v, edge=edge, pc=pc):
                    _, s, ds = cone.section_at(np.full(len(v), edge), v, np.full(len(v), pc))
                    rim = t_end[0] + np.einsum("ij,mj->mi", m_end[0], s)
                    return centre + w[:, None] * (rim - centre), rim - centre, w[:, None] * np.einsum(
                        "ij,mj->mi", m_end[0], ds)
                vs = params_of(edge)
                ws = np.linspace(0.0, 1.0, GRID_SPAN_POINTS + 1)
                rim = evaluate(np.ones(len(vs)), vs)[0]
                points = centre + ws[:, None, None] * (rim - centre)[None]
                ray, w, v = _grid_hits(evaluate, points, ws, vs, o, d, ((0.0, 1.0), (lo, hi)), size)
                if not len(ray):
                    continue
                point, xw, xv = evaluate(w, v)
                normal = np.cross(xw, xv)
                length = np.linalg.norm(normal, axis=1)
                normal = np.where(length[:, None] > 0, normal / np.maximum(length, 1e-300)[:, None], axis[None])
                flip = np.sign(normal @ axis) != -into
                normal[flip] *= -1.0
                out.append((ray, np.full(len(ray), pc), np.full(len(ray), np.nan), np.full(len(ray), which), point,
                            normal))
    return out


def _rays(origins, directions):
    """The rays as (n, 3) arrays of origins and unit directions, refused by name when bad."""
    o_all = np.atleast_2d(np.asarray(origins, dtype=float))
    d_all = np.atleast_2d(np.asarray(directions, dtype=float))
    if o_all.shape != d_all.shape or o_all.shape[1] != 3:
        raise InputError("rays need as many origins as directions, each three coordinates (got %s and %s)" % (
            o_all.shape, d_all.shape))
    lengths = np.linalg.norm(d_all, axis=1)
    if np.any(lengths <= 0) or not np.all(np.isfinite(lengths)) or not np.all(np.isfinite(o_all)):
        raise InputError("a ray has a zero or non-finite direction or origin (ray %d)" % int(np.flatnonzero(
            (lengths <= 0) | ~np.isfinite(lengths) | ~np.all(np.isfinite(o_all), axis=1))[0]))
    return o_all, d_all / lengths[:, None]


def intersect(spec, origins, directions, prepared=None, caps=(True, True)):
    """Every hit of the rays (``origins``, ``directions``: (n, 3), or one ray as (3,)) with the
    exact cone of ``spec`` ahead of their origins, as :class:`RayHits`. ``caps``: whether a
    solid's start and end caps are there (a branch's end at a junction has none)."""
    o_all, d_all = _rays(origins, directions)
    cone = _Cone(spec, prepared)
    cone.caps = tuple(bool(c) for c in caps)
    blocks = [_intersect_block(cone, o_all[k:k + BLOCK], d_all[k:k + BLOCK]) for k in range(0, len(o_all), BLOCK)]
    if not blocks:
        return RayHits(*(np.zeros((0, 3)) if j in (2, 3) else np.zeros(0, dtype=int if j in (0, 5) else float)
                         for j in range(7)))
    offsets = np.arange(0, len(o_all), BLOCK)
    return RayHits(*(np.concatenate([b.ray + off for b, off in zip(blocks, offsets)]) if j == 0 else
                     np.concatenate([getattr(b, f) for b in blocks])
                     for j, f in enumerate(("ray", "distance", "point", "normal", "p", "edge", "v"))))


def _intersect_block(cone, o_all, d_all):
    """:func:`intersect` on one block of unit rays."""
    spec = cone.spec
    if not cone.planar:
        found = _grid_block(cone, o_all, d_all)
        return _sorted_hits(cone, [f[0] for f in found],
                            [np.einsum("mi,mi->m", f[4] - o_all[f[0]], d_all[f[0]]) for f in found],
                            [f[4] for f in found], [f[5] for f in found], [f[1] for f in found],
                            [f[3] for f in found], [f[2] for f in found])
    n = len(o_all)
    margin = REFINE_SHARE * cone.size
    # the ray's curve on the uniform p grid, every ray at once
    grid = cone.grid
    lo, ld = cone.grid_rays(grid, o_all, d_all)
    pts, _, slope = _projected(lo, ld)
    sa, sb = slope[:, :-1].reshape(-1), slope[:, 1:].reshape(-1)
    r_idx = np.repeat(np.arange(n), SAMPLES)
    p0, p1 = np.tile(grid[:-1], n), np.tile(grid[1:], n)
    a, b = pts[:, :-1].reshape(-1, 2), pts[:, 1:].reshape(-1, 2)
    # steps near the section are halved until they are short next to it, and so are the steps
    # over a pole of R_F (the ray parallel to a plane between them: R_F runs off to infinity and
    # back from the other side, so its chord says nothing); at the last halving a pole's step is
    # dropped, the finite steps beside it kept (a ray in a section plane: _in_plane_hits)
    seeds = []
    for depth in range(MAX_DEPTH + 1):
        pole = np.sign(sa) != np.sign(sb)
        keep = (_near_box(a, b, cone.box, margin) & ~pole) | (pole & (depth < MAX_DEPTH))
        r_idx, p0, p1, a, b, sa, sb, pole = (x[keep] for x in (r_idx, p0, p1, a, b, sa, sb, pole))
        long = pole | (np.linalg.norm(b - a, axis=1) > margin)
        if depth == MAX_DEPTH:
            long[:] = False
        seeds.append((r_idx[~long], p0[~long], p1[~long], a[~long], b[~long]))
        r_idx, p0, p1, a, b, sa, sb = (x[long] for x in (r_idx, p0, p1, a, b, sa, sb))
        if not len(r_idx):
            break
        mid = 0.5 * (p0 + p1)
        m, _ = cone.plane_points(mid, o_all[r_idx], d_all[r_idx])
        sm = cone.last_slope
        r_idx = np.concatenate([r_idx, r_idx])
        p0, p1 = np.concatenate([p0, mid]), np.concatenate([mid, p1])
        a, b = np.concatenate([a, m]), np.concatenate([m, b])
        sa, sb = np.concatenate([sa, sm]), np.concatenate([sm, sb])
    r_idx, p0, p1, a, b = (np.concatenate([s[j] for s in seeds]) for j in range(5))
    extra = _in_plane_hits(cone, o_all, d_all, grid, lo, ld)
    i, k, s, t = _pairs_by_grid(cone, a, b, p0, p1)
    graze = s < 0
    # and the crossings at a shallow angle: a grazing ray's curve can cross the polyline twice
    # near a vertex, both seeds then leading Newton to one of its two hits
    ray_dir = b[i] - a[i]
    seg = cone.segments(0)[k] if cone.morph is None else None
    if seg is not None:
        sec_dir = seg[:, 1] - seg[:, 0]
        sine = np.abs(ray_dir[:, 0] * sec_dir[:, 1] - ray_dir[:, 1] * sec_dir[:, 0]) / np.maximum(
            np.linalg.norm(ray_dir, axis=1) * np.linalg.norm(sec_dir, axis=1), 1e-300)
        shallow = ~graze & (sine < GRAZE_SINE)
    else:
        shallow = np.zeros(len(i), dtype=bool)
    seeded = graze | shallow
    if np.any(seeded):  # the near misses' seeds, two each, from the section's tangency to the ray's curve
        gi, gk = i[seeded], k[seeded]
        gv = cone.segment_params[gk, 0] + np.clip(t[seeded], 0.0, 1.0) * (
            cone.segment_params[gk, 1] - cone.segment_params[gk, 0])
        gp, gv = _graze_seeds(cone, a[gi], b[gi], p0[gi], p1[gi], cone.segment_edge[gk], gv)
        i, k, s, t = i[~graze], k[~graze], s[~graze], t[~graze]
    hit_ray = r_idx[i]
    p = p0[i] + s * (p1[i] - p0[i])
    edge = cone.segment_edge[k]
    v = cone.segment_params[k, 0] + t * (cone.segment_params[k, 1] - cone.segment_params[k, 0])
    if np.any(seeded):
        hit_ray = np.r_[hit_ray, np.tile(r_idx[gi], 2)]
        p, v, edge = np.r_[p, gp], np.r_[v, gv], np.r_[edge, np.tile(cone.segment_edge[gk], 2)]
    if cone.morph is not None:
        more = _near_section_seeds(cone, pts, grid)
        hit_ray, p, v, edge = (np.concatenate([x, y]) for x, y in zip((hit_ray, p, v, edge), more))
    p, v, ok = _newton(cone, o_all[hit_ray], d_all[hit_ray], p, v, edge)
    hit_ray, p, v, edge = hit_ray[ok], p[ok], v[ok], edge[ok]
    if extra is not None:
        hit_ray, p, v, edge = (np.concatenate([x, y]) for x, y in zip((hit_ray, p, v, edge), extra))
    point, normal = _surface(cone, p, v, edge)
    distance = np.einsum("mi,mi->m", point - o_all[hit_ray], d_all[hit_ray])
    rays, dists, points, normals, ps, edges, vs = [hit_ray], [distance], [point], [normal], [p], [edge], [v]
    if spec.solid and spec.section.closed and not spec.trajectory.closed:
        for which, pc in ((-1, 0.0), (-2, 1.0)):
            if not cone.caps[-1 - which]:
                continue
            cap, lam = cone.plane_points(np.full(n, pc), o_all, d_all)
            inside = cone.inside(cap, pc)
            if not np.any(inside):
                continue
            at = np.flatnonzero(inside)
            origin, maps = cone.placement(np.full(len(at), pc))
            nrm = maps[:, :, 2].copy()  # the plane's unit normal
            x = spec.profile.evaluate(np.array([pc, pc + (1e-6 if pc == 0 else -1e-6)]))[0]
            into = np.sign(x[1] - x[0])  # +1: the solid lies along the trajectory's tangent from this cap
            along = cone.sampler.frames.at(np.full(len(at), float(np.clip(x[0], 0.0, 1.0)) * spec.trajectory.length))
            tangent = np.einsum("mi,mi->m", nrm, along[:, :, 2])
            nrm *= (-np.sign(tangent) * into)[:, None]
            nrm /= np.linalg.norm(nrm, axis=1)[:, None]
            pts3 = o_all[at] + lam[at, None] * d_all[at]
            rays.append(at)
            dists.append(lam[at])
            points.append(pts3)
            normals.append(nrm)
            ps.append(np.full(len(at), pc))
            edges.append(np.full(len(at), which))
            vs.append(np.full(len(at), np.nan))
    return _sorted_hits(cone, rays, dists, points, normals, ps, edges, vs)


def _sorted_hits(cone, rays, dists, points, normals, ps, edges, vs):
    """The hits (lists of arrays) ahead of their rays, sorted by ray and distance, each kept once."""
    if not rays:
        return RayHits(*(np.zeros((0, 3)) if j in (2, 3) else np.zeros(0, dtype=int if j in (0, 5) else float)
                         for j in range(7)))
    ray_all = np.concatenate(rays)
    dist_all = np.concatenate(dists)
    point_all, normal_all = np.concatenate(points), np.concatenate(normals)
    p_all, edge_all, v_all = np.concatenate(ps), np.concatenate(edges), np.concatenate(vs)
    ahead = dist_all >= -1e-12 * max(cone.size, 1.0)
    ray_all, dist_all, point_all, normal_all, p_all, edge_all, v_all = (
        x[ahead] for x in (ray_all, dist_all, point_all, normal_all, p_all, edge_all, v_all))
    order = np.lexsort((dist_all, ray_all))
    ray_all, dist_all, point_all, normal_all, p_all, edge_all, v_all = (
        x[order] for x in (ray_all, dist_all, point_all, normal_all, p_all, edge_all, v_all))
    # one hit found from two seeds (neighbouring segments, a corner of the section): kept once
    keep = np.ones(len(ray_all), dtype=bool)
    keep[1:] = ~((np.diff(ray_all) == 0) & (np.abs(np.diff(dist_all)) <= 1e-9 * max(cone.size, 1.0))
                 & (np.linalg.norm(np.diff(point_all, axis=0), axis=1) <= 1e-9 * max(cone.size, 1.0)))
    return RayHits(ray_all[keep], dist_all[keep], point_all[keep], normal_all[keep], p_all[keep], edge_all[keep],
                   v_all[keep])


# --------------------------------------------------------------------------- branched cones


@dataclass
class Patch:
    """A polynomial tensor-product B-spline patch as rays meet it (a junction's bridge or a
    hole fill's quad, which are the junction's exact surfaces): degrees, full knot vectors and
    poles (n_u, n_v, 3)."""

    u_degree: int
    u_knots: np.ndarray
    v_degree: int
    v_knots: np.ndarray
    poles: np.ndarray

    def evaluate(self, u, v):
        """Points and first derivatives (m, 3) each at the parameters (m,)."""
        pu, pv = self.u_degree, self.v_degree
        nu, nv = self.poles.shape[:2]
        u = np.clip(np.asarray(u, float), self.u_knots[pu], self.u_knots[nu])
        v = np.clip(np.asarray(v, float), self.v_knots[pv], self.v_knots[nv])
        su, sv = find_span(self.u_knots, pu, nu, u), find_span(self.v_knots, pv, nv, v)
        bu = basis_derivatives(self.u_knots, pu, su, u, 1)  # (m, 2, pu + 1)
        bv = basis_derivatives(self.v_knots, pv, sv, v, 1)
        iu = su[:, None] - pu + np.arange(pu + 1)[None, :]
        iv = sv[:, None] - pv + np.arange(pv + 1)[None, :]
        local = self.poles[iu[:, :, None], iv[:, None, :]]  # (m, pu + 1, pv + 1, 3)
        x = np.einsum("mi,mj,mijk->mk", bu[:, 0], bv[:, 0], local)
        xu = np.einsum("mi,mj,mijk->mk", bu[:, 1], bv[:, 0], local)
        xv = np.einsum("mi,mj,mijk->mk", bu[:, 0], bv[:, 1], local)
        return x, xu, xv

    def grid(self):
        """Sample parameters along u and v: GRID_SPAN_POINTS a knot span."""
        out = []
        for degree, knots, n in ((self.u_degree, self.u_knots, self.poles.shape[0]),
                                 (self.v_degree, self.v_knots, self.poles.shape[1])):
            k = np.unique(knots[degree:n + 1])
            out.append(np.concatenate([np.linspace(a, b, GRID_SPAN_POINTS, endpoint=False)
                                       for a, b in zip(k[:-1], k[1:])] + [[k[-1]]]))
        return out

    @property
    def bounds(self):
        nu, nv = self.poles.shape[:2]
        return (self.u_knots[self.u_degree], self.u_knots[nu]), (self.v_knots[self.v_degree], self.v_knots[nv])


def _bezier_points(poles, t):
    from math import comb

    poles = np.asarray(poles, float)
    n = len(poles) - 1
    basis = np.array([comb(n, k) * t ** k * (1 - t) ** (n - k) for k in range(n + 1)]).T
    return basis @ poles


class Region:
    """A planar face bounded by Bezier curves (the planar junction's holes: their plane holds
    them by construction), its boundary taken as a polyline of REGION_POINTS points a curve for
    the inside test."""

    def __init__(self, curves):
        pieces = [_bezier_points(c, np.linspace(0.0, 1.0, REGION_POINTS + 1)) for c in curves]
        loop = [pieces[0]]
        rest = pieces[1:]
        while rest:  # chain the curves head to tail, turning those that run the other way
            end = loop[-1][-1]
            k = int(np.argmin([min(np.linalg.norm(c[0] - end), np.linalg.norm(c[-1] - end)) for c in rest]))
            c = rest.pop(k)
            loop.append(c if np.linalg.norm(c[0] - end) <= np.linalg.norm(c[-1] - end) else c[::-1])
        points = np.concatenate([c[:-1] for c in loop])
        self.centre = points.mean(axis=0)
        _, _, vt = np.linalg.svd(points - self.centre)
        self.axes, self.normal = vt[:2], vt[2]
        self.polygon = (points - self.centre) @ self.axes.T

    def hits(self, o, d):
        """(ray, distance, point) of the rays through the region."""
        with np.errstate(divide="ignore", invalid="ignore"):
            lam = ((self.centre - o) @ self.normal) / (d @ self.normal)
        at = np.flatnonzero(np.isfinite(lam))
        x = o[at] + lam[at, None] * d[at]
        q = (x - self.centre) @ self.axes.T
        poly = np.vstack([self.polygon, self.polygon[:1]])
        x0, y0, x1, y1 = poly[:-1, 0], poly[:-1, 1], poly[1:, 0], poly[1:, 1]
        px, py = q[:, 0:1], q[:, 1:2]
        with np.errstate(divide="ignore", invalid="ignore"):
            crosses = ((y0 > py) != (y1 > py)) & (px < x0 + (py - y0) * (x1 - x0) / (y1 - y0))
        inside = np.sum(crosses, axis=1) % 2 == 1
        return at[inside], lam[at][inside], x[inside]


class Union:
    """The exact surface of a branched cone for rays: its branches' cones (``cones``: (spec,
    (start cap, end cap)), each without the caps its junctions replace), its junctions' patches
    (bridges and hole-fill quads, :class:`Patch`) and planar holes (:class:`Region`). Every
    hit of the rays with them, as :class:`RayHits` (``edge`` -3 on a patch, -4 on a planar hole,
    ``p`` and ``v`` a patch's parameters). The patches' normals are turned outward by the parity
    of one ray from each off its surface (an even number of crossings ahead: outside)."""

    def __init__(self, cones, patches=(), regions=()):
        self.cones = list(cones)
        self.patches = list(patches)
        self.regions = list(regions)
        self._signs = None
        self.tolerance = max([float(spec.tolerance) for spec, _ in self.cones] or [1e-3])
        boxes = [np.concatenate([p.poles.reshape(-1, 3) for p in self.patches])] if self.patches else []
        self.size = float(np.max(np.ptp(np.concatenate(boxes), axis=0))) if boxes else 1.0

    def _raw(self, o, d, signs):
        found = []
        for spec, caps in self.cones:
            found.append(intersect(spec, o, d, caps=caps))
        for index, patch in enumerate(self.patches):
            us, vs = patch.grid()
            uu, vv = np.meshgrid(us, vs, indexing="ij")
            points = patch.evaluate(uu.ravel(), vv.ravel())[0].reshape(len(us), len(vs), 3)
            ray, u, v = _grid_hits(patch.evaluate, points, us, vs, o, d, patch.bounds, self.size)
            if not len(ray):
                continue
            x, xu, xv = patch.evaluate(u, v)
            n = np.cross(xu, xv)
            n /= np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]
            n *= signs[index]
            dist = np.einsum("mi,mi->m", x - o[ray], d[ray])
            found.append(RayHits(ray, dist, x, n, u, np.full(len(ray), -3), v))
        for index, region in enumerate(self.regions):
            ray, dist, x = region.hits(o, d)
            n = np.tile(region.normal * signs[len(self.patches) + index], (len(ray), 1))
            found.append(RayHits(ray, dist, x, n, np.full(len(ray), np.nan), np.full(len(ray), -4),
                                 np.full(len(ray), np.nan)))
        hits = _sorted_hits(self, [h.ray for h in found], [h.distance for h in found], [h.point for h in found],
                            [h.normal for h in found], [h.p for h in found], [h.edge for h in found],
                            [h.v for h in found])
        # a ray through a seam between a branch's exact cone and a junction's patch (whose edge is
        # the built cone's, within its Tolerance of the exact one) meets both: one hit
        junction = hits.edge <= -3
        same = np.zeros(len(hits.ray), dtype=bool)
        same[1:] = ((np.diff(hits.ray) == 0) & (junction[1:] != junction[:-1])
                    & (np.linalg.norm(np.diff(hits.point, axis=0), axis=1) <= SEAM_SHARE * self.tolerance))
        keep = ~same
        return RayHits(*(getattr(hits, f)[keep] for f in ("ray", "distance", "point", "normal", "p", "edge", "v")))

    def signs(self):
        """+1 or -1 per patch and region: the sign that turns its natural normal outward."""
        if self._signs is None:
            ones = np.ones(len(self.patches) + len(self.regions))
            origins, directions = [], []
            for patch in self.patches:
                (u0, u1), (v0, v1) = patch.bounds
                x, xu, xv = patch.evaluate(np.array([0.5 * (u0 + u1)]), np.array([0.5 * (v0 + v1)]))
                n = np.cross(xu, xv)[0]
                n /= np.linalg.norm(n)
                origins.append(x[0] + 1e-7 * self.size * n)
                directions.append(n + 0.0123 * np.cross(n, [0.6, 0.8, 0.0]))  # off any symmetry plane
            for region in self.regions:
                origins.append(region.centre + 1e-7 * self.size * region.normal)
                directions.append(region.normal + 0.0123 * np.cross(region.normal, [0.6, 0.8, 0.0]))
            if origins:
                o, d = _rays(origins, directions)
                hits = self._raw(o, d, ones)
                counts = np.bincount(hits.ray, minlength=len(origins))
                self._signs = np.where(counts % 2 == 1, -1.0, 1.0)
            else:
                self._signs = ones
        return self._signs

    def intersect(self, origins, directions):
        o, d = _rays(origins, directions)
        return self._raw(o, d, self.signs())
