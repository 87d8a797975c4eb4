"""Junctions of a branched cone (thesis VII.3.2.1 and VII.3.3), pure numpy: Y junctions, and
nodes of any valence through :func:`junction_faces`.

At a node three branch cones stop at their *limit sections* S_k (placed by :func:`limit_distances`).
Each limit section is cut into two *half-sections* at its highest and lowest points across the
plane P of the branches (VII.3.2.1.2: the thesis cuts S_0 by the plane perpendicular to P; at
the extremes of height the section's tangent is parallel to P, which the hole fills below
need). Neighbouring branches (in turn round the node) are joined by a *bridge*
(:mod:`GenCone.core.g1.bridge`) from the half-section of one facing the other to the other's half
facing back: the trunk to each branch and the crotch between the two branches (VII.3.2.1.3).
The bridges' side curves close two triangular *holes*, one above P and one below
(VII.3.2.1.4).

Two constructions close the holes:

* *planar junctions* (:func:`planar_y_junction`), where everything the holes touch lies in one
  plane parallel to P, so that each hole is a planar face, G1 with the bridges by construction:
  the branches' trajectories lie in P near the node and the sections there have one height
  above and below it, with their tangent parallel to P at their highest and lowest points (one
  circle radius for all three, frames whose normal stays in P), checked from the bridges' own
  control points. The hole's corners are cusps there: both side curves leave a corner along the
  cone's own direction, which is what keeps the bridges and the plane G1 at it. Both kinds of
  node of :mod:`GenCone.core.tree` close this way: sharp ones, and the thesis' own, whose two
  branches leave along the trunk (there the bridges' Hermite lengths are shortened until the
  holes' boundaries stay simple);
* the *general junction* (:func:`y_junction`) for any directions and sections: quintic bridges
  that leave the holes' corners tilted, with the cones' curvature there, and each hole filled by
  three quads joined exactly G1 (:func:`GenCone.core.g1.fill.fill_hole`); its patches are
  checked against each other and the cones (:func:`junction_crossings`), the tilt reduced until
  they are clear.
"""

from dataclasses import dataclass
from typing import List, Tuple

import numpy as np

from .bspline import Nurbs
from .errors import ValidityError
from .g1 import bridge as bridge_module
from .g1 import correspond, splines

#: the limit sections' distance rule (VII.3.2.1.1): any two limit sections of a junction are at
#: least LIMIT_A times the smaller of their circumscribed diameters apart (0.5: the smaller
#: radius), measured conservatively between the spheres round them; GenCone takes the smallest
#: distance from the node, the same on the three branches, that keeps it
LIMIT_A = 0.5
#: the bridges' Hermite lengths are shortened by this factor, at most BRIDGE_STEPS times, until
#: the holes' boundaries do not cross (see :func:`planar_y_junction`)
BRIDGE_SHORTEN = 0.8
BRIDGE_STEPS = 5
#: the general junction cuts a limit section at a knot of it rather than within this share of a
#: knot span from one (see :func:`snapped_extremes`)
SNAP = 0.25
#: relative tolerance of the planar-junction test (control points off the hole's plane, over
#: the junction's size): far below any Tolerance, far above rounding
PLANAR_RTOL = 1e-9


#: the angles by which the general junction's bridges leave a hole's corner turned from their
#: cone's direction toward their own side (see :func:`y_junction`), tried in turn until the
#: junction's patches are clear of each other and of the cones: the hole's corners are 2 TILT
#: wide (60 deg first, an equilateral triangle's), the bridges' corners there 90 deg - TILT. A
#: long bridge between branches at a sharp angle bulges out with a large tilt; a small one
#: makes thin corners.
TILTS = (np.pi / 6, np.pi / 12, np.pi / 24)
TILT = TILTS[0]
#: hull facets of a node's directions whose normals are closer than this are one hole (a
#: polygon, not a fan of thin triangles): four branches nearly in one plane make the Y
#: junction's two holes with four sides, not a sliver tetrahedron whose cuts crowd together
MERGE_ANGLE = np.radians(20.0)


@dataclass
class JunctionEnd:
    """One branch at a junction: its limit section ``row`` (a closed B-spline, stored unwrapped
    over one period) and ``cross``, its cone's derivative along the trajectory there (same
    knots), pointing away from the node; ``center`` the trajectory's point and ``out`` its unit
    tangent away from the node there; ``cross2`` the cone's second derivative along the
    trajectory there (the general junction's corners need it)."""

    row: Nurbs
    cross: Nurbs
    center: np.ndarray
    out: np.ndarray
    cross2: Nurbs = None


@dataclass
class Junction:
    """The junction's faces: ``bridges`` as (degree along the section, knots, poles (n, 4, 3))
    with t from one limit section to the next, the ends they join (``pairs``), and the
    ``holes``, each its boundary's Bezier curves in turn: the planar junction's two (above and
    below the plane, three cubics each), the general junction's one per face of
    :func:`junction_faces` (``faces``), each filled by ``fills``."""

    bridges: List[Tuple[int, np.ndarray, np.ndarray]]
    pairs: List[Tuple[int, int]]
    holes: List[List[np.ndarray]]
    normal: np.ndarray
    fills: list = None  # the general junction's hole fills (GenCone.core.g1.fill.HoleFill), None: planar holes
    tilt: float = 0.0  # the general junction's tilt at the holes' corners (rad)
    faces: list = None  # the general junction's holes as hull faces (junction_faces)
    #: per bridge, None or the :class:`Pace` one of its arcs is walked at (thesis VII.3.2.2)
    paces: list = None


@dataclass
class Pace:
    """One arc of a bridge walked at the other's shares of length (the junction without
    parametric correspondence, VII.3.2.2; :mod:`GenCone.core.g1.correspond`): the bridge's side
    on that arc's cone is ``arc`` o ``phi`` (s in [0, 1]), so the cone's face holds that edge by
    the pcurve u = ``section(s)``, the section parameter of its limit section. ``end``: the
    index of that cone's :class:`JunctionEnd` in the junction's ends; ``lo``, ``hi``,
    ``reverse``: the arc's range of the section parameter and whether s runs it backwards;
    ``before``, ``after``: the largest difference of the arcs' shares of length at equal
    parameters and at the pace."""

    phi: Nurbs
    end: int
    lo: float
    hi: float
    reverse: bool
    before: float
    after: float

    def section(self):
        """The section parameter of the cone at s, a scalar cubic B-spline (affine in phi)."""
        poles = self.phi.poles[:, 0]
        x = self.hi - poles * (self.hi - self.lo) if self.reverse else self.lo + poles * (self.hi - self.lo)
        return Nurbs(self.phi.degree, self.phi.knots.copy(), x[:, None])


#: a bridge joins its arcs at equal shares of their lengths (VII.3.2.2's armature) where equal
#: parameters are farther apart than this share of their lengths (sections of one shape are not)
MATCH = 0.02
#: the shares a pace must bring the arcs to (more steps of the pace in each of the section's
#: spans until they are: the Y of a squircle, a bean and a trefoil, 8.2 % apart at equal
#: parameters, ends 0.14 to 0.59 % apart with one step)
PACE_TARGET = 0.015
#: an arc of a degree above this is not walked at a pace: composed with the cubic pace it would
#: be of degree 3 x 6 and more, whose collocation loses digits (a quintic's, degree 15: its
#: derivative 1e-5 off at the bridge's corners). Two such arcs keep the parametric
#: correspondence and need no other: the sections the cone approximates (circles, ellipses,
#: interpolated splines) are quintics by arc length (a Y of two ellipses and a circle: 4e-7)
PACED_DEGREE = 3


def coons_factor(a_cross, b_cross, samples=33):
    """The median over the bridge of 1 / cos^2(theta / 4), theta the angle between the cross
    fields at both ends of its curve across (from A towards B at each end): the ratio of Coons'
    tangent length for a circular arc, chord / cos^2(theta / 4), to the chord."""
    t = np.linspace(0.0, 1.0, samples)
    u, v = a_cross(t), b_cross(t)
    cos = np.sum(u * v, axis=1) / np.maximum(np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1), 1e-300)
    theta = np.arccos(np.clip(cos, -1.0, 1.0))
    return float(np.median(1.0 / np.cos(0.25 * theta) ** 2))


def _two_periods(row):
    """A closed B-spline stored unwrapped over one period, written over two (so that any arc of
    it is inside the domain)."""
    p = row.degree
    n = len(row.poles) - p
    k = row.knots
    period = k[n + p] - k[p]
    knots = np.concatenate([k[:n], k[:n] + period, k[n:n + 2 * p + 1] + period])
    poles = np.concatenate([row.poles[:n], row.poles[:n], row.poles[:p]])
    return Nurbs(p, knots, poles), period


def height_extremes(row, center, normal, samples=720):
    """Parameters (highest, lowest) of the closed section ``row`` along ``normal`` from
    ``center``: the sampled extremes refined by Newton on the height's derivative."""
    a, b = row.domain
    s = np.linspace(a, b, samples, endpoint=False)
    h = (row(s) - center) @ normal
    out = []
    for k in (int(np.argmax(h)), int(np.argmin(h))):
        x = s[k]
        step = (b - a) / samples
        for _ in range(30):
            d = row.evaluate(np.array([x]), nd=2)
            f1, f2 = float(d[1][0] @ normal), float(d[2][0] @ normal)
            if f2 == 0:
                break
            dx = -f1 / f2
            dx = max(-step, min(step, dx))
            x += dx
            if abs(dx) <= 1e-15 * max(1.0, abs(b - a)):
                break
        out.append(a + (x - a) % (b - a))
    return out[0], out[1]


def _unit_domain(curve, reverse):
    c = curve.reversed() if reverse else curve
    a, b = c.domain
    return Nurbs(c.degree, (c.knots - a) / (b - a), c.poles.copy())


def snapped_extremes(row, center, normal, share=None):
    """:func:`height_extremes`, each moved onto the row's nearest knot when it lies within
    ``share`` of the knot span from it. A cut next to a knot leaves a tiny span, whose
    collocation (the junction algebra of :mod:`GenCone.core.g1.splines`) is ill-conditioned:
    the bridges' G1 with their cones, exact to 1e-14 rad elsewhere, lost 1e-10 rad there, and
    the hole fill's corner compatibility 6e-9. The general junction's corners need no
    particular point of the section (the planar one's do: it does not snap)."""
    return tuple(_snap(row, x, share) for x in height_extremes(row, center, normal))


def half_sections(end, normal, extremes=None):
    """The two half-sections of a limit section, each with its cross derivative, as clamped
    B-splines on [0, 1] from the highest point to the lowest: (left, right), left being on the
    side of normal x out (counter-clockwise round the node seen from ``normal``). ``extremes``:
    the (top, bottom) parameters to cut at instead of the exact extremes of height."""
    top, bottom = height_extremes(end.row, end.center, normal) if extremes is None else extremes
    row2, period = _two_periods(end.row)
    cross2, _ = _two_periods(end.cross)
    halves = []
    # forward from the top to the bottom, and from the bottom to the top (then turned round)
    for lo, hi, reverse in ((top, bottom if bottom > top else bottom + period, False),
                            (bottom, top if top > bottom else top + period, True)):
        halves.append(tuple(_unit_domain(splines.piece(c, lo, hi), reverse) for c in (row2, cross2)))
    left = np.cross(normal, end.out)
    middle = [float((h[0](np.array([0.5]))[0] - end.center) @ left) for h in halves]
    if middle[0] > 0 > middle[1]:
        return halves[0], halves[1]
    if middle[1] > 0 > middle[0]:
        return halves[1], halves[0]
    raise ValidityError("a limit section does not lie on both sides of its branch across the plane of the "
                        "junction: GenCone closes junctions of sections round their branch")


def _reversed_field(curve):
    return Nurbs(curve.degree, curve.knots, -curve.poles)


def planar_y_junction(ends, normal, node=None, tangent=False, where="the junction", require_planar=True):
    """The :class:`Junction` of three :class:`JunctionEnd` s whose trajectories lie in the plane
    of ``normal`` (see the module); raises :class:`ValidityError` naming ``where`` and the
    ``node`` (its point) when its holes are not planar or their boundaries cross (``tangent``:
    the node is of the thesis' kind, its branches leaving tangent, which the error says).
    ``require_planar`` False skips the planar test (benchmarks fill such holes by other means)."""
    normal = np.asarray(normal, float) / np.linalg.norm(normal)
    node = np.mean([e.center for e in ends], axis=0) if node is None else np.asarray(node, float)
    first = ends[0].out - (ends[0].out @ normal) * normal
    first /= np.linalg.norm(first)
    side = np.cross(normal, first)
    angle = [float(np.arctan2(e.out @ side, e.out @ first)) % (2 * np.pi) for e in ends]
    order = sorted(range(len(ends)), key=lambda k: angle[k])
    halves = [half_sections(e, normal) for e in ends]
    pairs = [(k, order[(i + 1) % len(order)]) for i, k in enumerate(order)]

    def build(factor):
        out = []
        for k, j in pairs:
            (a, a_cross), (b, b_cross) = halves[k][0], halves[j][1]
            a_cross = _reversed_field(a_cross)  # S_k's cone's derivative turned toward the node
            out.append(bridge_module.bridge(a, a_cross, b, b_cross,
                                            la=factor * bridge_module.default_scale(a, b, a_cross),
                                            lb=factor * bridge_module.default_scale(a, b, b_cross)))
        return out, [[poles[0] for _, _, poles in out], [poles[-1] for _, _, poles in out]]

    bridges, holes = build(1.0)
    size = max(float(np.max(np.ptp(np.concatenate([p.reshape(-1, 3) for _, _, p in bridges]), axis=0))), 1e-300)
    for hole, rows in ((0, slice(0, 2)), (1, slice(-2, None))):
        level = float(holes[hole][0][0] @ normal)
        worst = 0.0
        for degree, knots, poles in bridges:
            edge = poles[rows]  # the side curve's row and the next: their difference is R_s there
            worst = max(worst, float(np.max(np.abs(edge[0] @ normal - level))),
                        float(np.max(np.abs((edge[1] - edge[0]) @ normal))))
        if require_planar and worst > PLANAR_RTOL * size:
            raise ValidityError(
                "%s at %s cannot be closed yet: its %s hole is not planar (its boundary leaves the plane by %.3g mm); "
                "GenCone closes junctions whose branches lie in one plane near the node with one section size "
                "there (the general hole fill is to come)" % (
                    where, "(%.6g, %.6g, %.6g)" % tuple(node), ("upper", "lower")[hole], worst))
    # The bridges' Hermite lengths: the chord between the half-sections (the natural length, kept
    # wherever the holes' boundaries stay simple: every sharp junction of the tests), shortened
    # by BRIDGE_SHORTEN steps where a bridge's side curve would overshoot across its neighbour's (two
    # branches leaving tangent: their trunk bridges' ends arrive along the branches, and at full
    # length the side curves cross the trunk's axis). Any length keeps the bridges G1.
    for step in range(BRIDGE_STEPS + 1):
        crossing = [_hole_crossing(h, normal) for h in holes]
        if all(c is None for c in crossing):
            break
        if step < BRIDGE_STEPS:
            bridges, holes = build(BRIDGE_SHORTEN ** (step + 1))
    else:
        hole = next(i for i, c in enumerate(crossing) if c is not None)
        raise ValidityError(
            "%s at %s cannot be closed: the boundary of its %s hole runs into itself near (%.6g, %.6g, %.6g) "
            "(the bridges between its branches cross)%s" % (
                where, "(%.6g, %.6g, %.6g)" % tuple(node), ("upper", "lower")[hole], *crossing[hole],
                "; its branches leave the node tangent to each other (the thesis' own junction) and curve apart "
                "too little within the limit sections: give them more curvature or room" if tangent else ""))
    return Junction(bridges, pairs, holes, normal)


def _hole_crossing(curves, normal, samples=96):
    """A point where the hole's boundary (cubic Bezier curves, closed in turn, in a plane of
    ``normal``) crosses itself, or None: the polylines of the curves (``samples`` segments each:
    their chords stay on the convex side near a cusp, so two curves leaving a corner together
    meet only there) tested segment against segment, but for neighbours at their common ends."""
    from .g1 import bezier

    e1 = np.cross(normal, [1.0, 0, 0])
    if np.linalg.norm(e1) < 0.5:
        e1 = np.cross(normal, [0, 1.0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(normal, e1)
    t = np.linspace(0, 1, samples + 1)
    points = [bezier.evaluate(c, t) for c in curves]
    segments = np.concatenate([np.stack([p[:-1] @ np.c_[e1, e2], p[1:] @ np.c_[e1, e2]], axis=1) for p in points])
    owner = np.repeat(np.arange(len(curves)), samples)
    index = np.tile(np.arange(samples), len(curves))
    a, b = np.triu_indices(len(segments), 1)
    # segments that touch by construction: consecutive ones of a curve, and a curve's last with the next's first
    n = len(curves)
    same = (owner[a] == owner[b]) & (np.abs(index[a] - index[b]) <= 1)
    joined = ((owner[b] == (owner[a] + 1) % n) & (index[a] == samples - 1) & (index[b] == 0)) | \
             ((owner[a] == (owner[b] + 1) % n) & (index[b] == samples - 1) & (index[a] == 0))
    keep = ~(same | joined)
    a, b = a[keep], b[keep]
    p, r = segments[a, 0], segments[a, 1] - segments[a, 0]
    q, s = segments[b, 0], segments[b, 1] - segments[b, 0]
    cross = r[:, 0] * s[:, 1] - r[:, 1] * s[:, 0]
    qp = q - p
    with np.errstate(divide="ignore", invalid="ignore"):
        u = (qp[:, 0] * s[:, 1] - qp[:, 1] * s[:, 0]) / cross
        v = (qp[:, 0] * r[:, 1] - qp[:, 1] * r[:, 0]) / cross
    hit = (cross != 0) & (u >= 0) & (u <= 1) & (v >= 0) & (v <= 1)
    if not hit.any():
        return None
    k = int(np.argmax(hit))
    x = p[k] + u[k] * r[k]
    level = float(curves[0][0] @ normal)
    return tuple(x[0] * e1 + x[1] * e2 + level * normal)


def sections_apart(points_at, radii, d, a=0.0):
    """The smallest clearance between the spheres round any two limit sections at distance d
    from the node, less ``a`` times the smaller diameter (negative: closer than the rule asks;
    with a = 0, negative where the spheres overlap): the check of a user-set distance."""
    radii = np.asarray(radii, float)
    p = points_at(d)
    worst = np.inf
    for i in range(len(p)):
        for j in range(i + 1, len(p)):
            gap = np.linalg.norm(p[i] - p[j]) - radii[i] - radii[j] - a * 2 * min(radii[i], radii[j])
            worst = min(worst, gap)
    return float(worst)


def limit_distances(points_at, radii, length, a=LIMIT_A):
    """The limit sections' distance d from a node, the same on its branches: the smallest d (to
    1e-6 of the shortest branch) at which the spheres round any two limit sections (radius
    ``radii[k]``, the section's circumscribed radius) are at least ``a`` times the smaller
    diameter apart. ``points_at(d)`` gives the branches' trajectory points at arc length d from
    the node (k, 3); ``length`` is the room on the shortest branch. None when no d below it
    works."""
    radii = np.asarray(radii, float)

    def clear(d):
        p = points_at(d)
        for i in range(len(p)):
            for j in range(i + 1, len(p)):
                if np.linalg.norm(p[i] - p[j]) - radii[i] - radii[j] < a * 2 * min(radii[i], radii[j]):
                    return False
        return True

    lo, d = 0.0, max(float(radii.max()), 1e-9 * length)
    while not clear(min(d, length)):
        if d >= length:
            return None
        lo, d = d, 2 * d
    hi = min(d, length)
    while hi - lo > 1e-6 * length:
        mid = 0.5 * (lo + hi)
        if clear(mid):
            hi = mid
        else:
            lo = mid
    return hi


def branches_apart(polylines, radii, names=None):
    """The first pair of branches whose tubes run into each other, or None: two tubes round
    trajectories (``polylines`` (n_k, 3), each with its section's circumscribed radius and the
    polyline's largest chord sag, ``radii[k] = (radius, sag)``) are apart where their
    trajectories stay farther than the sum of the radii and sags, and do meet where they come
    closer than the radii's sum (two balls round points of them overlap). Returns
    (i, j, distance, point) for the closest offending pair of segments. Adjacent branches give
    only the parts of their polylines beyond their junction's limit sections."""
    from .validity.broadphase import aabb_pairs
    from .validity.primitives import segment_distance

    segments, owner = [], []
    for k, line in enumerate(polylines):
        line = np.asarray(line, float)
        if len(line) < 2:
            continue
        segments.append(np.stack([line[:-1], line[1:]], axis=1))
        owner.append(np.full(len(line) - 1, k))
    if len(segments) < 2:
        return None
    seg = np.concatenate(segments)
    owner = np.concatenate(owner)
    reach = np.array([radii[k][0] + radii[k][1] for k in owner])
    lo = np.minimum(seg[:, 0], seg[:, 1]) - reach[:, None]
    hi = np.maximum(seg[:, 0], seg[:, 1]) + reach[:, None]
    a, b = aabb_pairs(lo, hi)
    keep = owner[a] != owner[b]
    a, b = a[keep], b[keep]
    if not len(a):
        return None
    dist, s, _ = segment_distance(seg[a, 0], seg[a, 1], seg[b, 0], seg[b, 1])
    clear = np.array([radii[i][0] + radii[j][0] + radii[i][1] + radii[j][1] for i, j in zip(owner[a], owner[b])])
    bad = dist < clear
    if not bad.any():
        return None
    k = int(np.argmin(np.where(bad, dist - clear, np.inf)))
    point = seg[a[k], 0] + s[k] * (seg[a[k], 1] - seg[a[k], 0])
    return int(owner[a[k]]), int(owner[b[k]]), float(dist[k]), point


def junction_normal(ends):
    """The normal of the plane of a junction's tangents (VII.3.2.1.2): the plane through the node
    closest to the branches' directions (their smallest singular direction), turned so that the
    branches run counter-clockwise round it in the order given when they can."""
    outs = np.array([e.out for e in ends], float)
    normal = np.linalg.svd(outs)[2][-1]
    turn = sum(np.cross(outs[k], outs[(k + 1) % len(outs)]) for k in range(len(outs)))
    if turn @ normal < 0:
        normal = -normal
    return normal / np.linalg.norm(normal)


def _tilt(x, s, angle=None):
    """m such that x + m s points at ``angle`` (TILT) from x, turned toward s (in their plane)."""
    angle = TILT if angle is None else angle
    xl = float(np.linalg.norm(x))
    xh = x / xl
    s_par = float(s @ xh)
    s_perp = float(np.linalg.norm(s - s_par * xh))
    t = np.tan(angle)
    denominator = s_perp - s_par * t
    if denominator <= 1e-9 * float(np.linalg.norm(s)):
        raise ValidityError("a limit section runs along its own cone at a hole's corner: the junction has no corner there")
    return xl * t / denominator


def _acceleration(end, v, w):
    """The second derivative of the curve on the end's cone that passes its limit section at the
    section's parameter v with velocity w (a tangent vector there): alpha^2 c_uu + 2 alpha beta
    c_uv + beta^2 c_vv for w = alpha c_u + beta c_v, u along the cone, v along the section."""
    x = np.array([v])
    row = end.row.evaluate(x, nd=2)
    cross = end.cross.evaluate(x, nd=1)
    c_u, c_v = cross[0][0], row[1][0]
    (alpha, beta), *_ = np.linalg.lstsq(np.stack([c_u, c_v], axis=1), w, rcond=None)
    return alpha ** 2 * end.cross2(x)[0] + 2 * alpha * beta * cross[1][0] + beta ** 2 * row[2][0]


def _side(degree, knots, poles, end):
    """A bridge's side curve at s = ``end`` and its derivative in s there pointing into the
    bridge, both Bezier in t."""
    if end == 0:
        return poles[0], degree / (knots[degree + 1] - knots[1]) * (poles[1] - poles[0])
    return poles[-1], -degree / (knots[-2] - knots[-degree - 2]) * (poles[-1] - poles[-2])


def _patch(degree, knots, poles):
    """A junction patch (s along its first axis, Bezier in t) as a cone-like SurfacePatch."""
    from .cone import SurfacePatch

    m = np.asarray(poles).shape[1]
    return SurfacePatch(int(degree), np.asarray(knots, float), False, m - 1,
                        np.r_[[0.0] * m, [1.0] * m], False, np.asarray(poles, float), (0.0, 1.0), -1)


def junction_patches(junction):
    """Every face of a junction as a :class:`GenCone.core.cone.SurfacePatch` (bridges, then the
    fills' quads; a planar junction's holes are planar faces, not patches)."""
    out = [_patch(*b) for b in junction.bridges]
    for f in junction.fills or []:
        for q in f.quads:
            out.append(_patch(f.degree, np.r_[[0.0] * (f.degree + 1), [1.0] * (f.degree + 1)], q))
    return out


def junction_crossings(junction, neighbours=()):
    """The crossing facets of a fine grid on the junction's patches and ``neighbours`` ((patch,
    end) pairs: the cones' faces ending at the node, and which end): 0 when nothing runs
    through anything (:mod:`GenCone.core.validity.junction`)."""
    from .validity.junction import grid_crossings, patch_grids

    patches = junction_patches(junction)
    grids = patch_grids(patches, neighbours)
    # (each cone's own triangles: its validity check's, on the whole cone)
    return grid_crossings(grids, skip_self=range(len(patches), len(grids)))


def y_junction(ends, node=None, where="the junction", neighbours=None):
    """:func:`y_junction_at` at the first of TILTS whose patches are clear of each other and of
    ``neighbours`` (the cones' patches ending at the node; None: the first tilt, unchecked);
    raises :class:`ValidityError` naming the node when none is. The bridges whose arcs are far
    from corresponding by length are walked at a pace (VII.3.2.2) first; where no tilt makes
    that junction sound (a crowded node: the cube node of six shapes), the parametric
    correspondence is kept (``Junction.paces`` all None)."""
    if neighbours is None:
        return y_junction_at(ends, node, where)
    node = np.mean([e.center for e in ends], axis=0) if node is None else np.asarray(node, float)
    last = None
    for paced in (True, False):
        unpaced = False  # a junction built without any pace: the next round would build it again
        for tilt in TILTS:
            try:
                junction = y_junction_at(ends, node, where, tilt, paced)
            except ValidityError as err:
                last = err
                continue
            unpaced = unpaced or not any(p is not None for p in junction.paces or [])
            count = junction_crossings(junction, neighbours)
            if not count:
                junction.tilt = tilt
                return junction
            last = None
        if unpaced:
            break
    if last is not None:
        raise last
    raise ValidityError(
        "%s at (%.6g, %.6g, %.6g) cannot be closed: its patches run into each other or into a branch (%d crossing "
        "facets); give the branches more room at the node (a wider angle between them, smaller sections)" % (
            (where,) + tuple(node) + (count,)))


def _facets(points, eps=1e-9):
    """The facets of the convex hull of a few points (every triple with all points on one side),
    each as (i, j, l, outward unit normal): brute force, the valence of a node being small. Points
    in one plane give every triple twice, once for each side."""
    out = []
    k = len(points)
    for i in range(k):
        for j in range(i + 1, k):
            for l in range(j + 1, k):
                n = np.cross(points[j] - points[i], points[l] - points[i])
                length = np.linalg.norm(n)
                if length < 1e-12:
                    continue
                n = n / length
                h = (points - points[i]) @ n
                if np.all(h <= eps):
                    out.append((i, j, l, n))
                if np.all(h >= -eps):
                    out.append((i, j, l, -n))
    return out


def junction_faces(ends):
    """The holes of a junction as faces of the convex hull of its branches' directions (thesis
    VII.3.3's generalisation: its three-branch junction has two triangular holes, its sketches
    of more branches a hole between every three neighbours): [(vertices, normal)], the vertices
    (indices into ``ends``) counter-clockwise round the face's outward unit normal. Each hull
    edge (two branches next to each other) is a bridge, each face a hole, each branch's section
    cut once per face round it.

    Three branches always make one triangle seen from both sides: its normal is the plane of
    the tangents' (:func:`junction_normal`) when they lie in one plane through the node, and
    the right one when they do not: a tripod's three legs leaving downwards have holes above
    and below the node (the plane closest to the directions through the node would be upright),
    three branches at right angles (a cube's corner) holes toward and away from the corner (the
    closest plane is any: the directions' singular values are equal); more branches
    in one plane (or nearly: facets within MERGE_ANGLE of each other are one face) make one
    polygon seen from both sides, the Y junction's two holes with more sides; others a closed
    polyhedron (the six directions of a cube: an octahedron, eight triangular holes)."""
    outs = np.array([e.out for e in ends], float)
    outs /= np.linalg.norm(outs, axis=1, keepdims=True)
    k = len(outs)

    def ccw(vertices, normal):
        c = outs[list(vertices)].mean(axis=0)
        e1 = outs[vertices[0]] - c
        e1 -= (e1 @ normal) * normal
        if np.linalg.norm(e1) < 1e-12:
            e1 = np.cross(normal, [1.0, 0, 0]) if abs(normal[0]) < 0.9 else np.cross(normal, [0, 1.0, 0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(normal, e1)
        return tuple(sorted(vertices, key=lambda v: float(np.arctan2((outs[v] - c) @ e2, (outs[v] - c) @ e1))))

    facets = _facets(outs)
    group = list(range(len(facets)))

    def find(a):
        while group[a] != a:
            group[a] = group[group[a]]
            a = group[a]
        return a

    for a in range(len(facets)):
        for b in range(a + 1, len(facets)):
            shared = len(set(facets[a][:3]) & set(facets[b][:3]))
            if shared >= 2 and facets[a][3] @ facets[b][3] > np.cos(MERGE_ANGLE):
                group[find(a)] = find(b)
    faces = {}
    for a, f in enumerate(facets):
        vertices, normal = faces.setdefault(find(a), (set(), np.zeros(3)))
        vertices.update(f[:3])
        faces[find(a)] = (vertices, normal + f[3])
    out = []
    for vertices, normal in faces.values():
        normal = normal / np.linalg.norm(normal)
        out.append((ccw(tuple(sorted(vertices)), normal), normal))
    return out


def _snap(row, x, share=None):
    """The section parameter x moved onto the row's nearest knot when within ``share`` (SNAP) of
    the knot span from it (see :func:`snapped_extremes`)."""
    share = SNAP if share is None else share
    a, b = row.domain
    knots = np.unique(row.knots[(row.knots >= a) & (row.knots <= b)])
    k = int(np.argmin(np.abs(knots - x)))
    spans = np.diff(knots)
    span = spans[min(k, len(spans) - 1)] if x >= knots[k] else spans[max(k - 1, 0)]
    if abs(knots[k] - x) < share * span:
        x = float(knots[k])
        if x >= b:
            x = a
    return x


def _parts(ends, faces, label):
    """Each hull edge's bridge ends: {(k, j): (F0, F1, part of k, part of j)} with the bridge
    from branch k to branch j (k before j in face F0's cycle), its side at s = 0 in hole F0 and
    at s = 1 in hole F1, and each part (curve, cross field, (x0, x1)) the arc of its limit
    section from its cut for F0 (the section's highest point along F0's normal, snapped) to its
    cut for F1, the arc facing the other branch and holding no other cut."""
    cut = {}
    for f, (vertices, normal) in enumerate(faces):
        for v in vertices:
            e = ends[v]
            side = normal - (normal @ e.out) * e.out
            if np.linalg.norm(side) < np.sin(np.radians(5.0)):
                raise ValidityError("%s cannot be closed: one of its holes faces along a branch (the branches "
                                    "leave the node on one side of it): spread them" % label)
            cut[v, f] = _snap(e.row, height_extremes(e.row, e.center, side / np.linalg.norm(side))[0])
    edges = {}
    for f, (vertices, _) in enumerate(faces):
        for i, k in enumerate(vertices):
            j = vertices[(i + 1) % len(vertices)]
            key = (min(k, j), max(k, j))
            if key in edges:
                edges[key] = edges[key] + (f,)
            else:
                edges[key] = ((k, j), f)
    out = {}
    for key, value in edges.items():
        if len(value) != 3:
            raise ValueError("GenCone defect: the junction's hull edge %s has %d faces" % (key, len(value) - 1))
        (k, j), f0, f1 = value
        parts = []
        for v, w in ((k, j), (j, k)):
            e = ends[v]
            a, b = e.row.domain
            period = b - a
            x0, x1 = cut[v, f0], cut[v, f1]
            others = [cut[v, f] for f in range(len(faces)) if (v, f) in cut and f not in (f0, f1)]
            forward = (x1 - x0) % period
            # the forward arc x0 -> x1 holds no other cut, or the backward one
            fwd_free = all((y - x0) % period >= forward for y in others)
            bwd_free = all((y - x1) % period >= period - forward for y in others)
            if others:
                if fwd_free == bwd_free:
                    raise ValidityError("%s cannot be closed: the cuts of a limit section for its holes are not in "
                                        "the order of the holes round its branch (a section too far from round for "
                                        "this node)" % label)
                reverse = not fwd_free
            else:  # two holes (branches round one plane): j follows k counter-clockwise round F0's
                # normal, so k's arc toward j is on its left (normal x out), j's toward k on its right
                # (the other branch's own direction cannot tell: a T's straight-through pair)
                row2, _ = _two_periods(e.row)
                mid_f = row2(np.array([x0 + 0.5 * forward]))[0]
                mid_b = row2(np.array([x1 + 0.5 * (period - forward)]))[0]
                toward = np.cross(faces[f0][1], e.out) * (1.0 if v == k else -1.0)
                reverse = float((mid_b - mid_f) @ toward) > 0
            row2, _ = _two_periods(e.row)
            cross2, _ = _two_periods(e.cross)
            lo, hi = (x0, x0 + forward) if not reverse else (x1, x1 + period - forward)
            curves = tuple(_unit_domain(splines.piece(c, lo, hi), reverse) for c in (row2, cross2))
            parts.append((curves[0], curves[1], (x0, x1), (lo, hi, reverse)))
        out[k, j] = (f0, f1, parts[0], parts[1])
    return out


def y_junction_at(ends, node=None, where="the junction", tilt=None, paced=True):
    """The general junction of k :class:`JunctionEnd` s (any directions, any sections round
    their branches, each end with ``cross2``): the holes are the faces of the hull of the
    branches' directions (:func:`junction_faces`; three branches: the two faces of the plane of
    the tangents, :func:`junction_normal`), each limit section cut at its highest point along
    each hole's normal (moved onto a knot next to it, :func:`snapped_extremes`), a quintic
    bridge on every hull edge between the arcs of its two branches' sections that face each
    other, and each hole filled by :func:`GenCone.core.g1.fill.fill_hole` (as many sides as
    branches round it).

    At a hole's corner (a half-section's end) the two bridges that meet there are turned by
    ``tilt`` (TILT) from their cone's direction toward their own side, so that the hole has a
    real corner (the planar junction's are cusps), and their second derivative across the section there is
    the cone's own along the same direction: both bridges then have the cone's curvature at the
    corner, which the fill's twist there needs (BRANCHING-NOTES trap 1). Every join is G1 by
    construction; the fill's seams are certified by their identities' coefficients."""
    from .g1 import fill as fill_module

    node = np.mean([e.center for e in ends], axis=0) if node is None else np.asarray(node, float)
    label = "%s at (%.6g, %.6g, %.6g)" % ((where,) + tuple(node))
    for e in ends:
        if e.cross2 is None:
            raise ValueError("the general junction needs each cone's second derivative at its limit section")
    faces = junction_faces(ends)
    parts = _parts(ends, faces, label)
    bridges, pairs, sides, paces = [], [], {}, []
    one = np.array([0.0, 1.0])
    for (k, j), (f0, f1, (a, a_cross, xa, arc_a), (b, b_cross, xb, arc_b)) in parts.items():
        a_cross = _reversed_field(a_cross)
        # the Hermite lengths of the arcs as they are: a pace leaves them (and so the corners)
        la = bridge_module.default_scale(a, b, a_cross)
        lb = bridge_module.default_scale(a, b, b_cross)
        pace = None
        if paced and min(a.degree, b.degree) <= PACED_DEGREE and correspond.mismatch(a, b) > MATCH:
            # VII.3.2.2: the arcs joined at equal shares of length, the one of the lower degree
            # walked at the other's pace (composed: degree 3 x 3)
            if b.degree <= a.degree:
                phi, before, after = correspond.pace(a, b, PACE_TARGET)
                b, b_cross = correspond.compose(b, phi), correspond.compose(b_cross, phi)
                pace = Pace(phi, j, *(float(x) for x in arc_b[:2]), bool(arc_b[2]), before, after)
            else:
                phi, before, after = correspond.pace(b, a, PACE_TARGET)
                a, a_cross = correspond.compose(a, phi), correspond.compose(a_cross, phi)
                pace = Pace(phi, k, *(float(x) for x in arc_a[:2]), bool(arc_a[2]), before, after)
            # the armature's tangent lengths by Coons' criterion for 2D arcs (VII.3.2.2, [COON 87]):
            # a cubic whose end tangents turn by theta is closest to the circular arc through its
            # ends with tangents of chord / cos^2(theta / 4) (chord x 1 for a straight armature)
            coons = coons_factor(a_cross, b_cross)
            la, lb = la * coons, lb * coons
        paces.append(pace)
        da, db = splines.derivative(a)(one), splines.derivative(b)(one)
        ax, bx = a_cross(one), b_cross(one)
        ma = [_tilt(ax[0], da[0], tilt), -_tilt(ax[1], -da[1], tilt)]
        mb = [-_tilt(-bx[0], db[0], tilt), _tilt(-bx[1], -db[1], tilt)]
        # the corners' second derivatives: the cones' own along the bridges' side curves
        wa = [_acceleration(ends[k], xa[c], la * (ax[c] + ma[c] * da[c])) for c in (0, 1)]
        wb = [_acceleration(ends[j], xb[c], lb * (bx[c] + mb[c] * db[c])) for c in (0, 1)]
        patch = bridge_module.bridge(a, a_cross, b, b_cross, la=la, lb=lb, ma=ma, mb=mb, second=(wa, wb))
        bridges.append(patch)
        pairs.append((k, j))
        sides[k, j, f0] = _side(*patch, 0)
        curve, cross = _side(*patch, 1)
        sides[j, k, f1] = (curve[::-1], cross[::-1])  # run the other way round the hole F1
    holes, fills = [], []
    names = ("upper", "lower") if len(faces) == 2 else None
    for f, (vertices, _) in enumerate(faces):
        boundary = [sides[vertices[i], vertices[(i + 1) % len(vertices)], f] for i in range(len(vertices))]
        curves, crosses = [c for c, _ in boundary], [d for _, d in boundary]
        name = names[f] if names else "hole between branches %s" % ", ".join(str(v + 1) for v in vertices)
        try:
            fills.append(fill_module.fill_hole(curves, crosses))
        except fill_module.FillError as err:
            raise ValidityError("%s cannot be closed: its %s%s: %s" % (label, name, " hole" if names else "", err))
        holes.append(curves)
    return Junction(bridges, pairs, holes, faces[0][1], fills, TILT if tilt is None else tilt, faces, paces)
