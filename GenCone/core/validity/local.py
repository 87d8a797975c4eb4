"""The local fold (thesis IV.3-IV.4, sharpened): neighbouring sections crossing each other.

The sweep map F(p, w) = T(p) + A(p) w is locally one-to-one while the velocity of every
section point across its plane, dF/dp . n(p), keeps the sign of the spine's, T'(p) . n(p).
With x(p) the section's abscissa along the trajectory, dF/dp = x'(p) dF/dx + dF/dp|x, and the
part at a fixed abscissa (the profile's scales, a twist along the profile, a morphing planar
section) moves the points within their plane, so for planar sections the ratio of the two
velocities is

    ratio(p, w) = (T_x . n + (A_x w) . n) / (T_x . n) = 1 + beta(p) . w

(x-derivatives at a fixed p): for a section in the normal plane 1 - kappa (w . N), which is 0
where the section reaches the centre of curvature. The same formula covers mitred corners
(the sheared sections), twist, the frames' roll, orientation keys and morphing; a third profile
or an orientation along the profile tilt the section at a fixed abscissa, which adds
(A_p w) . n / (x' T_x . n). The ratio is linear in w, so its least value over the section is the
least of a linear function on the section's boundary curves (exact curves, or the morph's
B-splines): found at dense samples of each curve, then by Newton on the curve. It is judged at
every placed row and halfway between rows, then refined in p (successive parabolas) at each
local minimum.

A fat section on the convex side passes; the thesis' circumscribed-radius test would refuse
it. The margin is a distance, not a tuned ratio: the section must stay farther than the cone's
Tolerance from the line where the ratio vanishes (the built surface is only within Tolerance of
the exact one), which in ratio units is Tolerance times the ratio's gradient across the plane.
"""

import numpy as np

from ..bspline import Nurbs, PolyCurve
from ..linalg import cross, unit
from .findings import finding
from .rows import curve_params

# Fourth-order differences on five points (offsets in steps, weights of f / step): centred,
# and forward at a break of the frames or an end of the trajectory (backward: both negated).
_OFFSETS = np.array([[0.0, -2.0, -1.0, 1.0, 2.0], [0.0, 1.0, 2.0, 3.0, 4.0], [0.0, -1.0, -2.0, -3.0, -4.0]])
_WEIGHTS = np.array([[0.0, 1.0, -8.0, 8.0, -1.0], [-25.0, 48.0, -36.0, 16.0, -3.0],
                     [25.0, -48.0, 36.0, -16.0, 3.0]]) / 12.0
# The step of the differences, in units of x (the trajectory's length) and of p. Truncation:
# (h w)^4 / 30 centred, (h w)^4 / 5 one-sided, for a placement turning w radians per unit; below
# 1e-12 wherever the trajectory bends with a radius over a thousandth of its length (h w <= 1e-3).
# Rounding: 1.5 eps |T| / h of the spine's speed, below 2e-8 for a cone within a hundred of its
# lengths of the origin. Both are far below the margin they are compared with (Tolerance over
# the radius of the bend: 3e-5 for 1e-3 mm on a bend of 30 mm).
_STEP = 1e-6
# Newton steps on a boundary curve from a sample's neighbourhood: quadratic convergence from
# the samples' spacing (8 or more a knot span, 24 or more a curve) reaches rounding in four.
_NEWTON = 6
# Successive parabolas in p at each local minimum of the sampled ratios: the ratio is smooth at
# the rows' spacing, and the parabolas converge superlinearly from there.
_PARABOLAS = 4


def local_folds(rows):
    """(findings, runs) where neighbouring sections cross each other: the findings, at most
    four, one per run of profile parameters where the least ratio of a section falls below its
    margin, at its worst; the runs (n, 2), every one's first and last p (the global looks
    leave out what is near them: the fold's consequences)."""
    spec = rows.spec
    boundary = _Boundary(rows)
    joints = _joints(rows)
    samples, seg = [], []
    for k, ((a, b), p) in enumerate(zip(rows.segments, rows.row_p)):
        both = np.union1d(p, 0.5 * (p[:-1] + p[1:]))
        samples.append(both)
        seg.append(np.full(len(both), k))
    ps, seg = np.concatenate(samples), np.concatenate(seg)
    judged = _judge(rows, boundary, joints, ps, seg)
    ps, seg, judged = _refine(rows, boundary, joints, ps, seg, judged)
    bad_runs, runs = [], []
    for k in range(len(rows.segments)):
        at = np.flatnonzero(seg == k)
        if not len(at):
            continue
        bad = judged["g"][at] < 0
        edges = np.flatnonzero(np.diff(np.r_[0, bad.astype(int), 0]))
        for start, stop in zip(edges[::2], edges[1::2]):
            bad_runs.append(at[start + int(np.argmin(judged["g"][at[start:stop]]))])
            runs.append((ps[at[start]], ps[at[stop - 1]]))
    out = []
    for i in bad_runs[:4]:
        p = float(ps[i])
        x = float(np.clip(spec.profile.evaluate(np.array([p]))[0][0], 0, 1))
        s = x * rows.length
        d = spec.trajectory.evaluate(np.array([s]), 2)
        v = np.linalg.norm(d[1][0])
        tangent = d[1][0] / max(v, 1e-300)
        kvec = (d[2][0] - np.dot(d[2][0], tangent) * tangent) / max(v * v, 1e-300)
        kappa = float(np.linalg.norm(kvec))
        corner = _near_corner(rows, s)
        if corner is not None:
            message = ("the sections sheared onto the miter plane of the corner at s=%.6g mm cross each other near "
                       "p=%.4g (x=%.4g, s=%.6g mm): the section is too large for that corner and the edges next to "
                       "it; shrink the profile there, lengthen the edges or round the corner" % (corner, p, x, s))
        elif kappa * rows.size > 1e-6:
            reach = float(np.dot(judged["reach"][i], kvec / kappa))
            message = ("the section reaches the centre of curvature at p=%.4g (x=%.4g, s=%.6g mm): the trajectory "
                       "bends with radius %.4g mm there but the section extends %.4g mm towards the inside of the "
                       "bend, so the cone folds through itself; reduce the profile there or smooth the trajectory"
                       % (p, x, s, 1 / kappa, reach))
        else:
            message = ("neighbouring sections cross each other at p=%.4g (x=%.4g, s=%.6g mm): the section turns "
                       "(twist, orientation or frame) too fast for its size there, so the cone folds through "
                       "itself; slow the turn down or shrink the profile there" % (p, x, s))
        out.append(finding("local-overlap", message, p=p, x=x, s=s))
    return out, np.array(runs).reshape(-1, 2)


def _joints(rows):
    """Abscissas x where the placement is not smooth along the trajectory (its joints and the
    frames' breaks, orientation keys along it), with its ends 0 and 1."""
    spec = rows.spec
    joints = [spec.trajectory.breaks / rows.length, np.asarray(rows.sampler.frames.breaks, dtype=float) / rows.length,
              np.array([0.0, 1.0])]
    if spec.orientation is not None and spec.twist_along == "Trajectory":
        joints.append(np.asarray(spec.orientation.breaks, dtype=float))
    return np.unique(np.concatenate(joints))


def _stencil(at, side, cuts):
    """(offsets (m, 5), weights (m, 5), step (m,)) of differences at ``at`` that stay between
    the ``cuts`` (sorted, covering ``at``): centred where there is room, else forward or
    backward away from the nearer cut; on a cut, towards ``side`` (> 0: forward)."""
    last = len(cuts) - 1
    i = np.clip(np.searchsorted(cuts, at), 1, last)  # cuts[i - 1] <= at <= cuts[i]
    nearest = np.where(at - cuts[i - 1] <= cuts[i] - at, i - 1, i)
    on = np.abs(cuts[nearest] - at) <= 1e-12
    # room behind and ahead: to the neighbouring cuts (of the cut itself when on one)
    before = np.where(on, np.maximum(nearest - 1, 0), i - 1)
    after = np.where(on, np.minimum(nearest + 1, last), i)
    behind = np.where(on & (nearest == 0), 0.0, at - cuts[before])
    ahead = np.where(on & (nearest == last), 0.0, cuts[after] - at)
    centred = ~on & (behind >= 2.0 * _STEP) & (ahead >= 2.0 * _STEP)
    forward = np.where(on, (side > 0) | (nearest == 0), behind < ahead) & ~centred & ~(on & (nearest == last))
    kind = np.where(centred, 0, np.where(forward, 1, 2))
    room = np.where(centred, np.minimum(behind, ahead), np.where(forward, ahead, behind))
    step = np.minimum(_STEP, np.maximum(room, 1e-300) / 8.0)
    return _OFFSETS[kind], _WEIGHTS[kind], step


def _judge(rows, boundary, joints, ps, seg):
    """The least ratio over the section at each profile parameter ``ps`` (of face ``seg``)
    against its margin: arrays "g" (ratio less margin; +inf where the section has no plane),
    "reach" (the worst point's offset from the spine, world)."""
    spec, sampler = rows.spec, rows.sampler
    m = len(ps)
    xs = np.clip(spec.profile.evaluate(ps)[0], 0.0, 1.0)
    # on a joint, differences from the side of the face's neighbouring sample
    last = np.r_[seg[1:] != seg[:-1], True]
    side = np.where(last, np.r_[xs[:1], xs[:-1]] - xs, np.r_[xs[1:], xs[-1:]] - xs)
    offsets, weights, step = _stencil(xs, side, joints)
    origin, maps = sampler.placement(np.repeat(ps, 5), (xs[:, None] + offsets * step[:, None]).ravel())
    origin, maps = origin.reshape(m, 5, 3), maps.reshape(m, 5, 3, 3)
    t_x = np.einsum("mk,mkd->md", weights, origin) / step[:, None]
    a_x = np.einsum("mk,mkij->mij", weights, maps) / step[:, None, None]
    a0 = maps[:, 0]
    normal = unit(cross(a0[:, :, 0], a0[:, :, 1]))
    speed = np.sum(t_x * normal, axis=1)  # the spine's velocity across the plane, per unit x
    judged = (np.linalg.norm(normal, axis=1) > 0.5) & (speed != 0)
    speed = np.where(judged, speed, 1.0)
    beta = np.einsum("mij,mi->mj", a_x, normal) / speed[:, None]
    extra = None
    if spec.profile3 is not None or (spec.orientation is not None and spec.twist_along == "Profile"):
        tilt, extra = _tilt(rows, ps, seg, xs, a0, normal, speed)
        beta = beta + tilt
    ratio, where = boundary.least(ps, beta, extra)
    # the margin: Tolerance times the ratio's gradient across the plane (world units)
    gradient = np.einsum("mij,mi->mj", np.linalg.pinv(a0[:, :, :2]), beta[:, :2])
    margin = max(rows.tol, 1e-9 * rows.size) * np.linalg.norm(gradient, axis=1)
    return {"g": np.where(judged, ratio - margin, np.inf), "reach": np.einsum("mij,mj->mi", a0, where)}


def _tilt(rows, ps, seg, xs, a0, normal, speed):
    """The across-plane velocity at a fixed abscissa over the spine's (x' T_x . n), from
    differences in p at fixed x within each face: its coefficient on w (m, 3), and for a
    morphing section the term of its poles' velocities (m, K) (else None)."""
    spec, sampler = rows.spec, rows.sampler
    m = len(ps)
    bounds = np.array([a for a, _ in rows.segments] + [rows.segments[-1][1]])
    side = np.where(np.r_[seg[1:] != seg[:-1], True], -1.0, 1.0)
    offsets, weights, step = _stencil(ps, side, bounds)
    at = (ps[:, None] + offsets * step[:, None]).ravel()
    maps = sampler.placement(at, np.repeat(xs, 5))[1].reshape(m, 5, 3, 3)
    a_p = np.einsum("mk,mkij->mij", weights, maps) / step[:, None, None]
    x_p = np.einsum("mk,mk->m", weights, spec.profile.evaluate(at)[0].reshape(m, 5)) / step
    # where x' = 0 the section only grows or turns in place at an isolated p: its neighbours judge
    per = np.where(x_p != 0, 1.0 / np.where(x_p != 0, x_p, 1.0), 0.0) / speed
    tilt = np.einsum("mij,mi->mj", a_p, normal) * per[:, None]
    if sampler.morph is None:
        return tilt, None
    poles = sampler.morph.tracks_poles(at).reshape((m, 5) + sampler.morph.tracks_poles(ps[:1]).shape[1:])
    moving = np.einsum("mk,mkjd->mjd", weights, poles) / step[:, None, None]
    return tilt, np.einsum("mjd,md->mj", moving, np.einsum("mij,mi->mj", a0, normal) * per[:, None])


class _Boundary:
    """The section's boundary curves, for the least of a linear function on them: the exact
    curves of the section, or the morph's B-spline pieces with poles that depend on p."""

    def __init__(self, rows):
        self.rows = rows
        pieces, plan, basis = rows.section
        self.plan = plan
        if plan is None:
            # Newton evaluates the curves over and over (6 steps in each of the 5 looks): as
            # span polynomials, not by Cox-de Boor
            self.curves = [PolyCurve(c) for c in rows.spec.section.curves]
            self.params = [curve_params(c) for c in rows.spec.section.curves]
            self.samples = [c(t) for c, t in zip(self.curves, self.params)]
            self.straight = [c.is_straight() for c in rows.spec.section.curves]
        else:
            self.pieces = pieces
            self.basis = basis
            # each piece's basis functions as span polynomials (a curve whose poles are the
            # identity), for Newton's many evaluations
            self.functions = [PolyCurve(Nurbs(pc.degree, pc.knots, np.eye(len(pc.poles)))) for pc in pieces]
            self.params = [np.linspace(pc.knots[pc.degree], pc.knots[len(pc.knots) - pc.degree - 1], len(b))
                           for pc, b in zip(pieces, basis)]

    def least(self, ps, beta, extra=None):
        """(least of 1 + beta[i] . w over the section at ps[i], the point w (local) there);
        ``extra``: a morphing section's term per pole (m, K) to add, if any."""
        best = np.full(len(ps), np.inf)
        where = np.zeros((len(ps), 3))
        if self.plan is None:
            for curve, t, pts, straight in zip(self.curves, self.params, self.samples, self.straight):
                values = 1.0 + beta @ pts.T
                which, u, lo, hi = _starts(values, t, straight)
                if len(which):
                    b = beta[which]
                    for _ in range(_NEWTON):
                        d = curve.evaluate(u, 2)
                        f1, f2 = np.sum(b * d[1], axis=1), np.sum(b * d[2], axis=1)
                        u = np.clip(u - np.where(f2 > 0, f1 / np.where(f2 > 0, f2, 1.0), 0.0), lo, hi)
                    at = curve(u)
                    _keep(best, where, which, 1.0 + np.sum(b * at, axis=1), at)
                j = np.argmin(values, axis=1)
                _keep(best, where, np.arange(len(ps)), values[np.arange(len(ps)), j], pts[j])
            return best, where
        poles = self.rows.sampler.morph.tracks_poles(ps)  # (m, K, 3)
        coefficient = 1.0 + np.einsum("mkd,md->mk", poles, beta)
        if extra is not None:
            coefficient = coefficient + extra
        for pc, fb, b, t, sl in zip(self.pieces, self.functions, self.basis, self.params, self.rows.sampler.slices):
            c = coefficient[:, sl]
            values = c @ b.T
            which, u, lo, hi = _starts(values, t, pc.degree == 1)
            if len(which):
                cw = c[which]
                for _ in range(_NEWTON):
                    f = np.einsum("rmk,mk->rm", fb.evaluate(u, 2), cw)
                    u = np.clip(u - np.where(f[2] > 0, f[1] / np.where(f[2] > 0, f[2], 1.0), 0.0), lo, hi)
                at_u = fb(u)
                at = np.einsum("mk,mkd->md", at_u, poles[which][:, sl])
                _keep(best, where, which, np.sum(at_u * cw, axis=1), at)
            j = np.argmin(values, axis=1)
            m = np.arange(len(ps))
            _keep(best, where, m, values[m, j], np.einsum("mk,mkd->md", b[j], poles[:, sl]))
        return best, where


def _starts(values, t, straight):
    """Where Newton starts on one curve: (row, parameter, bracket low, bracket high) of each
    sample that is a local minimum of its row's ``values`` (samples at ``t``); none on a
    straight edge, whose linear function is least at a sample (an end)."""
    if straight or values.shape[1] < 3:
        return np.zeros(0, dtype=int), np.zeros(0), np.zeros(0), np.zeros(0)
    left = np.c_[np.full(len(values), np.inf), values[:, :-1]]
    right = np.c_[values[:, 1:], np.full(len(values), np.inf)]
    rows, j = np.nonzero((values <= left) & (values <= right))
    return rows, t[j], t[np.maximum(j - 1, 0)], t[np.minimum(j + 1, len(t) - 1)]


def _keep(best, where, rows, values, points):
    """Keep in ``best`` / ``where`` the smaller values (and their points) for ``rows``."""
    order = np.argsort(values, kind="stable")[::-1]  # the least last: it wins repeated rows
    rows, values, points = rows[order], values[order], points[order]
    better = values < best[rows]
    best[rows[better]] = values[better]
    where[rows[better]] = points[better]


def _refine(rows, boundary, joints, ps, seg, judged):
    """The samples with, at each of their local minima inside a face, the minimum of the
    ratio's margin found by successive parabolas through the bracketing samples."""
    g = judged["g"]
    inner = (np.r_[False, seg[1:] == seg[:-1]] & np.r_[seg[1:] == seg[:-1], False])
    prev, nxt = np.r_[g[:1], g[:-1]], np.r_[g[1:], g[-1:]]
    at = np.flatnonzero(inner & np.isfinite(g) & (g <= prev) & (g <= nxt) & ((g < prev) | (g < nxt)))
    if not len(at):
        return ps, seg, judged
    lo, mid, hi = ps[at - 1].copy(), ps[at].copy(), ps[at + 1].copy()
    g_lo, g_mid, g_hi = g[at - 1].copy(), g[at].copy(), g[at + 1].copy()
    reach = judged["reach"][at].copy()
    for _ in range(_PARABOLAS):
        a, b = mid - lo, mid - hi
        num = a * a * (g_mid - g_hi) - b * b * (g_mid - g_lo)
        den = a * (g_mid - g_hi) - b * (g_mid - g_lo)
        with np.errstate(divide="ignore", invalid="ignore"):
            v = mid - 0.5 * num / den
        half = np.where(hi - mid > mid - lo, 0.5 * (mid + hi), 0.5 * (lo + mid))
        v = np.where(np.isfinite(v) & (v > lo) & (v < hi) & (v != mid), v, half)
        new = _judge(rows, boundary, joints, v, seg[at])
        gv = new["g"]
        better = gv < g_mid
        right = v > mid
        # a better point becomes the middle, the old middle a bracket end; else v closes in
        lo, g_lo = np.where(better & right, mid, np.where(~better & ~right, v, lo)), \
            np.where(better & right, g_mid, np.where(~better & ~right, gv, g_lo))
        hi, g_hi = np.where(better & ~right, mid, np.where(~better & right, v, hi)), \
            np.where(better & ~right, g_mid, np.where(~better & right, gv, g_hi))
        mid, g_mid = np.where(better, v, mid), np.where(better, gv, g_mid)
        reach = np.where(better[:, None], new["reach"], reach)
    keep = g_mid < g[at]
    ps = np.r_[ps, mid[keep]]
    seg = np.r_[seg, seg[at][keep]]
    judged = {"g": np.r_[g, g_mid[keep]], "reach": np.concatenate([judged["reach"], reach[keep]])}
    order = np.lexsort((ps, seg))
    return ps[order], seg[order], {key: value[order] for key, value in judged.items()}


def _near_corner(rows, s):
    """Arc length of the trajectory corner whose mitred edges hold s (the nearest), or None."""
    corners = getattr(rows.sampler.frames, "corners", None)
    if not corners:
        return None
    offsets = rows.spec.trajectory.offsets
    best = None
    for i, j, _ in corners:
        at = float(offsets[j])
        lo, hi = float(offsets[i]), float(offsets[j + 1]) if j + 1 < len(offsets) else float(offsets[-1])
        if lo - 1e-9 <= s <= hi + 1e-9 and (best is None or abs(at - s) < abs(best - s)):
            best = at
    return best
