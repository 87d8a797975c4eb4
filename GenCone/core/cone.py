"""The generalized cone: sampling along the profile and B-spline surface (thesis III.1, II.3).

For each profile parameter p the section sits at arc length s = P_x(p) L of the trajectory,
in the frame F(s) = (N, B, TG), turned by the orientation O and scaled by P_y(p):

    CG(p, S) = T(s) + F(s) . Omega(O) . Pi(p) . S = T(s) + A(p) . S   (thesis (3.1), t = f(p))

The surface is the thesis' double interpolation of the point matrix M[i, j] = CG(p_i, S(v_j))
(II.3.2, Annexe 2), organised so that each direction is refined on its own:

* v, along the section. Interpolating a row of M is a linear operator D that reproduces
  constants, so D(M[i]) = T(p_i) + A(p_i) . D(S): the section is interpolated once, in its own
  plane, and every row of poles is that curve moved by A(p_i). Each section edge is sampled by
  arc length and refined until the cubic is within its share of the tolerance; a straight
  edge or a smooth polynomial B-spline edge is used exactly as it is.
* u, along p. Each section pole Q_j follows a "pole track" G_j(p) = T(s(p)) + A(p) Q_j, and
  the tracks are interpolated in p. A surface point is a convex combination of the tracks
  (partition of unity), so max_j |G_j(p) - interpolant_j(p)| bounds the surface's distance to
  the cone of the interpolated section; samples are added until that bound meets its share.

The result is a C2 polynomial B-spline per face. Exact rational circles were measured and
rejected: their C0 knots fail OCC's BOP check (as FreeCAD's Part Sweep does) and OCC's mass
properties are off by up to 1% on rational faces, while the cubic surface is within Tolerance
and measures right.
"""

from dataclasses import dataclass, field
from functools import cached_property
from typing import List, Optional, Tuple

import numpy as np

from .bspline import Nurbs, _product, basis_derivatives, distinct_knots, evaluate_poles, find_span, spline_interpolation
from .errors import InputError, NonPlanarSectionError, OpenSectionError, ProfileError, ValidityError
from .linalg import clip, cross, norm
from .frames import FRAME_MODES, make_frames, unit_tangent
from .laws import (TWIST_ALONG, ConstantProfile, LinearTwist, MatchedProfile, OrientationLaw, ProfileLaw, TwistLaw,
                   turning_points)
from .path import CircularArc, Path, torsion
from .morph import plan_morph
from .sampling import (MIDPOINT_MARGIN, adaptive_interpolation, adaptive_segments, central_difference,
                       circle_interpolation, circle_tangent_error, tangent_angles)

_JOIN_TOL = 1e-7

#: Degree of the interpolating surfaces. Quintic rather than the thesis' cubic: the error falls
#: like h^6 instead of h^4, so a tube within 1e-5 mm needs about a fifth of the poles, and every
#: later step (OCC faces, sewing, booleans) is that much lighter.
DEGREE = 5


def _cut_at_stops(curve):
    """A section curve cut where it stops or turns inside itself: doubled or tripled control
    points (thesis III.2.4.3 and the "C2 but not G2" sections of III.2.3.2.2), or a polynomial
    curve's knot of full multiplicity. The pieces become edges of the section, so the surface
    gets an edge where the section has a corner, as it does at a polygon's vertices. Curves
    without repeated poles or full knots are returned whole, untested (no cost for circles,
    ellipses and ordinary splines)."""
    from .path import split_at_weak_knots

    if curve.degree < 2:
        return [curve]
    repeated = np.any(np.linalg.norm(np.diff(curve.poles, axis=0), axis=1)
                      <= 1e-12 * max(1.0, float(np.abs(curve.poles).max())))
    lo, hi = curve.domain
    inner = curve.knots[(curve.knots > lo) & (curve.knots < hi)]
    full = (not curve.rational and len(inner) > 0
            and distinct_knots(inner)[1].max() >= curve.degree)
    if not (repeated or full):
        return [curve]
    return [piece.curve for piece in split_at_weak_knots(curve)]


@dataclass
class Section:
    """The section: curves in its own local coordinates (x -> N, y -> B, z -> TG), in order."""

    curves: List[Nurbs]
    closed: bool = False

    @classmethod
    def from_curves(cls, curves, join_tol=_JOIN_TOL):
        curves = [c if c.dim == 3 else Nurbs(c.degree, c.knots, np.c_[c.poles, np.zeros(len(c.poles))], c.weights,
                                             c.periodic) for c in curves]
        if not curves:
            raise InputError("the section has no edge")
        curves = [piece for c in curves for piece in _cut_at_stops(c)]
        size = max(1.0, max(float(np.ptp(c.poles, axis=0).max()) for c in curves))
        for i in range(len(curves) - 1):
            a = curves[i].ends()[1]
            b = curves[i + 1].ends()[0]
            if np.linalg.norm(a - b) > 10 * join_tol * size:
                raise InputError("the section is not one connected wire: edge %d does not end where edge %d starts" % (i + 1, i + 2))
        start = curves[0].ends()[0]
        end = curves[-1].ends()[1]
        return cls(curves, bool(np.linalg.norm(end - start) <= 10 * join_tol * size))

    @property
    def planar(self):
        poles = np.concatenate([c.poles for c in self.curves])
        return bool(np.all(np.abs(poles[:, 2]) <= 1e-9 * max(1.0, float(np.abs(poles).max()))))


@dataclass
class ConeSpec:
    """Everything a generalized cone depends on, in plain numpy objects."""

    trajectory: Path
    section: Section
    profile: ProfileLaw = field(default_factory=ConstantProfile)
    twist: TwistLaw = field(default_factory=LinearTwist)
    twist_along: str = "Trajectory"
    frame_mode: str = "Frenet"
    up_vector: Tuple[float, float, float] = (0.0, 0.0, 1.0)
    spread_closing_twist: bool = True
    orientation: Optional[OrientationLaw] = None
    profile2: Optional[ProfileLaw] = None  # scale of the section's y (thesis III.2.1); None: the profile's
    profile3: Optional[ProfileLaw] = None  # scale of its z, for non-planar sections (thesis III.2.2.2)
    sections: Optional[List[Tuple[float, Section]]] = None  # key sections at p > 0 (morphing, III.2.3.2)
    solid: bool = True
    tolerance: float = 1e-3
    #: how far (radians) the surface's normals may be off the exact cone's
    angular_tolerance: float = 1e-4

    def __post_init__(self):
        # orientation keys that only turn the section about the tangent leave a centred circle
        # on itself: the cone is the same without them, and without them its faces are not cut at
        # the keys (where the polynomial circle, turned two ways, would meet at an angle of its
        # own error, 3-5e-6 rad)
        law = self.orientation
        if law is not None and getattr(law, "roll_only", False) and centred_circle(self) is not None:
            self.orientation = None


@dataclass
class SectionPiece:
    """One section edge as the polynomial B-spline the surface uses in v."""

    degree: int
    knots: np.ndarray
    poles: np.ndarray  # (n, 3) in section-local coordinates; periodic ones stored unwrapped
    periodic: bool
    error: float  # distance to the exact edge, in the section plane (0 when exact)
    angle: float = 0.0  # largest angle between its tangents and the exact edge's (radians)


@dataclass
class SurfacePatch:
    """One B-spline face: u runs along p over ``u_range``, v along one section edge."""

    u_degree: int
    u_knots: np.ndarray
    u_periodic: bool
    v_degree: int
    v_knots: np.ndarray
    v_periodic: bool
    poles: np.ndarray  # (nu, nv, 3); periodic directions are stored unwrapped
    u_range: Tuple[float, float]
    section_index: int


@dataclass
class ConeGeometry:
    """What :func:`build_cone` returns: the faces and how to close them."""

    patches: List[SurfacePatch]
    segments: List[Tuple[float, float]]
    start_cap: str  # "planar", "point", "ruled" (patches in cap_patches) or "none"
    end_cap: str
    ring: bool
    samples: int  # distinct profile parameters sampled
    section_samples: int
    error_bound: float  # bound on the distance from the surface to the exact cone
    cap_patches: List[SurfacePatch] = field(default_factory=list)
    angle_error_bound: float = 0.0  # estimate of the largest angle between its normals and the exact cone's


def _closed_net(poles, degree, periodic, axis):
    """The control polygon of one direction, closed when it is periodic (poles stored
    unwrapped: the last ``degree`` repeat the first)."""
    if not periodic:
        return poles
    n = poles.shape[axis] - degree
    if axis == 0:
        return np.concatenate([poles[:n], poles[:1]], axis=0)
    return np.concatenate([poles[:, :n], poles[:, :1]], axis=1)


def _triple(a, b, c):
    """a . (b x c) for vectors given by their components (3, ...): contiguous component arrays
    make this a few whole-array steps (a cross product on (m, 3) rows is several times slower)."""
    return (a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2])
            + a[2] * (b[0] * c[1] - b[1] * c[0]))


def outward_point(patch, samples=256):
    """(point, outward unit normal, natural normal S_u x S_v) at a point of a patch whose v runs
    once round a closed section (v periodic): at the middle u, the section's point farthest
    from the section's mean point. The farthest point of a closed curve is where it touches the
    sphere round that point, so the way out of the tube there is away from it, whatever the
    section's shape; the surface normal there (across the section's tangent, which the
    direction from the centre is too) is that way turned within the plane across the tangent
    by the cone's taper, less than a right angle. A cone ending at a junction has no caps, so
    :func:`net_volume` cannot tell which way its faces point; this needs no closed net."""
    if not patch.v_periodic:
        raise ValueError("outward_point needs a patch round its whole section")
    u0, u1 = patch.u_range if patch.u_range is not None else (patch.u_knots[patch.u_degree],
                                                                patch.u_knots[-patch.u_degree - 1])
    u = 0.5 * (u0 + u1)
    v0, v1 = patch.v_knots[patch.v_degree], patch.v_knots[-patch.v_degree - 1]
    rows = evaluate_poles(patch.u_knots, patch.u_degree, patch.poles, [u], nd=1)  # (2, 1, nv, 3)
    vs = v0 + (v1 - v0) * np.arange(samples) / samples
    point, s_v = evaluate_poles(patch.v_knots, patch.v_degree, rows[0][0], vs, nd=1)
    s_u = evaluate_poles(patch.v_knots, patch.v_degree, rows[1][0], vs)[0]
    r = point - point.mean(axis=0)
    k = int(np.argmax(np.einsum("ij,ij->i", r, r)))
    natural = np.cross(s_u[k], s_v[k])
    normal = natural if natural @ r[k] > 0 else -natural
    return point[k], normal / np.linalg.norm(normal), natural


def net_volume(geometry):
    """Signed volume enclosed by the control nets of the cone's faces, every lateral face
    taken with its natural normal S_u x S_v, and the planar caps or apex points closing them
    (None for open cones and ruled caps). Returns (volume, scale): the sum of the magnitudes
    of the terms, which tells how far the sign can be trusted.

    The lateral faces are all parametrised the same way (u along p, v along the section), so
    their natural normals all point out of the solid or all into it: the sign says which,
    without OCC's point classification (``Part.Solid``: ~1.4 ms a face). The nets are within
    a few tolerances of the surfaces, so the sign is that of the solid unless the cone is
    nearly flat, which ``scale`` shows. Caps close the net: on u = u0 the lateral boundary runs
    with v decreasing, so the start cap's polygon is taken with v increasing, the end cap's
    reversed.
    """
    if geometry.cap_patches or not (geometry.ring or "none" not in (geometry.start_cap, geometry.end_cap)):
        return None
    patches = geometry.patches
    origin = (patches[0].poles.reshape(-1, 3) if len(patches) == 1 else
              np.concatenate([p.poles.reshape(-1, 3) for p in patches])).mean(axis=0)
    total = scale = 0.0
    for patch in patches:
        net = _closed_net(patch.poles - origin, patch.u_degree, patch.u_periodic, 0)
        net = _closed_net(net, patch.v_degree, patch.v_periodic, 1)
        net = np.ascontiguousarray(np.moveaxis(net, -1, 0))  # (3, rows, columns)
        a, b, c, d = net[:, :-1, :-1], net[:, 1:, :-1], net[:, :-1, 1:], net[:, 1:, 1:]
        # quad (i, j) as triangles (a, b, c) and (b, d, c): normals along S_u x S_v
        for terms in (_triple(a, b, c), _triple(b, d, c)):
            total += float(terms.sum())
            scale += float(np.abs(terms).sum())
    for cap, row_index, sign in ((geometry.start_cap, 0, 1.0), (geometry.end_cap, -1, -1.0)):
        if cap != "planar":
            continue
        segment = geometry.segments[0] if row_index == 0 else geometry.segments[-1]
        ends = [p for p in patches if p.u_range == segment]
        rows = [_closed_net(p.poles[row_index] - origin, p.v_degree, p.v_periodic, 0) for p in ends]
        ring = rows[0][:-1] if len(rows) == 1 else np.concatenate([r[:-1] for r in rows])  # pieces share their end points
        ring = np.ascontiguousarray(ring.T)
        terms = _triple(ring.mean(axis=1)[:, None], ring, np.concatenate([ring[:, 1:], ring[:, :1]], axis=1))
        total += sign * float(terms.sum())
        scale += float(np.abs(terms).sum())
    return total / 6.0, scale / 6.0


def section_centre(section):
    """The centre a 3D section's ruled caps start from, in its own coordinates: the mean of its
    curves' poles, a point of the exact section's own (the rays meet the same caps,
    :mod:`GenCone.core.raycast`)."""
    return np.concatenate([c.poles[:, :3] for c in section.curves]).mean(axis=0)


def end_section(spec, end):
    """The key section at the cone's start (``end`` False) or end: a morph's last one there."""
    return spec.sections[-1][1] if end and spec.sections else spec.section


def ruled_caps(patches, end, centre=None):
    """Caps for a non-planar end section (3D sections, third profile): one patch per section
    piece, ruled from ``centre`` (u = 0, a point: the exact section's :func:`section_centre`
    placed at that end; None: the end rows' mean of poles) to the piece's end row (u = 1), so the
    cap shares the lateral faces' boundary curves exactly."""
    rows = [p.poles[-1 if end else 0] for p in patches]
    centre = np.concatenate(rows).mean(axis=0) if centre is None else np.asarray(centre, float)
    out = []
    for patch, row in zip(patches, rows):
        poles = np.stack([np.broadcast_to(centre, row.shape), row])
        out.append(SurfacePatch(1, np.array([0.0, 0.0, 1.0, 1.0]), False, patch.v_degree, patch.v_knots,
                                patch.v_periodic, poles, (0.0, 1.0), patch.section_index))
    return out


def _planar(points, tol):
    centred = points - points.mean(axis=0)
    normal = np.linalg.svd(centred)[2][-1]
    return bool(np.abs(centred @ normal).max() <= tol)


#: The share of the tolerance given to a whole circle's section (:func:`circle_interpolation`
#: meets any share in closed form, at no cost but a few more poles around the section), where
#: other sections get half; the rest is for the sampling along the profile, whose rounds cost.
SECTION_SHARE = 0.25
#: The share of the angular tolerance given to the section's approximated edges (their tangents
#: turn the surface's normals as much); the pole tracks along the cone get the rest.
SECTION_ANGLE_SHARE = 0.25


#: The share of the angle budget up to which the sampling holds the slide of the nearest exact
#: point (kappa e, see _normal_angles); beyond, the bound reports it.
SLIDE_SHARE = 0.8


def _anisotropy(spec):
    """How much more the placement can turn a section's tangent than the tangent itself turned:
    the largest ratio of the section's two scales (profiles 1 and 2; 1 when alike)."""
    if spec.profile2 is None:
        return 1.0
    grid = np.linspace(0.0, 1.0, 257)
    y1 = np.abs(spec.profile.evaluate(grid)[1])
    y2 = np.abs(matched_profiles(spec)[0].scale(grid))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where((y1 > 0) & (y2 > 0), np.maximum(y1 / y2, y2 / y1), 1.0)
    return float(ratio.max())


def _simple_knots(curve):
    """True when every knot of the periodic ``curve`` in its period, the one where it closes
    included, is simple (the curve C^(p-1) everywhere). FreeCAD's periodic interpolation leaves a
    double knot where the curve closes (C1 there, its curvature jumps): such a curve is
    interpolated within the tolerance like a non-smooth one, because the junctions' G1 algebra
    (GenCone.core.g1.splines) raises every multiplicity by one, and a knot of multiplicity p is
    C0 in parameter, a face OCC's boolean check refuses (BOPAlgo GeomAbs_C0)."""
    lo, hi = curve.domain
    period = curve.knots[(curve.knots >= lo) & (curve.knots < hi)]
    return bool(np.all(np.diff(period) > 0)) and bool(np.sum(curve.knots == lo) == 1)


def prepare_section(section, tol, circle_share=1.0, angle_tol=None):
    """Polynomial B-splines of the section edges, each within ``tol`` of the exact edge (a whole
    circle within ``circle_share`` of it) and, with ``angle_tol``, its tangents within that
    angle of the exact edge's."""
    pieces = []
    single_closed = section.closed and len(section.curves) == 1
    for index, curve in enumerate(section.curves):
        if curve.is_straight():
            a, b = curve.ends()
            length = float(np.linalg.norm(b - a))
            pieces.append(SectionPiece(1, np.array([0.0, 0.0, length, length]), np.array([a, b]), False, 0.0))
            continue
        periodic = bool(curve.periodic and single_closed)
        if not curve.rational and curve.degree >= 2 and curve.is_smooth() and (not periodic or _simple_knots(curve)):
            # (a periodic one, a closed B-spline drawn as one, stays periodic: one face round it)
            pieces.append(SectionPiece(curve.degree, curve.knots.copy(), curve.poles.copy(), periodic, 0.0))
            continue
        # near-arc-length is enough here (the interpolation is checked against exact points);
        # 1e-9 needs no more samples than the trajectory's 1e-11 at tolerances down to 1e-6
        arc = CircularArc.of(curve)
        if single_closed and arc is not None and abs(arc.angle - 2 * np.pi) <= 1e-9:
            params, knots, poles, err = circle_interpolation(arc, tol * circle_share, DEGREE, angle_tol=angle_tol)
            turned = circle_tangent_error(arc, knots, poles, DEGREE) if angle_tol is not None else 0.0
            pieces.append(SectionPiece(DEGREE, knots, poles, True, err, turned))
            continue
        path = arc or Path([curve], accuracy=1e-9)
        knots_count = len(curve.distinct_knots()[0])
        found = []
        angle = None if angle_tol is None else (angle_tol, tangent_angles(path.point, 0.0, path.length, single_closed, DEGREE), found)
        params, knots, poles, err = adaptive_segments(
            path.point, [(0.0, path.length)], tol, DEGREE, single_closed, [2 * knots_count + 4],
            "section edge %d" % (index + 1), angle=angle)[0]
        pieces.append(SectionPiece(DEGREE, knots, poles, single_closed, err, found[0] if found else 0.0))
    return pieces


def round_section(spec):
    """The radius of the section when the cone is a round tube in a Frenet frame, else None.

    Round: one section, a single circle centred on the trajectory (the section's origin) in
    the section plane, scaled alike in x and y (no second or third profile, no orientation
    law). Turning such a section about the tangent moves no point of the cone off its surface,
    so the roll of its frame and the twist are free: its twist is not used, and where the Frenet
    frame breaks at knots or is not defined everywhere the tube is swept in the rotation-minimizing
    frame instead (:attr:`Prepared.frames`). The Frenet frame turns about the
    tangent at the torsion's rate, which jumps at every knot of a cubic (its pole tracks are only
    C0 there: an edge per knot) and grows without bound where the curvature falls (tracks that
    wiggle, so many more samples); the RMF does not turn at all, so the tracks are C1 across the
    knots (the cone's S_pp jumps where the curvature's derivative does) and the surface is sampled
    across them as one, cut into faces only where OCC's integration needs it.
    """
    if spec.orientation is not None or spec.frame_mode != "Frenet":
        return None
    return centred_circle(spec)


def centred_circle(spec):
    """The radius of the section when it is one whole circle centred on the trajectory (the
    section's origin) in the section plane, scaled alike in x and y (no second or third profile,
    no key sections), else None: a section that any turn about the tangent leaves on itself."""
    section = getattr(spec, "section", None)
    if spec.sections or spec.profile2 is not None or spec.profile3 is not None or section is None:
        return None
    if len(section.curves) != 1 or not section.closed:
        return None
    arc = CircularArc.of(section.curves[0])
    if arc is None or abs(arc.angle - 2 * np.pi) > 1e-9:
        return None
    if np.linalg.norm(arc.center) > 1e-9 * arc.radius or abs(abs(cross(arc.e1, arc.e2)[2]) - 1) > 1e-12:
        return None
    return arc.radius


@dataclass(eq=False)
class Prepared:
    """Derived data of one :class:`ConeSpec` that the validity check and the build both use,
    each made once, when first asked for: the frame field (the RMF for a round tube in a Frenet
    frame), the profile's turning points, the section's largest scale and a morph's plan. Nothing is computed when it is made, so a spec that the
    input rules refuse raises nothing here. Made by :func:`prepare`; it holds for the spec as
    it is when first asked (a changed spec needs a new one)."""

    spec: ConeSpec

    @cached_property
    def round_tube(self):
        """Whether the cone is a round tube in a Frenet frame (:func:`round_section`): swept in
        the rotation-minimizing frame, its twist not used."""
        return round_section(self.spec) is not None

    @cached_property
    def frames(self):
        """The frame field of the spec's trajectory and frame mode; for a round tube in a Frenet
        frame (:func:`round_section`) whose Frenet frame breaks at knots of the trajectory or is
        not defined all along it, the rotation-minimizing frame, with its closing twist spread
        on a ring (any roll draws the same tube: this one closes smoothly)."""
        spec = self.spec
        path = spec.trajectory
        if not self.round_tube:
            return make_frames(path, spec.frame_mode, spec.up_vector, spec.spread_closing_twist)
        # the Frenet frame breaks at the knots where the path is G2 but not G3 (a cubic's), or is
        # not defined everywhere: the RMF draws the same tube without either (a helix keeps its
        # Frenet frame, as cheap and as smooth); the knots are looked at first, as they cost less
        if len(np.setdiff1d(path.breaks_below(3), path.breaks)) == 0:
            frames = make_frames(path, "Frenet")
            if frames.pointwise:
                return frames
        return make_frames(path, "RotationMinimizing", None, True)

    @cached_property
    def scale(self):
        """The section's largest scale along the cone (:func:`largest_scale`)."""
        return largest_scale(self.spec)

    @cached_property
    def morph(self):
        """The :class:`~GenCone.core.morph.MorphPlan` of a spec with key sections (the build's:
        its section edges within half the Tolerance over the largest scale, their tangents within
        the section's share of AngularTolerance), which the check
        samples too; None without key sections, or when the profile is 0 everywhere (the build
        says so)."""
        spec = self.spec
        if not spec.sections:
            return None
        scale = self.scale
        if scale <= 0:
            return None
        return plan_morph([(0.0, spec.section)] + list(spec.sections), float(spec.tolerance) / (2 * scale), DEGREE,
                          float(spec.angular_tolerance) * SECTION_ANGLE_SHARE / _anisotropy(spec))

    @cached_property
    def profile_turns(self):
        """The profile parameters p where x(p) turns back (:func:`turning_points`)."""
        return [t for t, _ in turning_points(self.spec.profile)]


def prepare(spec):
    """The :class:`Prepared` data of ``spec``, to hand to :func:`build_cone` and to the
    validity check so that both use the same frames."""
    return Prepared(spec)


class ConeSampler:
    """Exact evaluation of the cone of the prepared section: placements and pole tracks.

    A round tube in a Frenet frame (:func:`round_section`) is swept in the rotation-minimizing
    frame and not twisted: neither changes its shape.
    ``prepared``: the spec's :class:`Prepared` (made here when not given).
    """

    def __init__(self, spec, pieces, morph=None, prepared=None):
        if prepared is None:
            prepared = prepare(spec)
        elif prepared.spec is not spec:
            raise ValueError("the prepared data given to ConeSampler belong to another ConeSpec")
        self.spec = spec
        self.morph = morph
        self.path = spec.trajectory
        self.frames = prepared.frames
        self.profile2, self.profile3 = matched_profiles(spec)
        self._miters = _miter_shears(self.path, self.frames) if spec.frame_mode != "Fixed" else None
        self.pieces = pieces = list(pieces) if pieces is not None else []  # none: placements only (rays)
        self.section_poles = np.concatenate([pc.poles for pc in pieces], axis=0) if pieces else np.zeros((0, 3))
        sizes = [len(pc.poles) for pc in pieces]
        starts = np.cumsum([0] + sizes).tolist()
        self.slices = [np.arange(a, b) for a, b in zip(starts[:-1], starts[1:])]
        self.end_rows = {}  # p (0 or 1) -> (origin, map) of the last placement there
        self.round = prepared.round_tube and morph is None

    def placement(self, p, x=None):
        """Origins T (m, 3) and linear maps A = F . Omega . Pi (m, 3, 3) at parameters p.

        ``x``: abscissas (m,) to place the sections at instead of the profile's x(p), the laws
        of p (scales, a twist along the profile) still read p: the validity check differentiates
        along the trajectory at a fixed p this way."""
        spec = self.spec
        p = np.atleast_1d(np.asarray(p, dtype=float))
        given = x is not None
        if given:
            y = spec.profile.evaluate(p)[1]
            x = np.asarray(x, dtype=float)
        else:
            x, y = spec.profile.evaluate(p)
        q = x if spec.twist_along == "Trajectory" else p
        s = clip(x, 0.0, 1.0) * self.path.length
        theta = np.zeros(len(p)) if self.round else spec.twist.evaluate(q)
        located = self.path.locate_evaluate(s, 2)
        origin = located[2][0]
        frames = self.frames.at(s, located)
        if self._miters is not None:
            frames = self._miter(s, located[0], frames)
        y2 = self.profile2.scale(p) if self.profile2 is not None else y
        y3 = self.profile3.scale(p) if self.profile3 is not None else 1.0
        c, si = np.cos(theta), np.sin(theta)
        # D = Omega . Pi (thesis III.2.1.3): scale by diag(P1, P2, P3), then turn in the plane
        local = np.zeros((len(p), 3, 3))
        local[:, 0, 0] = c * y
        local[:, 0, 1] = -si * y2
        local[:, 1, 0] = si * y
        local[:, 1, 1] = c * y2
        local[:, 2, 2] = y3
        if spec.orientation is not None:
            local = spec.orientation.matrices(q) @ local
        maps = frames @ local
        for end in [] if given else np.flatnonzero((p == 0.0) | (p == 1.0))[:2]:  # kept for build_cone
            self.end_rows[float(p[end])] = (origin[end], maps[end])
        return origin, maps

    def _miter(self, s, idx, frames):
        """Klok-Post corners (thesis II.1): on a curve that ends at a sharp corner the sections
        are sheared along the tangent so that the section at the corner lies in the bisector
        (miter) plane; the shear grows linearly by length from the other end of the curve. On a
        straight edge this is exactly the projection from one bisector plane to the next."""
        start, end = self._miters
        offsets = self.path.offsets
        i = idx
        u = clip((s - offsets[i]) / (offsets[i + 1] - offsets[i]), 0.0, 1.0)[:, None]
        c = (1.0 - u) * start[i] + u * end[i]
        if not np.any(c):
            return frames
        tangent = frames[:, :, 2]
        return frames - tangent[:, :, None] * np.einsum("mi,mij->mj", c, frames)[:, None, :]

    def tracks(self, p, placed=None):
        """Pole tracks G_j(p) for all section poles: (m, K, 3). ``placed``: the placement at
        ``p`` when it is already known."""
        origin, maps = self.placement(p) if placed is None else placed
        if self.morph is not None:
            return origin[:, None, :] + np.einsum("mij,mkj->mki", maps, self.morph.tracks_poles(p))
        # one (3m, 3) x (3, K) product: einsum does not use BLAS here (150 placements of
        # bench_tube's helix: 0.14 -> 0.01 ms)
        m, k = len(maps), len(self.section_poles)
        out = _product(maps.reshape(3 * m, 3), self.section_poles.T).reshape(m, 3, k).transpose(0, 2, 1)
        return out + origin[:, None, :]


def matched_profiles(spec):
    """The second and third profiles matched to the first (or None)."""
    return tuple(MatchedProfile(spec.profile, law, name) if law is not None else None
                 for law, name in ((spec.profile2, "profile 2"), (spec.profile3, "profile 3")))


def _miter_shears(path, frames):
    """Shear vectors c = m / (T.m) - T of every curve at its start and end (zero away from a
    corner), m being the bisector plane's normal and T the curve's tangent at that corner:
    the point v of a section plane moves to v - T (c.v), onto the bisector plane."""
    n = len(path.curves)
    start = np.zeros((n, 3))
    end = np.zeros((n, 3))
    for i, j, _ in frames.corners:
        fi, fj = path.fast[i], path.fast[j]
        t_in = unit_tangent(fi.end_derivatives()[1][:, None], True, fi.scales)[0]
        t_out = unit_tangent(fj.end_derivatives()[0][:, None], False, fj.scales)[0]
        m = t_in + t_out
        m /= np.linalg.norm(m)
        end[i] = m / (t_in @ m) - t_in
        start[j] = m / (t_out @ m) - t_out
    return start, end


def require_planar_sections(spec):
    """The rule that a section not in its own XY plane needs a third profile (thesis III.2.2.2),
    as :class:`NonPlanarSectionError` naming the section."""
    for k, (p, sec) in enumerate([(0.0, spec.section)] + list(spec.sections or [])):
        if not sec.planar and spec.profile3 is None:
            label = "the section" if k == 0 else "the section at p=%.4g" % p
            raise NonPlanarSectionError(
                "%s is not planar: it must lie in its own XY plane (a sketch's plane); redraw it in one "
                "plane, or give a third profile to sweep a 3D section (thesis III.2.2.2)" % label
            )


def validate(spec):
    """Check what can be checked without building; returns the tolerance as a float."""
    tol = spec.tolerance
    try:
        tol = float(tol)
    except (TypeError, ValueError):
        raise InputError("Tolerance must be a number of mm, got %r" % (spec.tolerance,))
    if not np.isfinite(tol) or tol <= 0:
        raise InputError("Tolerance must be a positive length in mm, got %r" % (spec.tolerance,))
    try:
        angular = float(spec.angular_tolerance)
    except (TypeError, ValueError):
        angular = float("nan")
    if not np.isfinite(angular) or angular <= 0:
        raise InputError("AngularTolerance must be a positive angle in radians, got %r" % (spec.angular_tolerance,))
    if spec.frame_mode not in FRAME_MODES:
        raise InputError("unknown FrameMode %r: use one of %s" % (spec.frame_mode, ", ".join(FRAME_MODES)))
    if spec.twist_along not in TWIST_ALONG:
        raise InputError("unknown TwistAlong %r: use one of %s" % (spec.twist_along, ", ".join(TWIST_ALONG)))
    keys = [(0.0, spec.section)] + list(spec.sections or [])
    require_planar_sections(spec)
    for k, (p, sec) in enumerate(keys):
        label = "the section" if k == 0 else "the section at p=%.4g" % p
        if k and not (keys[k - 1][0] < p <= 1.0):
            raise InputError(
                "the sections must be at increasing p in 0..1 after the first section (at p=0): %s follows p=%.4g"
                % (label, keys[k - 1][0])
            )
        if spec.solid and not sec.closed:
            raise OpenSectionError("%s is an open wire, so the cone cannot be a solid: close it or set Solid to False"
                                   % label)
    spec.profile.check("profile")
    for law, name in ((spec.profile2, "profile 2"), (spec.profile3, "profile 3")):
        if law is not None:
            law.check(name)
    matched_profiles(spec)
    if spec.orientation is not None:
        spec.orientation.check()
    return tol


def _break_parameters(spec, length, frame_breaks=()):
    """Interior p where the surface gets an edge between faces.

    These are the profile's own C0 points, the orientation keys (slerp is only C0 in angular
    velocity there), and every p where the section crosses a point where the trajectory or its
    frame is less than C2 (sign changes of P_x(p) - s_k / L on a fine grid, then false position):
    interpolation across a kink in the pole tracks would never converge.
    """
    return _break_kinds(spec, length, frame_breaks)[0]


def _break_kinds(spec, length, frame_breaks=(), soft=()):
    """(breaks, flags): :func:`_break_parameters`, and for each break whether it comes only
    from the arc lengths in ``soft`` (knots of the trajectory where the caller knows the
    tracks stay C1, so that :class:`JointSlopes` joins the faces there on a looser test)."""
    soft = np.asarray(soft, dtype=float) / length
    breaks = [float(b) for b in spec.profile.breaks]
    breaks += [float(p) for p, _ in (spec.sections or [])]  # the morph's keys
    for matched in matched_profiles(spec):
        if matched is not None:
            breaks += list(matched.breaks)
    joints = np.union1d(spec.trajectory.breaks, np.asarray(frame_breaks, dtype=float)) / length
    if spec.orientation is not None:
        if spec.twist_along == "Profile":
            breaks += list(spec.orientation.breaks)
        else:
            joints = np.union1d(joints, np.asarray(spec.orientation.breaks, dtype=float))
    soft_joint = np.isin(joints, soft) & ~np.isin(joints, spec.trajectory.breaks / length)
    if len(joints) and spec.profile.identity_x:  # x(p) = p: the profile crosses each joint at p = joint
        breaks += [float(b) for b in joints]
        soft_from = [float(b) for b in joints[soft_joint]]
    elif len(joints):
        p = np.linspace(0.0, 1.0, 2049)
        if spec.profile.breaks:
            p = np.union1d(p, np.asarray(spec.profile.breaks))
        x = spec.profile.evaluate(p)[0]
        f = x[:, None] - joints[None, :]  # (grid, joints)
        zero_i, zero_k = np.nonzero(f == 0)
        breaks += list(p[zero_i])
        cell, which = np.nonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0)
        soft_from = [float(b) for b in p[zero_i][soft_joint[zero_k]]]
        lo, hi = p[cell], p[cell + 1]
        flo, fhi = f[cell, which], f[cell + 1, which]
        target = joints[which]
        # all crossings at once: false position with the Illinois rule (a bracket end that
        # stays twice has its value halved), which converges superlinearly on the smooth P_x
        # (in one step where P_x is linear, as without a profile) instead of bisection's 50
        # steps; every third step bisects, so the bracket shrinks whatever P_x does
        side = np.zeros(len(lo))
        for step in range(100):
            if len(lo) == 0:
                break
            width = hi - lo
            with np.errstate(divide="ignore", invalid="ignore"):
                mid = np.where(fhi != flo, lo - flo * width / (fhi - flo), 0.5 * (lo + hi))
            if step % 3 == 2:
                mid = 0.5 * (lo + hi)
            mid = clip(mid, lo, hi)
            fm = spec.profile.evaluate(mid)[0] - target
            exact = fm == 0
            lo, hi = np.where(exact, mid, lo), np.where(exact, mid, hi)
            left = (np.sign(fm) == np.sign(flo)) & ~exact
            right = ~left & ~exact
            lo, flo = np.where(left, mid, lo), np.where(left, fm, flo)
            hi, fhi = np.where(right, mid, hi), np.where(right, fm, fhi)
            # Illinois: the end that did not move gets half its value
            fhi = np.where(left & (side == 1), 0.5 * fhi, fhi)
            flo = np.where(right & (side == -1), 0.5 * flo, flo)
            side = np.where(left, 1, np.where(right, -1, 0))
            if np.max(hi - lo) < 1e-15 or np.all(np.abs(fm) <= 1e-16):
                lo = hi = np.where(np.abs(fm) <= 1e-16, mid, 0.5 * (lo + hi))
                break
        breaks += list(0.5 * (lo + hi))
        soft_from += [float(b) for b in (0.5 * (lo + hi))[soft_joint[which]]]
    else:
        soft_from = []
    # every break once with its kind (the crossings of soft joints are soft, all else hard);
    # breaks closer than 1e-9 are one, soft only when every break merged into it is
    entries = [(b, False) for b in breaks]
    for b in soft_from:
        entries.remove((b, False))
        entries.append((b, True))
    merged, flags = [], []
    for b, is_soft in sorted(e for e in entries if 1e-9 < e[0] < 1 - 1e-9):
        if not merged or b - merged[-1] > 1e-9:
            merged.append(b)
            flags.append(True)
        flags[-1] = flags[-1] and is_soft
    return merged, flags


#: the AngularTolerance (rad) the first counts below hold without more samples: the normals'
#: error falls like h^DEGREE, so a tighter one starts with (ANGLE_FIRST / angle)^(1 / DEGREE)
#: times as many (bench_tube's tubes: 1.4-1.6 x at 1e-4, 2.1-2.5 x at 1e-5)
ANGLE_FIRST = 1e-3
#: the first counts are this much above what the error laws ask: a round more of the sampling
#: (another evaluation of the cone and of the normals' estimate, 3-5 ms on a tube) costs more
#: than the few samples (bench_tube's tubes, 1e-5..1e-3 mm and rad: one round from 1.15 up,
#: two below 1.1)
FIRST_MARGIN = 1.2


def _initial_counts(spec, sampler, segments):
    """A first sample count for each u segment (p0, p1), from what makes the tracks wiggle
    (all segments in one evaluation of the laws)."""
    p = np.linspace(0.0, 1.0, 65)[None, :]
    p = (np.array([a for a, _ in segments])[:, None] * (1.0 - p) + np.array([b for _, b in segments])[:, None] * p)
    x = spec.profile.evaluate(p.ravel())[0].reshape(p.shape)
    travel = np.sum(np.abs(np.diff(x, axis=1)), axis=1)
    spans = sum(max(1, len(c.distinct_knots()[0]) - 1) for c in sampler.path.curves)
    # radians the frame turns under the section: a curve of few long spans (FreeCAD's helix:
    # 2 turns in 2 spans of degree 12) wiggles more than its spans say, and a curve of many
    # short ones less (at most SPANS_CAP of them count)
    turned = sampler.path.turning(clip(x, 0.0, 1.0) * sampler.path.length)
    turning = np.sum(np.abs(np.diff(turned, axis=1)), axis=1)
    q = x if spec.twist_along == "Trajectory" else p
    turn = np.sum(np.abs(np.diff(spec.twist.evaluate(q.ravel()).reshape(p.shape), axis=1)), axis=1)
    if sampler.round:  # a round tube: its twist is not used
        turn = np.zeros(len(segments))
    # the interpolation error falls like h^(DEGREE + 1) and the normals' like h^DEGREE: below
    # 1e-3 mm or ANGLE_FIRST rad, start with as many more samples as those laws ask for, instead
    # of finding it out in one more round
    finer = max(1.0, (1e-3 / float(spec.tolerance)) ** (1.0 / (DEGREE + 1)),
                (ANGLE_FIRST / float(spec.angular_tolerance)) ** (1.0 / DEGREE)) * FIRST_MARGIN
    wiggle = np.ceil(np.maximum(2 * min(spans, SPANS_CAP) * travel, 2 * turning))
    counts = np.minimum(np.ceil((6 + wiggle + np.ceil(turn / (np.pi / 8))) * finer), 400)
    return [int(n) for n in counts]


# one-sided first derivative from f(x + k h), k = 0..5 (exact for quintics)
#: the share of the angle budget a join at a hard break may spend (see :class:`JointSlopes`)
JOIN_ANGLE_SHARE = 0.1
_ONE_SIDED = np.array([-137.0 / 60.0, 5.0, -5.0, 10.0 / 3.0, -5.0 / 4.0, 1.0 / 5.0])


class JointSlopes:
    """First derivatives of the pole tracks at the interior ``bounds`` where the faces on both
    sides can join C1, for :func:`adaptive_segments`: those faces then take the same one at
    their common end, and :func:`_join_c1` makes them one.

    Each derivative is measured from both sides, by one-sided differences over 1e-4 of the
    shorter face (far below any sample spacing) from the tracks at ``probes``, which the
    sampling's first evaluation of the cone takes along. Where the faces join, the two sides
    are given their mean; where they do not, each side is given its own: the faces' derivatives
    across their common edge are then the exact cone's (to the differences' 1e-10 or so), so
    where the exact cone is G1 (a C1 join of the trajectory, line and tangent arc: its
    derivatives differ along the tangent only) the faces' normals agree to that, not to how
    close two separate interpolants happen to end (2.5e-5 rad there before), and where it has
    a crease (a non-round section where the Frenet torsion jumps, a corner) the crease is the
    exact one. The cone's own ends are measured too: when the tracks at p = 1 are those at
    p = 0 (a ring, sampled in several faces), the last face ends and the first starts with
    their own derivatives, so the ring closes as smoothly as the exact cone does. A face joins
    its neighbour

    * at a soft break (flagged in ``soft``: a round tube's tracks are C1 there) when the two
      sides agree to ``rtol`` of the derivative (else it is not C1 after all);
    * at any other break, when the tracks turn there by so little that giving both sides the
      mean moves nothing: a jump d of the derivative, split between the sides, costs the
      clamped interpolants about 0.05 (d / 2) h near their end (h the first sample spacing),
      and d h must stay below ``tol`` / 2, which bounds that by tol / 80 (the sampling then
      checks the faces as always), and when the mean turns the normals by less than
      :data:`JOIN_ANGLE_SHARE` of ``angle`` (the angle budget): d / 2 over the slowest track's
      speed bounds that turn where the section crosses the trajectory square (the tracks'
      derivative is then along S_p). A crease the angle criterion must see is kept: forced to
      the mean, both faces' end slopes would be off the exact cone's by d / 2, which no sampling
      corrects (an eccentric circle in a Frenet frame on an interpolated path could not be
      built: 1e-3 rad at every knot against 1e-4). FreeCAD's helix is two curves whose
      curvature vectors differ by 1e-5 rad at their joint: its tube is then one face where the
      jump is below the tolerance, as if the helix were one curve.

    Calling it with the tracks at ``probes`` returns per segment None or the (start, end)
    derivatives, and sets ``links``: the indices of the interior bounds where two faces join."""

    def __init__(self, bounds, soft, tol=0.0, counts=None, rtol=1e-7, angle=np.inf):
        self.soft = list(soft)
        self.angle = angle
        self.at = list(range(1, len(bounds) - 1))
        self.segments = len(bounds) - 1
        self.rtol = rtol
        widths = np.diff(bounds)
        counts = np.asarray(counts if counts is not None else [np.inf] * self.segments, dtype=float)
        spacing = widths / np.maximum(counts - 1, 1)
        self.hard_limit = [tol / 2 / max(min(spacing[i - 1], spacing[i]), 1e-300) for i in self.at]
        self.steps = np.array([1e-4 * min(bounds[i] - bounds[i - 1], bounds[i + 1] - bounds[i]) for i in self.at])
        k = np.arange(len(_ONE_SIDED))
        at = np.array(bounds)[self.at][:, None]
        # the cone's two ends too (p = 1 from the left, p = 0 from the right): a ring closes there
        self.end_step = 1e-4 * min(widths[0], widths[-1])
        self.probes = np.concatenate([at - self.steps[:, None] * k, at + self.steps[:, None] * k]).ravel()
        self.probes = np.concatenate([self.probes, bounds[-1] - self.end_step * k, bounds[0] + self.end_step * k])
        self.links = []

    def __call__(self, tracks):
        n = len(self.at)
        m = len(_ONE_SIDED)
        g = tracks[:2 * n * m].reshape((2 * n, m) + tracks.shape[1:])
        end, start = tracks[2 * n * m:2 * n * m + m], tracks[2 * n * m + m:]
        left = -np.einsum("k,jk...->j...", _ONE_SIDED, g[:n]) / self.steps[:, None, None]
        right = np.einsum("k,jk...->j...", _ONE_SIDED, g[n:]) / self.steps[:, None, None]
        slopes = [[None, None] for _ in range(self.segments)]
        self.links = []
        for j, i in enumerate(self.at):
            jump = float(norm(left[j] - right[j]).max())
            if self.soft[i - 1]:
                joins = jump <= self.rtol * max(float(norm(right[j]).max()), 1e-300)
            else:
                speed = float(np.min(norm(right[j]), initial=np.inf))
                joins = jump <= self.hard_limit[j] and 0.5 * jump <= JOIN_ANGLE_SHARE * self.angle * speed
            if not joins:  # two faces: each takes the exact cone's derivative from its own side
                slopes[i - 1][1], slopes[i][0] = left[j], right[j]
                continue
            slopes[i - 1][1] = slopes[i][0] = 0.5 * (left[j] + right[j])
            self.links.append(i)
        size = max(float(norm(start[0]).max()), float(norm(end[0]).max()), 1e-300)
        if float(norm(start[0] - end[0]).max()) <= 1e-9 * size:  # the cone closes on itself: a ring
            slopes[-1][1] = -np.einsum("k,k...->...", _ONE_SIDED, end) / self.end_step
            slopes[0][0] = np.einsum("k,k...->...", _ONE_SIDED, start) / self.end_step
        return [None if s[0] is None and s[1] is None else tuple(s) for s in slopes]


#: A quintic spline through samples h apart, near a point where the function's second
#: derivative jumps by J (a kink: every knot of a cubic trajectory, for the tracks of a cone
#: whose frame does not break there), errs by about KINK_POSITION J h^2 in position and
#: KINK_SLOPE J h in first derivative (the largest over the kink's place between two samples;
#: measured, and pinned by tests/core/test_kinks.py).
KINK_POSITION, KINK_SLOPE = 0.028, 0.133
#: A kink is sampled across, not made a faces' edge, when the spacing it asks for (from the
#: laws above) is at least 1 / KINK_SPANS of the intervals beside it: a face costs at least 4
#: samples, so a kink that asks for no more than ~4 across its interval is cheaper sampled
#: across, and the faces can run over many knots (a path imported with a knot per mm).
KINK_SPANS = 4
#: The first sample count takes 2 samples per knot span of the trajectory for at most this many
#: spans: a curve of a few long spans can wiggle in each, but one of hundreds (interpolated
#: through dense points: an imported or measured path) wiggles as its turning says, which the
#: count takes too. At 2 a span for all of them, a path with a knot per mm got 400 samples
#: where 38 hold the tolerances (tests/core/test_kinks.py).
SPANS_CAP = 16
# one-sided second derivative from f(x + k h), k = 0..5 (exact for quintics)
_ONE_SIDED_2 = np.array([15.0 / 4.0, -77.0 / 6.0, 107.0 / 6.0, -13.0, 61.0 / 12.0, -5.0 / 6.0])


def _kink_candidates(spec, frames):
    """Arc lengths of the knots where the trajectory is G2 but not G3 and the frame does not
    break: the cone's pole tracks are C1 there, their second derivative jumps (a kink, see
    :func:`_kinks_kept`). The Frenet frame of a section that is not a round tube breaks there
    itself (an edge: :attr:`FrameField.breaks`), a Fixed frame's tracks are the trajectory's
    own, C2 (no kink)."""
    if spec.frame_mode == "Fixed":
        return np.zeros(0)
    path = spec.trajectory
    kinks = np.setdiff1d(path.breaks_below(3), path.breaks_below(2))
    return np.setdiff1d(kinks, frames.breaks)


def _kinks_kept(sampler, inner, soft, tol, angle):
    """The interior bounds and soft flags without the kinks that are sampled across.

    A soft bound is a kink (:func:`_kink_candidates`): a face's edge there lets each side be
    interpolated to h^6, the faces joined C1 (:class:`JointSlopes`, :func:`_join_c1`) but
    OCC's integration then needs a face cut there; sampled across, the kink asks for a
    spacing h with KINK_POSITION J h^2 <= ``tol`` and KINK_SLOPE J h <= ``angle`` / 2 |S_p|
    (a slope error dS_p turns the normal by |dS_p| / |S_p| where the section crosses the
    cone square; |S_p| the slowest track's speed). J and the speed are measured by one-sided
    differences at each kink, over 2 % of the shorter interval beside it, from both sides."""
    at = [i for i, flag in enumerate(soft) if flag]
    if not at:
        return inner, soft
    bounds = np.array([0.0] + list(inner) + [1.0])
    idx = np.array(at) + 1
    width = np.minimum(bounds[idx] - bounds[idx - 1], bounds[idx + 1] - bounds[idx])
    h = 0.02 * width
    k = np.arange(len(_ONE_SIDED_2))
    probes = np.concatenate([bounds[idx][:, None] - h[:, None] * k, bounds[idx][:, None] + h[:, None] * k])
    g = sampler.tracks(probes.ravel()).reshape(probes.shape + (-1, 3))
    n = len(idx)
    left2 = np.einsum("k,jk...->j...", _ONE_SIDED_2, g[:n]) / h[:, None, None] ** 2
    right2 = np.einsum("k,jk...->j...", _ONE_SIDED_2, g[n:]) / h[:, None, None] ** 2
    speed = norm(np.einsum("k,jk...->j...", _ONE_SIDED, g[n:]) / h[:, None, None]).min(axis=1)
    jump = norm(left2 - right2).max(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        spacing = np.minimum(np.sqrt(tol / (KINK_POSITION * jump)), 0.5 * angle * speed / (KINK_SLOPE * jump))
    across = set(np.array(at)[~(KINK_SPANS * spacing < width)].tolist())  # J = 0: nan or inf, across
    kept = [i for i in range(len(inner)) if i not in across]
    return [inner[i] for i in kept], [soft[i] for i in kept]


def _join_c1(segments, fits, links, degree=DEGREE):
    """Segments and fits with the faces that meet at the interior bounds ``links`` joined.

    Two clamped interpolants that end at the same point with the same first derivative D
    there are one curve with that knot of multiplicity ``degree``, C1: the poles on either
    side of the common end point J satisfy J - L = D h_L / degree and R - J = D h_R / degree
    (h the end spans), so J lies on LR at h_L : h_R, and dropping it with one copy of the knot
    (knot removal, exact) leaves a curve with the knot ``degree - 1`` times: the same curve,
    C1 in its coefficients too (OCC's continuity of the surface is C1, not C0)."""
    if not links:
        return segments, fits
    out_segments, out_fits = [segments[0]], [fits[0]]
    for i in range(1, len(segments)):
        if i not in links:
            out_segments.append(segments[i])
            out_fits.append(fits[i])
            continue
        (a, _), (ps_a, kn_a, po_a, err_a) = out_segments[-1], out_fits[-1]
        (_, b), (ps_b, kn_b, po_b, err_b) = segments[i], fits[i]
        joint = kn_a[-1]
        knots = np.concatenate([kn_a[:-(degree + 1)], [joint] * (degree - 1), kn_b[degree + 1:]])
        poles = np.concatenate([po_a[:-1], po_b[1:]], axis=0)
        out_segments[-1] = (a, b)
        out_fits[-1] = (np.concatenate([ps_a, ps_b[1:]]), knots, poles, max(err_a, err_b))
    return out_segments, out_fits


def _collapsed(tracks, tol):
    return bool(norm(tracks - tracks[:1]).max() <= tol)


def _smooth_closure(sampler, h=1e-5):
    """True when the pole tracks join with the same first derivative at p=0 and p=1."""
    g = sampler.tracks(np.array([0.0, h, 1.0 - h, 1.0]))
    d0 = (g[1] - g[0]) / h
    d1 = (g[3] - g[2]) / h
    scale = max(float(np.abs(d0).max()), 1e-12)
    return bool(np.abs(d0 - d1).max() <= 1e-3 * scale)


def _ends_of(spec, sampler, tol):
    """(start collapsed, end collapsed, ring) from the placements the sampler made last at
    p = 0 and p = 1 (``ConeSampler.end_rows``), raising the end rules' ValidityError."""
    (o0, m0), (o1, m1) = sampler.end_rows[0.0], sampler.end_rows[1.0]
    ends = [sampler.tracks(np.array([p]), (o[None], m[None]))[0] for p, o, m in ((0.0, o0, m0), (1.0, o1, m1))]
    start_collapsed = _collapsed(ends[0], tol)
    end_collapsed = _collapsed(ends[1], tol)
    coincide = bool(norm(ends[0] - ends[1]).max() <= tol)
    ring = coincide and not start_collapsed and spec.section.closed
    if not ring and not (start_collapsed or end_collapsed) and spec.section.closed and spec.solid:
        normals = cross(np.stack([m0[:, 0], m1[:, 0]]), np.stack([m0[:, 1], m1[:, 1]]))
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        if np.linalg.norm(o0 - o1) <= tol and abs(abs(normals[0] @ normals[1]) - 1) < 1e-9:
            raise ValidityError(sampler.frames.closing_error() or (
                "the cone ends where it starts but with a different section (the profile or twist differ "
                "at p=0 and p=1), so its two end faces overlap; make the profile end as it starts "
                "(same scale, a twist that is a multiple of 360 degrees) or stop the profile short of x=1"
            ))
    return start_collapsed, end_collapsed, ring


def piece_basis(piece, per_span, most, nd=0):
    """The basis functions of a :class:`SectionPiece` (and their derivatives up to ``nd``),
    (nd + 1, u, K_piece), at equal steps over its domain: ``per_span`` a knot span, at most
    ``most`` steps."""
    lo, hi = piece.knots[piece.degree], piece.knots[len(piece.knots) - piece.degree - 1]
    spans = max(1, len(np.unique(piece.knots[piece.degree:len(piece.knots) - piece.degree])) - 1)
    u = np.linspace(lo, hi, min(per_span * spans, most) + 1)
    return evaluate_poles(piece.knots, piece.degree, np.eye(len(piece.poles)), u, nd)


def _section_basis(pieces, slices, per_span=4, most=32):
    """The section's basis functions and their first and second derivatives at ``per_span``
    points a knot span of each piece (at most ``most``): three block-diagonal matrices (U, K)
    over all the pieces' poles, so that a row of poles (K, 3) maps to the section's points (or
    its derivatives) by one product."""
    blocks = [piece_basis(pc, per_span, most, 2) for pc in pieces]
    rows = sum(len(b[0]) for b in blocks)
    size = sum(len(sl) for sl in slices)
    out = np.zeros((3, rows, size))
    at = 0
    for block, sl in zip(blocks, slices):
        out[:, at:at + block.shape[1], sl] = block
        at += block.shape[1]
    return out[0], out[1], out[2]


def _spline_derivatives(fits, params, degree=DEGREE):
    """First and second derivatives of the interpolants ``fits`` ((knots, poles (n, K, 3)) of
    ``degree``) at their ``params``, all in one basis evaluation: (2, sum m, K, 3)."""
    knot_off = np.cumsum([0] + [len(kn) for kn, _ in fits])
    pole_off = np.cumsum([0] + [len(po) for _, po in fits])
    knots = np.concatenate([kn for kn, _ in fits])
    poles = np.concatenate([po for _, po in fits])
    spans = np.concatenate([find_span(kn, degree, len(po), u) + ko for (kn, po), u, ko in zip(fits, params, knot_off)])
    pole_at = np.concatenate([np.full(len(u), po - ko) for u, ko, po in zip(params, knot_off, pole_off)])
    ders = basis_derivatives(knots, degree, spans, np.concatenate(params), 2)[:, 1:]
    idx = (spans + pole_at)[:, None] - degree + np.arange(degree + 1)
    return np.einsum("mrj,mjkd->rmkd", ders, poles[idx])


def _largest_curvature(sp, sv, spp, spv, svv, size):
    """The larger principal curvature (absolute) of a surface from its derivatives (..., 3), by
    the first and second fundamental forms; 0 where |S_p x S_v| <= 1e-9 ``size`` (an apex,
    whose normal is its own business: the same threshold as the turns')."""
    n = cross(sp, sv)
    area = norm(n)
    ok = area > 1e-9 * size
    n = np.divide(n, area[..., None], out=np.zeros_like(n), where=ok[..., None])
    e, f, g = (np.sum(a * b, axis=-1) for a, b in ((sp, sp), (sp, sv), (sv, sv)))
    l, m, nn = (np.sum(a * n, axis=-1) for a in (spp, spv, svv))
    det = e * g - f * f
    safe = np.where(ok, det, 1.0)
    mean = (e * nn - 2 * f * m + g * l) / (2 * safe)
    gauss = (l * nn - m * m) / safe
    return np.where(ok, np.abs(mean) + np.sqrt(np.maximum(mean * mean - gauss, 0.0)), 0.0)


def _normal_angles(fn, basis, periodic, shift=None, slide_cap=None):
    """The estimate of :func:`adaptive_segments`' angle criterion for the pole tracks ``fn(p)``
    of a surface whose section basis is ``basis`` (:func:`_section_basis`): how far the normals
    of the interpolated surface can be off the exact cone's, per interval of p.

    The surface is S(p, v) = sum_j G_j(p) B_j(v), its normal along S_p x S_v; an error dS_p
    turns it by at most |dS_p| |S_v| / |S_p x S_v|, an error dS_v by |S_p| |dS_v| / |S_p x S_v|.
    At the sites the interpolated tracks meet the exact ones (dS_v = 0) and their derivatives
    err most: |dS_p| <= max_j |G~_j' - G_j'| (the B_j sum to 1), G_j' by differences of the
    exact tracks. At the midpoints the tracks err most: dS_v = sum_j (G~_j - G_j) B_j'. Per
    interval: the larger of its sites' turn plus its midpoint's, times the midpoint margin,
    taken at the section's sample points v. Off by e (the tracks' error at the midpoint, plus
    ``shift(p)``: the section's own, in mm where it is placed), the surface's point has its nearest exact point slid
    along the cone, whose normal turns kappa e more, kappa the cone's larger principal
    curvature at the interval's sites: that part is in the bound reported, and the sampling
    holds it up to ``slide_cap`` (returned as the pair (held, reported)): a larger slide comes
    from a rim or a near fold of the exact cone, whose curvature no sampling would follow.
    Where the section has collapsed to a point
    (S_v = 0: an apex) the normal is the apex's business, not counted. All the segments ready
    in a round are estimated at once (one evaluation of the cone, one of the interpolants)."""
    values_basis, derivs_basis, second_basis = basis

    def apply(matrix, rows):
        """``matrix`` (U, K) applied to every row of poles (m, K, 3): (m, U, 3), by matrix
        products (einsum does not use BLAS: 5 ms -> 0.1 ms on bench_tube's B-spline tube) in
        blocks that keep OpenBLAS on one thread (one product of that tube's 800 000
        multiply-adds took 17 ms while the other core was busy: :func:`bspline._product`)."""
        m, k, d = rows.shape
        flat = _product(matrix, rows.transpose(1, 0, 2).reshape(k, m * d))
        return flat.reshape(len(matrix), m, d).transpose(1, 0, 2)

    def surface(rows, row_derivs):
        """S_p and S_v (m, U, 3) from the tracks (m, K, 3) and their derivatives."""
        return apply(values_basis, row_derivs), apply(derivs_basis, rows)

    def turn(num, den, size):
        """Per row, the largest num / den over the section, where den is not ~0 (an apex)."""
        return np.divide(num, den, out=np.zeros_like(num), where=den > 1e-9 * size).max(axis=1)

    known = {}  # the exact derivatives at sites of earlier rounds (sites stay; only the fit changes)

    def estimate(ready):
        """One array of estimates per ready segment."""
        sites = [params[:-1] if periodic else params for params, *_ in ready]
        mids = [0.5 * (params[:-1] + params[1:]) for params, *_ in ready]
        keys = [(float(params[0]), float(params[-1]), float(x)) for (params, *_), xs in zip(ready, sites) for x in xs]
        todo = np.array([key not in known for key in keys], dtype=bool)
        if np.any(todo):
            x = np.array([key[2] for key in keys])[todo]
            lo = np.array([key[0] for key in keys])[todo]
            hi = np.array([key[1] for key in keys])[todo]
            for key, d in zip([k for k, t in zip(keys, todo) if t], central_difference(fn, x, lo, hi, periodic)):
                known[key] = d
        exact = np.stack([known[key] for key in keys])
        spline, spline2 = _spline_derivatives([(kn, po) for _, kn, po, *_ in ready],
                                              [np.concatenate([s, m]) for s, m in zip(sites, mids)])
        n_sites = [len(s) for s in sites]
        n_mids = [len(m) for m in mids]
        at_site = np.concatenate([np.ones(n, dtype=bool) if i % 2 == 0 else np.zeros(n, dtype=bool)
                                  for i, n in enumerate(x for pair in zip(n_sites, n_mids) for x in pair)])
        spline_sites, dm = spline[at_site], spline[~at_site]
        values = np.concatenate([v for _, _, _, v, _, _ in ready])
        mid_values = np.concatenate([v for _, _, _, _, v, _ in ready])
        mid_approx = np.concatenate([v for _, _, _, _, _, v in ready])
        dsp = norm(spline_sites - exact).max(axis=1)
        sp, sv = surface(values, exact)
        lengths_p, lengths_v = norm(sp), norm(sv)
        # the apex threshold's scale, per segment
        site_seg = np.repeat(np.arange(len(ready)), n_sites)
        mid_seg = np.repeat(np.arange(len(ready)), n_mids)
        size = np.zeros(len(ready))
        np.maximum.at(size, site_seg, lengths_p.max(axis=1))
        size_v = np.zeros(len(ready))
        np.maximum.at(size_v, site_seg, lengths_v.max(axis=1))
        size = size * size_v + 1e-300
        at_sites = turn(dsp[:, None] * lengths_v, norm(cross(sp, sv)), size[site_seg][:, None])
        sp_m, sv_m = surface(mid_values, dm)
        dsv = apply(derivs_basis, mid_approx - mid_values)
        at_mids = turn(norm(sp_m) * norm(dsv), norm(cross(sp_m, sv_m)), size[mid_seg][:, None])
        # the surface off by e slides the nearest exact point along the cone, where the normal
        # turns kappa e more (kappa the larger principal curvature at the interval's sites, S_pp
        # from the interpolant; e at the midpoint's section points through the section basis,
        # plus the section's own error where it is placed). Held up to slide_cap only: near a
        # rim or a fold kappa is so large that no sampling would reach it (a tube of 0.99 R on a
        # bend, a profile turning back in a 1 um rim), and the points are within Tolerance there
        kappa = _largest_curvature(sp, sv, apply(values_basis, spline2[at_site]), apply(derivs_basis, exact),
                                   apply(second_basis, values), size[site_seg][:, None])
        off = norm(apply(values_basis, mid_approx - mid_values))
        if shift is not None:  # the section's error where it is placed: the larger of an interval's ends
            at = shift(np.concatenate([params for params, *_ in ready]))
            ends = np.concatenate([np.maximum(a[:-1], a[1:]) for a in np.split(at, np.cumsum([len(p) for p, *_ in ready])[:-1])])
            off = off + ends[:, None]
        out, s0, m0 = [], 0, 0
        for ns, nm in zip(n_sites, n_mids):
            a, mm, k = at_sites[s0:s0 + ns], at_mids[m0:m0 + nm], kappa[s0:s0 + ns]
            if periodic:
                a, k = np.append(a, a[0]), np.vstack([k, k[:1]])
            slide = (np.maximum(k[:-1], k[1:]) * off[m0:m0 + nm]).max(axis=1)
            same = MIDPOINT_MARGIN * (np.maximum(a[:-1], a[1:]) + mm)
            slide = MIDPOINT_MARGIN * slide
            # held: the same-parameter part, plus the slide up to ``slide_cap`` (where the slide
            # is larger, a rim or a fold, the sampling holds the rest within the remainder);
            # an angle between two normals is at most pi (a fold, where S_p and S_v turn parallel
            # and the curvature has no bound, is only that far off)
            held = same + (slide if slide_cap is None else np.minimum(slide, slide_cap))
            out.append((np.minimum(held, np.pi), np.minimum(same + slide, np.pi)))
            s0 += ns
            m0 += nm
        return out
    return estimate


def largest_scale(spec):
    """The largest scale of the section along the cone (all profiles, 2001 samples)."""
    grid = np.linspace(0.0, 1.0, 2001)
    scales = [spec.profile.evaluate(grid)[1]]
    for law in (spec.profile2, spec.profile3):
        if law is not None:
            scales.append(law.evaluate(grid)[1])
    return float(max(np.abs(v).max() for v in scales))


def _local_scale(spec, sampler, p):
    """The section's largest scale at profile parameters p (all its profiles)."""
    scale = np.abs(spec.profile.evaluate(p)[1])
    for law in (sampler.profile2, sampler.profile3):
        if law is not None:
            scale = np.maximum(scale, np.abs(law.scale(p)))
    return scale


def build_cone(spec, prepared=None, pieces=None):
    """Sample the cone described by ``spec`` and return its B-spline faces (:class:`ConeGeometry`).
    ``prepared``: the spec's :class:`Prepared`, shared with the validity check (made here when
    not given). ``pieces``: the section's :class:`SectionPiece` list to use instead of its own
    approximation (a junction gives both cones pieces of one structure, so their end rows match
    pole for pole; their ``error`` counts in the bound as the section's own would)."""
    tol = validate(spec)
    angular = float(spec.angular_tolerance)
    if prepared is None:
        prepared = prepare(spec)
    scale = prepared.scale
    if scale <= 0:
        raise ProfileError("the profile is 0 everywhere, so the section vanishes: give it a positive scale somewhere")
    # half the tolerance for the section edges that must be approximated (exact ones take none)
    morph = None
    anisotropy = _anisotropy(spec)
    if pieces is not None:
        if spec.sections:
            raise InputError("a cone given its section pieces cannot morph its section")
        pieces = list(pieces)
    elif spec.sections:
        morph = prepared.morph
        pieces = [SectionPiece(d, k, pl[0], per, morph.error, morph.angle) for d, k, pl, per in
                  zip(morph.degrees, morph.knots, morph.poles, morph.periodic)]
    else:
        pieces = prepare_section(spec.section, tol / (2 * scale), SECTION_SHARE, angular * SECTION_ANGLE_SHARE
                                 / anisotropy)
    unit_error = max(pc.error for pc in pieces)  # in the section's own units
    section_error = unit_error * scale
    section_angle = max(pc.angle for pc in pieces) * anisotropy
    tol_u = tol - section_error
    sampler = ConeSampler(spec, pieces, morph, prepared)
    length = spec.trajectory.length

    if sampler.profile2 is not None and spec.solid and spec.section.closed:
        y1 = spec.profile.evaluate(np.array([0.0, 1.0]))[1]
        y2 = sampler.profile2.scale(np.array([0.0, 1.0]))
        for k, where in enumerate(("start", "end")):
            if (y1[k] <= 0) != (y2[k] <= 0):
                raise ValidityError(
                    "at its %s one profile reaches 0 and the other does not (profile %.4g, profile 2 %.4g): the "
                    "section would flatten to a line there; make both reach 0 or neither" % (where, y1[k], y2[k])
                )
    budget = max(angular - section_angle, 0.5 * angular)
    kinks = _kink_candidates(spec, sampler.frames)
    inner, soft = _break_kinds(spec, length, np.union1d(sampler.frames.breaks, kinks), kinks)
    inner, soft = _kinks_kept(sampler, inner, soft, tol_u, budget)
    bounds = [0.0] + inner + [1.0]
    segments = list(zip(bounds[:-1], bounds[1:]))
    if spec.trajectory.closed:  # a ring is interpolated periodically: its ends are needed first
        sampler.tracks(np.array([0.0, 1.0]))
        ring = _ends_of(spec, sampler, tol)[2]
        periodic = ring and len(segments) == 1 and _smooth_closure(sampler)
    else:  # only closed trajectories make periodic cones: the ends come with the first samples
        periodic = False
    counts = _initial_counts(spec, sampler, segments)
    joints = JointSlopes(bounds, soft, tol_u, counts, angle=budget) if len(segments) > 1 else None
    turned = []
    # the slide is held up to half the budget: within AngularTolerance where it can be (the
    # examples' slides are 5-30 % of it), the same-parameter part within the other half where not
    angle = (budget, _normal_angles(sampler.tracks, _section_basis(pieces, sampler.slices), periodic,
                                    lambda p: unit_error * _local_scale(spec, sampler, p), SLIDE_SHARE * budget),
             turned)
    fits = adaptive_segments(sampler.tracks, segments, tol_u, DEGREE, periodic, counts, slopes=joints,
                             probes=joints.probes if joints else None, angle=angle)
    start_collapsed, end_collapsed, ring = _ends_of(spec, sampler, tol)
    segments, fits = _join_c1(segments, fits, joints.links if joints else [])
    patches = []
    samples = set()
    error = 0.0
    for (p0, p1), (ps, knots, poles, err) in zip(segments, fits):
        samples.update(ps.tolist())
        error = max(error, err)
        for k, (piece, idx) in enumerate(zip(pieces, sampler.slices)):
            patches.append(
                SurfacePatch(DEGREE, knots, periodic, piece.degree, piece.knots, piece.periodic, poles[:, idx, :], (p0, p1), k)
            )
    caps = ["none", "none"]
    cap_patches = []
    if spec.solid and not ring:
        caps = ["point" if start_collapsed else "planar", "point" if end_collapsed else "planar"]
        for k, (segment, end) in enumerate(((segments[0], False), (segments[-1], True))):
            ends = [p for p in patches if p.u_range == segment]
            if caps[k] == "planar" and not _planar(np.concatenate([p.poles[-1 if end else 0] for p in ends]), 1e-9 * max(1.0, length)):
                caps[k] = "ruled"
                origin, maps = sampler.placement(np.array([1.0 if end else 0.0]))
                cap_patches += ruled_caps(ends, end, origin[0] + maps[0] @ section_centre(end_section(spec, end)))
    section_samples = sum(len(pc.poles) for pc in pieces)
    return ConeGeometry(patches, segments, caps[0], caps[1], ring, len(samples), section_samples,
                        error + section_error, cap_patches, max(turned, default=0.0) + section_angle)


def join_cones(first, second, tolerance=None):
    """Join the end of cone ``first`` to the start of cone ``second`` (thesis III.2.3.1).

    Both cones are sampled as point matrices (their pole tracks at samples dense enough for a
    cubic), the matrices are concatenated and interpolated by one cubic B-spline surface per
    section piece: C2 everywhere, across the bridge between the two cones too. The two sections
    are made compatible first (same pieces, same knots: the point insertion of thesis
    III.2.3.1 and III.2.3.2). Each cone must be smooth (no crease), since the surface is C2.
    Returns a :class:`ConeGeometry` with a single segment.
    """
    tol = min(validate(first), validate(second)) if tolerance is None else float(tolerance)
    for spec, name in ((first, "first"), (second, "second")):
        if spec.sections:
            raise InputError("the %s cone of a junction morphs its section: join cones with one section each" % name)
        if spec.solid != first.solid or spec.section.closed != first.section.closed:
            raise InputError("a junction joins two solids or two shells with sections both closed or both open")
    scale = 1.0
    for spec in (first, second):
        grid = np.linspace(0.0, 1.0, 2001)
        scale = max(scale, float(np.abs(spec.profile.evaluate(grid)[1]).max()))
    plan = plan_morph([(0.0, first.section), (1.0, second.section)], tol / (2 * scale), DEGREE)
    rows, params = [], []
    for key, spec, name in ((0, first, "first"), (1, second, "second")):
        pieces = [SectionPiece(d, k, pl[key], per, plan.error) for d, k, pl, per in
                  zip(plan.degrees, plan.knots, plan.poles, plan.periodic)]
        sampler = ConeSampler(spec, pieces)
        creases = _break_parameters(spec, spec.trajectory.length, sampler.frames.breaks)
        if creases:
            raise InputError(
                "the %s cone has an edge at p=%.4g (a vertex of its trajectory or profile): a junction makes one "
                "C2 surface, so both cones must be smooth" % (name, creases[0]))
        ps, _, _, _ = adaptive_segments(sampler.tracks, [(0.0, 1.0)], tol / 4, 3, False, [16],
                                        "the %s cone of the junction" % name)[0]
        rows.append(sampler.tracks(ps))
    matrix = np.concatenate(rows, axis=0)  # thesis III.2.3.1: P = [M; K]
    centres = matrix.mean(axis=1)
    steps = np.linalg.norm(np.diff(centres, axis=0), axis=1)
    if np.any(steps <= 1e-12):
        raise InputError("the second cone starts exactly where the first ends: there is nothing to bridge, "
                         "join them as one cone instead")
    u = np.concatenate([[0.0], np.cumsum(steps)])
    u /= u[-1]
    knots, poles = spline_interpolation(u, matrix, 3)
    slices = np.split(np.arange(matrix.shape[1]), np.cumsum([len(pl[0]) for pl in plan.poles])[:-1])
    patches = [SurfacePatch(3, knots, False, d, k, per, poles[:, idx, :], (0.0, 1.0), j)
               for j, (d, k, per, idx) in enumerate(zip(plan.degrees, plan.knots, plan.periodic, slices))]
    start = rows[0][0]
    end = rows[1][-1]
    caps = ["none", "none"]
    if first.solid and first.section.closed:
        caps = ["point" if _collapsed(start, tol) else "planar", "point" if _collapsed(end, tol) else "planar"]
    return ConeGeometry(patches, [(0.0, 1.0)], caps[0], caps[1], False, len(u), matrix.shape[1], tol)


def section_outline(spec, p, samples=64):
    """The exact section of ``spec``'s cone at profile parameter ``p``, as polylines in model
    coordinates: one (samples + 1, 3) array per section curve. Where a finding is, for the 3D
    view's marker; a morphing cone shows its first section's shape there."""
    p = float(np.clip(p, 0.0, 1.0))
    prepared = prepare(spec)
    pieces = prepare_section(spec.section, max(float(spec.tolerance), 1e-3))
    origin, maps = ConeSampler(spec, pieces, prepared=prepared).placement(np.array([p]))
    lines = []
    for curve in spec.section.curves:
        a, b = curve.domain
        local = curve(np.linspace(a, b, samples + 1))
        lines.append(origin[0] + local @ maps[0].T)
    return lines
