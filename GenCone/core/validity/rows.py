"""The placed rows the rules compare: exact placed sections at profile parameters dense enough
for the bands between consecutive ones to be nearly flat, and the section samples they use."""

from dataclasses import dataclass, field
from typing import List, Tuple

import numpy as np

from ..bspline import evaluate_poles
from ..cone import ConeSampler, SectionPiece, _break_parameters, piece_basis
from ..linalg import cross, unit
from ..morph import plan_morph


def curve_params(curve, factor=1):
    """Where the check samples a section curve: 4 sides on a straight one, else 8 per knot
    span (24 to 96); ``factor`` times as many."""
    lo, hi = curve.domain
    if curve.is_straight():
        return np.linspace(lo, hi, 4 * factor + 1)
    spans = max(1, len(np.unique(curve.knots[(curve.knots >= lo) & (curve.knots <= hi)])) - 1)
    return np.linspace(lo, hi, factor * int(np.clip(8 * spans, 24, 96)) + 1)


def sample_section(spec, tol, factor=1, plan=None):
    """The check's section as (pieces, plan, basis): the boundary polygon in the section's own
    coordinates (one :class:`SectionPiece` of degree 1, plan and basis None), or for a morphing
    cone the morph's plan, its pieces and each piece's basis at the sample points;
    ``factor`` times denser than the check's own (for the finer looks). ``plan``: the morph's
    plan when it is made already (the build's, :attr:`Prepared.morph`: made once for both)."""
    if spec.sections:
        if plan is None:
            size = max(float(np.ptp(np.concatenate([c.poles for c in sec.curves]), axis=0).max())
                       for _, sec in [(0.0, spec.section)] + list(spec.sections))
            plan = plan_morph([(0.0, spec.section)] + list(spec.sections), max(1e-3 * size, tol), 3)
        pieces = [SectionPiece(d, k, pl[0], per, plan.error) for d, k, pl, per in
                  zip(plan.degrees, plan.knots, plan.poles, plan.periodic)]
        # (n_u, K_piece) each: 8 points a knot span, at most 64, ``factor`` times as many
        basis = [piece_basis(pc, 8 * factor, 64 * factor)[0] for pc in pieces]
        return pieces, plan, basis
    pts = np.concatenate([curve(curve_params(curve, factor)) for curve in spec.section.curves])
    keep = np.r_[True, np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-12 * max(1.0, float(np.abs(pts).max()))]
    pts = pts[keep]
    if spec.section.closed and len(pts) > 2 and np.linalg.norm(pts[-1] - pts[0]) <= 1e-9 * max(1.0, float(np.abs(pts).max())):
        pts = pts[:-1]
    piece = SectionPiece(1, np.r_[0.0, np.arange(len(pts)), len(pts) - 1.0], pts, False, 0.0)
    return [piece], None, None


@dataclass
class PlacedRows:
    """The placed sections of one cone that the rules read, made by :func:`place_rows`.

    Per face (``segments``, the p intervals between the surface's edges): the profile
    parameters ``row_p`` and ``row_data`` (boundary points (n, K, 3), spine points (n, 3),
    section-plane normals (n, 3)). Along the whole cone, for the global looks: the same rows
    joined (``p``, ``points``, ``origins``, ``normals``; a row repeated at a face joint once,
    a ring's closing row dropped), their centres, radii, the distance ``travel`` along the
    spine polyline and, on a ring, the ``loop``'s length.
    """

    spec: object
    tol: float
    length: float  # of the trajectory
    sampler: object  # the ConeSampler placing the check's section
    section: Tuple  # (pieces, plan, basis) of :func:`sample_section`
    segments: List[Tuple[float, float]]
    row_p: List[np.ndarray]
    row_data: List[Tuple[np.ndarray, np.ndarray, np.ndarray]]
    size: float  # the largest distance of a boundary point from the spine
    p: np.ndarray
    points: np.ndarray
    origins: np.ndarray
    normals: np.ndarray
    ring: bool  # closed section along a closed trajectory, ending where it starts
    centre: np.ndarray
    radius: np.ndarray
    travel: np.ndarray
    loop: float
    x: np.ndarray  # the profile's abscissa at ``p``
    band_lo: np.ndarray  # the box of each band between consecutive joined rows (a ring's last
    band_hi: np.ndarray  # joins its last row to the first)
    distinct: int  # distinct rows before a ring's closing row was dropped
    _denser: dict = field(default_factory=dict, repr=False)

    def positions(self, p, section=None):
        """Placed boundary points (m, K, 3), spine points (m, 3), section-plane normals (m, 3)
        at profile parameters ``p``. ``section``: another (pieces, plan, basis) of
        :meth:`section_points` than the check's."""
        return placed(self.sampler, section if section is not None else self.section, p)

    def section_points(self, factor=1):
        """The check's section ``factor`` times denser (:func:`sample_section`), made once."""
        if factor == 1:
            return self.section
        if factor not in self._denser:
            self._denser[factor] = sample_section(self.spec, self.tol, factor, self.section[1])
        return self._denser[factor]

    def section_midpoints(self):
        """A section (as :meth:`section_points` gives) of the points halfway along each side of
        the check's section polygon, in its order (side j joins points j and j + 1; closed: the
        last joins the first); None where they do not line up with the polygon's sides."""
        spec = self.spec
        pieces, plan, basis = self.section
        k = sum(len(b) for b in basis) if plan is not None else len(pieces[0].poles)
        sides = k if spec.section.closed else k - 1
        if plan is not None:
            mids = []
            for n, (pc, b) in enumerate(zip(pieces, basis)):
                lo, hi = pc.knots[pc.degree], pc.knots[len(pc.knots) - pc.degree - 1]
                u = np.linspace(lo, hi, len(b))
                eye = np.eye(len(pc.poles))
                rows = [evaluate_poles(pc.knots, pc.degree, eye, 0.5 * (u[:-1] + u[1:]))[0]]
                if spec.section.closed or n + 1 < len(pieces):
                    rows.append(b[-1:])  # the side from this piece's end to the next one's start
                mids.append(np.concatenate(rows))
            if sum(len(m) for m in mids) != sides:
                return None
            return pieces, plan, mids
        pts = []
        for curve in spec.section.curves:
            u = curve_params(curve)
            pts.append(curve(0.5 * (u[:-1] + u[1:])))
        pts = np.concatenate(pts)
        if len(pts) != sides:
            return None  # a side dropped as too short: the sides no longer line up
        return [SectionPiece(1, np.r_[0.0, np.arange(len(pts)), len(pts) - 1.0], pts, False, 0.0)], None, None

    def apart(self, i, k, radii):
        """Whether joined rows i and k are farther apart along the cone than ``radii`` times
        the larger of their radii (the shorter way round a ring)."""
        d = np.abs(self.travel[i] - self.travel[k])
        if self.ring:
            d = np.minimum(d, self.loop - d)
        return d > radii * np.maximum(self.radius[i], self.radius[k]) + 1e-9 * self.size

    def travel_at(self, ps):
        """Where along the cone (``travel``) the joined rows at or after profile parameters
        ``ps`` are."""
        return self.travel[np.clip(np.searchsorted(self.p, np.asarray(ps)), 0, len(self.travel) - 1)]


def off_run(travel, run):
    """How far along the cone ``travel`` is from the stretch ``run`` (start, end): 0 inside."""
    return np.maximum(np.maximum(run[0] - travel, travel - run[1]), 0.0)


def placed(sampler, section, p):
    """:meth:`PlacedRows.positions` of the ``section`` (:func:`sample_section`) placed by
    ``sampler`` at profile parameters ``p``."""
    pieces, plan, basis = section
    origin, maps = sampler.placement(p)
    if plan is None:
        pts = origin[:, None, :] + np.einsum("mij,kj->mki", maps, pieces[0].poles)
    else:
        tracks = sampler.tracks(p)
        pts = np.concatenate([np.einsum("uk,mkd->mud", B, tracks[:, sl]) for B, sl in
                              zip(basis, sampler.slices)], axis=1)
    normal = unit(cross(maps[:, :, 0], maps[:, :, 1]))
    return pts, origin, normal


def place_rows(spec, prepared, tol, tolerances):
    """The :class:`PlacedRows` of ``spec``: rows at profile parameters dense enough that
    consecutive ones are joined by nearly straight, nearly parallel moves. Each face starts
    with rows at equal steps (32 in all, at least 4 a face); a midpoint is added wherever the
    placed midpoint section is off the average of its neighbours by ``tolerances.row_chord``
    of the section's size or the section plane turns by more than ``tolerances.row_turn``
    (repeatedly, until ``tolerances.max_rows`` rows)."""
    length = spec.trajectory.length
    section = sample_section(spec, tol, plan=prepared.morph)
    sampler = ConeSampler(spec, section[0], section[1], prepared)
    bounds = [0.0] + _break_parameters(spec, length, sampler.frames.breaks) + [1.0]
    segments = list(zip(bounds[:-1], bounds[1:]))
    per = max(4, int(np.ceil(32 / max(len(segments), 1))))
    ps = [np.linspace(a, b, per + 1) for a, b in segments]
    flat = np.concatenate(ps)
    pts, origin, normal = placed(sampler, section, flat)
    cut = np.cumsum([len(p) for p in ps])[:-1]
    rows = [list(zip(*x)) for x in zip(np.split(pts, cut), np.split(origin, cut), np.split(normal, cut))]
    size = max(float(np.linalg.norm(pts - origin[:, None, :], axis=2).max()), 1e-9 * length, 1e-300)
    total = len(flat)
    pending = [np.ones(len(p) - 1, dtype=bool) for p in ps]
    for _ in range(12):  # halvings: down to 2^-12 of the first steps
        mids = [0.5 * (p[:-1] + p[1:])[todo] for p, todo in zip(ps, pending)]
        count = sum(len(m) for m in mids)
        if count == 0 or total >= tolerances.max_rows:
            break
        mp, mo, mn = placed(sampler, section, np.concatenate(mids))
        offset = 0
        for k, (p, todo, m) in enumerate(zip(ps, pending, mids)):
            at = np.nonzero(todo)[0]
            r = rows[k]
            pts_k = np.array([q[0] for q in r])
            nor_k = np.array([q[2] for q in r])
            new_pts, new_o, new_n = mp[offset:offset + len(m)], mo[offset:offset + len(m)], mn[offset:offset + len(m)]
            offset += len(m)
            chord = 0.5 * (pts_k[at] + pts_k[at + 1])
            off = np.linalg.norm(new_pts - chord, axis=2).max(axis=1)
            turn = np.arccos(np.clip(np.sum(nor_k[at] * nor_k[at + 1], axis=1), -1, 1))
            need = (off > tolerances.row_chord * size) | (turn > tolerances.row_turn)
            # keep every evaluated midpoint (it is exact), refine further only where needed
            merged_p = np.concatenate([p, m])
            order = np.argsort(merged_p, kind="stable")
            merged_rows = r + list(zip(new_pts, new_o, new_n))
            rows[k] = [merged_rows[o] for o in order]
            flags = np.zeros(len(merged_p), dtype=bool)  # flags of intervals starting at each row
            flags[at] = need
            flags[len(p):] = need
            ps[k] = merged_p[order]
            pending[k] = flags[order][:-1]
            total += len(m)
    row_data = [tuple(np.array([q[c] for q in r]) for c in range(3)) for r in rows]
    return PlacedRows(spec, tol, length, sampler, section, segments, ps, row_data, size,
                      *_joined(spec, tol, size, ps, row_data))


def _joined(spec, tol, size, row_p, row_data):
    """The rows of all faces joined along the cone (the fields of :class:`PlacedRows` from
    ``p`` on)."""
    p = np.concatenate(row_p)
    pts = np.concatenate([r[0] for r in row_data])
    origin = np.concatenate([r[1] for r in row_data])
    normal = np.concatenate([r[2] for r in row_data])
    # drop repeated rows (the same section at both sides of a segment joint)
    keep = np.r_[True, np.linalg.norm(pts[1:] - pts[:-1], axis=2).max(axis=1) > 1e-12 * size]
    p, pts, origin, normal = p[keep], pts[keep], origin[keep], normal[keep]
    distinct = len(p)
    ring = False
    if distinct >= 3:
        ends = np.linalg.norm(pts[0] - pts[-1], axis=1).max() <= max(tol, 1e-9 * size)
        ring = bool(ends and spec.section.closed and spec.trajectory.closed)
    if ring:
        p, pts, origin, normal = p[:-1], pts[:-1], origin[:-1], normal[:-1]
    centre = pts.mean(axis=1)
    radius = np.linalg.norm(pts - centre[:, None, :], axis=2).max(axis=1)
    step = np.r_[0.0, np.linalg.norm(np.diff(origin, axis=0), axis=1)]
    travel = np.cumsum(step)
    loop = travel[-1] + (np.linalg.norm(origin[0] - origin[-1]) if ring else 0.0)
    x = spec.profile.evaluate(p)[0]
    n_bands = len(p) if ring else len(p) - 1
    band_lo = np.minimum(pts, np.roll(pts, -1, axis=0)).min(axis=1)[:n_bands]
    band_hi = np.maximum(pts, np.roll(pts, -1, axis=0)).max(axis=1)[:n_bands]
    return p, pts, origin, normal, ring, centre, radius, travel, loop, x, band_lo, band_hi, distinct
