"""Section overlap (thesis IV.5): each placed section against the others, and the two passes
of a section where the profile turns back; and the findings of every overlap the global looks
(sections, bands, end faces) report."""

import numpy as np

from ..linalg import cross, unit
from .broadphase import aabb_pairs
from .findings import finding
from .primitives import segments_cross_2d


def section_overlaps(rows, tolerances):
    """("global-overlap", i, k) of joined rows i < k whose closed planar sections overlap (thesis
    IV.5), for pairs in one monotone piece of x(p) whose bounding spheres meet and that are
    farther apart along the cone than ``tolerances.apart_radii`` section radii (closer pairs are
    the local look's business), found with a grid instead of all n^2 pairs."""
    spec = rows.spec
    pts, normal, centre, radius = rows.points, rows.normals, rows.centre, rows.radius
    sgn = np.sign(np.diff(rows.x))
    last = np.maximum.accumulate(np.where(sgn != 0, np.arange(len(sgn)), 0))
    sgn = sgn[last]  # flat stretches belong to the piece before them
    turns = np.r_[0, np.cumsum(sgn[1:] != sgn[:-1])]
    piece = np.r_[turns[:1], turns]  # monotone piece of each row
    overlaps = []
    lo = centre - radius[:, None]
    hi = centre + radius[:, None]
    a, b = aabb_pairs(lo, hi)
    near = np.linalg.norm(centre[a] - centre[b], axis=1) < radius[a] + radius[b]
    a, b = a[near], b[near]
    cand = rows.apart(a, b, tolerances.apart_radii)
    a, b = a[cand], b[cand]
    if spec.section.closed and spec.profile3 is None and len(a):
        same = piece[a] == piece[b]
        for i, k in zip(a[same][:4000], b[same][:4000]):
            if _sections_overlap(pts[i], normal[i], pts[k], normal[k]):
                overlaps.append(("global-overlap", int(i), int(k)))
                if len(overlaps) >= 64:
                    break
    return overlaps


def _sections_overlap(pi, ni, pk, nk):
    """Thesis IV.5: the line where the two section planes meet, and the intervals of it
    inside each polygon (even-odd); the sections overlap when the intervals do."""
    direction = cross(ni, nk)
    sine = np.linalg.norm(direction)
    if sine < 1e-9:
        return False  # parallel planes: distinct (else the rows would be the same section)
    direction /= sine
    ci, ck = pi.mean(axis=0), pk.mean(axis=0)
    # a point on both planes: solve [ni; nk; direction] x = [ni.ci, nk.ck, 0]
    m = np.array([ni, nk, direction])
    point = np.linalg.solve(m, np.array([ni @ ci, nk @ ck, 0.0]))

    def intervals(poly, n):
        side = cross(direction, n)  # in the plane, across the line
        d = (poly - point) @ side
        a, b = d, np.roll(d, -1)
        crossed = (a * b < 0)
        if not np.any(crossed):
            return np.zeros((0, 2))
        pa, pb = poly[crossed], np.roll(poly, -1, axis=0)[crossed]
        w = a[crossed] / (a[crossed] - b[crossed])
        t = np.sort(((pa + (pb - pa) * w[:, None]) - point) @ direction)
        return t[: len(t) // 2 * 2].reshape(-1, 2)

    u, v = intervals(pi, ni), intervals(pk, nk)
    if not len(u) or not len(v):
        return False
    scale = max(float(np.ptp(pi, axis=0).max()), float(np.ptp(pk, axis=0).max()), 1e-300)
    lo = np.maximum(u[:, None, 0], v[None, :, 0])
    hi = np.minimum(u[:, None, 1], v[None, :, 1])
    return bool(np.any(hi - lo > 1e-6 * scale))


def turnback_crossings(rows, prepared):
    """Findings where the profile turns back (x(p) not monotone), the section passes the same place
    on the trajectory twice, at two profile parameters: there the two sections lie in one
    plane, and they must not cross. (A section around the trajectory point, like a vase's
    circle, only grows or shrinks inside itself; one beside it, or one twisted along p,
    crosses its other pass.) The window of the global check skips these pairs, which are
    close along the cone; here every pair of monotone pieces of x(p) that overlap in x is
    compared at equal x, in 2D, edge against edge."""
    spec = rows.spec
    if spec.profile.is_constant:
        return []
    turns = prepared.profile_turns
    if not turns:
        return []
    cuts = np.array([0.0] + turns + [1.0])
    ends = spec.profile.evaluate(cuts)[0]
    closed = spec.section.closed
    out = []
    u = np.unique(np.concatenate([np.linspace(0.0, 1.0, 49)[1:-1], 2.0 ** -np.arange(4, 21),
                                  1.0 - 2.0 ** -np.arange(4, 21)]))
    pairs, wanted = [], []
    for i in range(len(cuts) - 1):
        for j in range(i + 1, len(cuts) - 1):
            lo = max(min(ends[i], ends[i + 1]), min(ends[j], ends[j + 1]))
            hi = min(max(ends[i], ends[i + 1]), max(ends[j], ends[j + 1]))
            if hi - lo <= 1e-9:
                continue
            xs = lo + (hi - lo) * u
            pairs.append(xs)
            wanted += [(cuts[i], cuts[i + 1], xs), (cuts[j], cuts[j + 1], xs)]
    found = _invert_pieces(spec.profile, wanted)
    # every pair's sections placed at once (one placement, not two a pair)
    placed_all = rows.positions(np.concatenate(found)) if found else None
    cuts_at = np.cumsum([0] + [len(f) for f in found])
    for n, xs in enumerate(pairs):
        pa, pb = found[2 * n], found[2 * n + 1]
        a_at, b_at = slice(cuts_at[2 * n], cuts_at[2 * n + 1]), slice(cuts_at[2 * n + 1], cuts_at[2 * n + 2])
        k = _first_crossing(tuple(v[a_at] for v in placed_all), placed_all[0][b_at], closed)
        if k is None:
            continue
        out.append(finding(
            "global-overlap",
            "the profile turns back, so the section passes x=%.4g (s=%.6g mm) twice, and there the "
            "section at p=%.4g and the one at p=%.4g cross each other: going back along the trajectory, "
            "the section must stay inside (or outside) its first pass, as a section around the "
            "trajectory does; make the profile monotone there, or centre the section on the trajectory"
            % (xs[k], xs[k] * rows.length, pa[k], pb[k]),
            p=pa[k], x=xs[k], s=xs[k] * rows.length))
    return out


def _invert_pieces(law, wanted, grid=2049, iterations=40):
    """For each (p0, p1, xs) of ``wanted``, p in [p0, p1] (a monotone piece of the profile
    ``law``) where x(p) = xs: bracketed on a grid of the piece, then the Illinois variant of
    regula falsi, which keeps the bracket and converges superlinearly (stops when every x is
    met to 1e-15). All the pieces at once: one evaluation of the law per step for all of them
    (a vase's profile turning back twice has three pairs of pieces to compare)."""
    if not wanted:
        return []
    ps = np.concatenate([np.linspace(p0, p1, grid) for p0, p1, _ in wanted]).reshape(len(wanted), grid)
    xg = law.evaluate(ps.ravel())[0].reshape(ps.shape)
    down = xg[:, -1] < xg[:, 0]
    ps, xg = np.where(down[:, None], ps[:, ::-1], ps), np.where(down[:, None], xg[:, ::-1], xg)
    xg = np.maximum.accumulate(xg, axis=1)  # monotone by construction; clears round-off wiggles
    lo, hi, f_lo, f_hi = [], [], [], []
    for row, (_, _, xs) in enumerate(wanted):
        j = np.clip(np.searchsorted(xg[row], xs) - 1, 0, grid - 2)
        lo.append(ps[row, j])
        hi.append(ps[row, j + 1])
        f_lo.append(xg[row, j] - xs)
        f_hi.append(xg[row, j + 1] - xs)
    xs = np.concatenate([x for _, _, x in wanted])
    lo, hi, f_lo, f_hi = (np.concatenate(v) for v in (lo, hi, f_lo, f_hi))
    side = np.zeros(len(xs))
    for _ in range(iterations):
        with np.errstate(divide="ignore", invalid="ignore"):
            mid = np.where(f_hi != f_lo, (lo * f_hi - hi * f_lo) / (f_hi - f_lo), 0.5 * (lo + hi))
        mid = np.where(np.isfinite(mid) & (mid - np.minimum(lo, hi) >= 0) & (np.maximum(lo, hi) - mid >= 0),
                       mid, 0.5 * (lo + hi))
        f = law.evaluate(mid)[0] - xs
        left = np.sign(f) == np.sign(f_lo)
        lo, f_lo = np.where(left, mid, lo), np.where(left, f, f_lo)
        hi, f_hi = np.where(left, hi, mid), np.where(left, f_hi, f)
        # Illinois: halve the value kept twice in a row, so both ends move
        f_hi = np.where(left & (side == 1), 0.5 * f_hi, f_hi)
        f_lo = np.where(~left & (side == -1), 0.5 * f_lo, f_lo)
        side = np.where(left, 1, -1)
        if np.all((np.abs(f) <= 1e-15) | (np.abs(hi - lo) <= 1e-15)):
            break
    out = np.where(np.abs(f_lo) <= np.abs(f_hi), lo, hi)
    return np.split(out, np.cumsum([len(x) for _, _, x in wanted])[:-1])


def _first_crossing(placed_a, B, closed):
    """Index of the first pair of coplanar placed sections whose boundaries cross, or None:
    ``placed_a`` (points (m, K, 3), spine points, plane normals) of :meth:`Rows.positions` at
    one pass's parameters, ``B`` the points at the other's. All pairs of places are tested at
    once (edge against edge, in the plane's own 2D coordinates), a few places per numpy call."""
    A, origin, normal = placed_a
    size = max(float(np.linalg.norm(A - origin[:, None, :], axis=2).max()), 1e-300)
    helper = np.where(np.abs(normal[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    e1 = unit(cross(normal, helper))
    e2 = cross(normal, e1)
    rel_a, rel_b = A - origin[:, None, :], B - origin[:, None, :]
    a = np.stack([np.einsum("mkd,md->mk", rel_a, e1), np.einsum("mkd,md->mk", rel_a, e2)], axis=2)
    b = np.stack([np.einsum("mkd,md->mk", rel_b, e1), np.einsum("mkd,md->mk", rel_b, e2)], axis=2)
    if closed:
        a0, a1, b0, b1 = a, np.roll(a, -1, axis=1), b, np.roll(b, -1, axis=1)
    else:
        a0, a1, b0, b1 = a[:, :-1], a[:, 1:], b[:, :-1], b[:, 1:]
    # a curve lying outside the disc about the trajectory point that holds the other cannot
    # cross it (a vase's two passes, one scaled inside the other): only the others are tested
    inner_a, outer_a = _radii(a0, a1)
    inner_b, outer_b = _radii(b0, b1)
    test = np.flatnonzero(~((outer_b < inner_a) | (outer_a < inner_b)))
    if not len(test):
        return None
    a0, a1, b0, b1 = a0[test], a1[test], b0[test], b1[test]
    na, nb = a0.shape[1], b0.shape[1]
    ia, ib = np.meshgrid(np.arange(na), np.arange(nb), indexing="ij")
    ia, ib = ia.ravel(), ib.ravel()
    step = max(1, 400000 // max(len(ia), 1))
    for k0 in range(0, len(test), step):
        sl = slice(k0, k0 + step)
        m = len(test[sl])
        crossed, _ = segments_cross_2d(a0[sl][:, ia].reshape(-1, 2), a1[sl][:, ia].reshape(-1, 2),
                                     b0[sl][:, ib].reshape(-1, 2), b1[sl][:, ib].reshape(-1, 2), 1e-9 * size)
        hit = np.nonzero(crossed.reshape(m, -1).any(axis=1))[0]
        if len(hit):
            return int(test[k0 + int(hit[0])])
    return None


def _radii(p0, p1):
    """The least and largest distances of the polylines of segments p0 -> p1 ((m, k, 2) each)
    from the origin, per polyline (m,)."""
    d = p1 - p0
    t = np.clip(-np.sum(p0 * d, axis=2) / np.maximum(np.sum(d * d, axis=2), 1e-300), 0.0, 1.0)
    inner = np.linalg.norm(p0 + t[:, :, None] * d, axis=2).min(axis=1)
    outer = np.maximum(np.linalg.norm(p0, axis=2).max(axis=1), np.linalg.norm(p1, axis=2).max(axis=1))
    return inner, outer


def overlap_findings(overlaps, rows, tolerances):
    """Findings of the ``overlaps`` (kind, row i, row k) of the global looks, sections first,
    then by row: one for pairs close to one reported (within 0.05 in p at both ends), four at
    most. ("band-touch" and "end-overlap" are findings of the band-overlap rule.)"""
    rows_p, x, travel = rows.p, rows.x, rows.travel
    out = []
    reported = []
    for rule, i, k in sorted(overlaps, key=lambda o: (o[0] != "global-overlap", o[1])):
        pi, pk = float(rows_p[i]), float(rows_p[k])
        if any(abs(pi - a) < 0.05 and abs(pk - b) < 0.05 for a, b in reported):
            continue
        reported.append((pi, pk))
        xi, xk = float(x[i]), float(x[k])
        apart = abs(float(travel[k] - travel[i]))
        if rule == "end-overlap":
            which = "start" if i == 0 else "end"
            message = ("the surface near p=%.4g (x=%.4g) passes through the cone's %s face (p=%.4g), %.4g mm "
                       "along the cone from it: the cone runs into its own open %s; move those parts of the "
                       "trajectory apart or shrink the profile there" % (pk, xk, which, pi, apart, which))
            rule = "band-overlap"
        elif rule == "band-touch":
            message = ("the surface between the sections near p=%.4g (x=%.4g) touches the surface near p=%.4g "
                       "(x=%.4g), %.4g mm further along the cone (they come within %.2g mm, a thousandth of the "
                       "section's size): the solid would not be valid there; move those parts of the trajectory "
                       "apart or shrink the profile there" % (pi, xi, pk, xk, apart, tolerances.touch * rows.size))
            rule = "band-overlap"
        elif rule == "global-overlap":
            message = ("the section at p=%.4g (x=%.4g) overlaps the section at p=%.4g (x=%.4g), %.4g mm further along "
                       "the cone: the cone runs into itself (thesis IV.5); move those parts of the trajectory apart "
                       "or shrink the profile there" % (pi, xi, pk, xk, apart))
        else:
            message = ("the surface between the sections near p=%.4g (x=%.4g) crosses the surface near p=%.4g "
                       "(x=%.4g), %.4g mm further along the cone: one part of the cone slips between the sections "
                       "of another; move those parts of the trajectory apart or shrink the profile there"
                       % (pi, xi, pk, xk, apart))
        out.append(finding(rule, message, p=pi, x=xi, s=xi * rows.length))
        if len(reported) >= 4:
            break
    return out
