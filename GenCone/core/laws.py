"""Sweep laws: the profile P(p) and the orientation (twist) O (thesis III.1.2, III.1.3).

The profile is a planar curve P(p) = (P_x(p), P_y(p)), p in [0, 1]: P_x is the normalised
arc length along the trajectory where the section sits, P_y >= 0 its scale factor. It may go
back and forth in x (non-monotone profiles). The twist is an angle in the section plane,
a function of p or of P_x(p) (thesis III.1.3.2.1 and III.1.3.2.2).
"""

import numpy as np

from .bspline import Nurbs, PolyCurve, cubic_interpolation, evaluate_poles, interpolate_uniform
from .errors import ProfileError
from .path import Path

TWIST_ALONG = ("Trajectory", "Profile")

_RANGE_TOL = 1e-9
_CHECK_SAMPLES = 2001


class ProfileLaw:
    """Base class: ``evaluate(p)`` returns (x, y) arrays; ``breaks`` are interior p where the
    profile is only C0 (the surface gets a crease there)."""

    breaks = ()
    #: True when x(p) = p exactly (the section moves along the trajectory at a steady pace)
    identity_x = False
    #: True when the profile is (p, constant): one scale all along, no curve of its own to check
    is_constant = False
    #: None: x is the fraction of the trajectory length (ProfileUnits Fraction); else the
    #: trajectory length L in mm, the user's x being mm of arc length (ProfileUnits Length) and
    #: evaluate() still giving the fraction x / L
    length = None

    def evaluate(self, p):
        raise NotImplementedError

    def check(self, name="profile"):
        """Raise :class:`ProfileError` when the profile leaves 0 <= x <= 1 or y >= 0."""
        p = np.linspace(0.0, 1.0, _CHECK_SAMPLES)
        if self.breaks:
            p = np.union1d(p, np.asarray(self.breaks))
        x, y = self.evaluate(p)
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            raise ProfileError("the %s is not a finite curve (NaN or infinite values)" % name)
        bad = np.nonzero((x < -_RANGE_TOL) | (x > 1 + _RANGE_TOL))[0]
        if len(bad):
            i = bad[np.argmax(np.abs(x[bad] - 0.5))]
            excess = x[i] - 1.0 if x[i] > 1 else -x[i]
            if self.length is not None:
                raise ProfileError(
                    "the %s must keep 0 <= x <= %.6g mm (ProfileUnits Length: x is the arc length along the "
                    "trajectory, %.6g mm long), but x=%.6g mm at p=%.4g%s; move the profile at least %.3g mm "
                    "inside 0..%.6g there, or set ProfileUnits to Fraction"
                    % (name, self.length, self.length, x[i] * self.length, p[i], self._near(p[i]),
                       excess * self.length, self.length))
            raise ProfileError(
                "the %s must keep 0 <= x <= 1 (x is the fraction of the trajectory length), "
                "but x=%.6g at p=%.4g%s; move the profile at least %.3g inside 0..1 there%s"
                % (name, x[i], p[i], self._near(p[i]), excess, _units_hint(x[i]))
            )
        bad = np.nonzero(y < -_RANGE_TOL)[0]
        if len(bad):
            i = bad[np.argmin(y[bad])]
            raise ProfileError(
                "the %s must keep y >= 0 (y is the scale of the section), but y=%.6g at p=%.4g (x=%.4g)%s; "
                "raise the profile there by at least %.3g" % (name, y[i], p[i], x[i], self._near(p[i]), -y[i])
            )

    def _near(self, p):
        """Where parameter p is, in the user's terms (overridden by point-based laws)."""
        return ""


class ConstantProfile(ProfileLaw):
    """P(p) = (p, value): the section keeps one scale along the whole trajectory."""

    identity_x = True
    is_constant = True

    def __init__(self, value=1.0):
        value = float(value)
        if not np.isfinite(value) or value < 0:
            raise ProfileError("the profile scale must be a finite number >= 0, got %r" % (value,))
        self.value = value

    def evaluate(self, p):
        p = np.atleast_1d(np.asarray(p, dtype=float))
        return p.copy(), np.full_like(p, self.value)


def _units_hint(x):
    """A hint for an x far beyond 1: the profile was drawn at the part's size."""
    return (" (x beyond 2 looks like millimetres along the trajectory: set ProfileUnits to Length)"
            if abs(x) > 2.0 else "")


def _length(length):
    """The trajectory length of a ProfileUnits Length profile (None: Fraction)."""
    if length is None:
        return None
    length = float(length)
    if not np.isfinite(length) or length <= 0:
        raise ProfileError("a profile in ProfileUnits Length needs a trajectory of positive length, got %r" % (length,))
    return length


def _point_array(points, name, columns=2):
    try:
        pts = np.array([[float(c) for c in pt][:columns] for pt in points], dtype=float)
    except (TypeError, ValueError):
        raise ProfileError("the %s points must be pairs of numbers (x, y), got %r" % (name, points))
    if pts.ndim != 2 or pts.shape[1] != columns:
        raise ProfileError("the %s points must be pairs of numbers (x, y), got %r" % (name, points))
    if not np.all(np.isfinite(pts)):
        i = int(np.nonzero(~np.all(np.isfinite(pts), axis=1))[0][0])
        raise ProfileError("the %s point %d is not a finite number: %r" % (name, i + 1, tuple(pts[i])))
    return pts


class PointsProfile(ProfileLaw):
    """A profile through points (x, y), interpolated by a uniform cubic B-spline with natural
    ends (thesis Annexe 2); p runs uniformly from the first point (p=0) to the last (p=1).
    ``length``: the points' x are mm along a trajectory that long (ProfileUnits Length)."""

    def __init__(self, points, length=None):
        self.length = _length(length)
        pts = _point_array(points, "profile")
        if len(pts) < 2:
            raise ProfileError("a profile needs at least 2 points, got %d" % len(pts))
        same = np.nonzero(np.all(np.abs(np.diff(pts, axis=0)) <= 1e-12, axis=1))[0]
        if len(same):
            raise ProfileError(
                "profile points %d and %d are the same point %r: remove one" % (same[0] + 1, same[0] + 2, tuple(pts[same[0]]))
            )
        if self.length is not None:
            pts = pts.copy()
            for i, x in enumerate(pts[:, 0]):
                if x < -_RANGE_TOL * self.length or x > self.length * (1 + _RANGE_TOL):
                    raise ProfileError(
                        "profile point %d has x=%.6g mm: x must be within 0..%.6g mm (ProfileUnits Length: the arc "
                        "length along the trajectory)" % (i + 1, x, self.length))
            pts[:, 0] /= self.length
        for i, (x, y) in enumerate(pts):
            if x < -_RANGE_TOL or x > 1 + _RANGE_TOL:
                raise ProfileError(
                    "profile point %d has x=%.6g: x must be within 0..1 (fraction of the trajectory length)%s"
                    % (i + 1, x, _units_hint(x))
                )
            if y < -_RANGE_TOL:
                raise ProfileError("profile point %d has y=%.6g: y (the scale) must be >= 0" % (i + 1, y))
        self.points = pts
        self.curve = interpolate_uniform(pts) if len(pts) > 2 else Nurbs(1, [0, 0, 1, 1], pts)
        self._span = self.curve.domain[1]
        # evaluated by the check and the build hundreds of times: as span polynomials, a few
        # array operations a call, not Cox-de Boor's triangle of them
        self._fast = PolyCurve(self.curve)

    def evaluate(self, p):
        p = np.atleast_1d(np.asarray(p, dtype=float))
        u = np.clip(p, 0.0, 1.0) * self._span
        xy = self._fast(u)
        # the ends exactly (the polynomials' Taylor sums leave 1e-17 there: a scale of -2e-17 at
        # an apex): a clamped curve's end poles
        xy[u <= 0.0] = self.curve.poles[0]
        xy[u >= self._span] = self.curve.poles[-1]
        return xy[:, 0], xy[:, 1]

    def _near(self, p):
        u = p * self._span
        i = int(np.floor(u))
        if abs(u - round(u)) < 1e-9:
            return ", at point %d" % (round(u) + 1)
        return ", where the curve through the points overshoots between points %d and %d" % (i + 1, i + 2)


class CurveProfile(ProfileLaw):
    """A profile drawn as curves in the XY plane (a sketch); p is its normalised arc length.

    The curves are oriented so that the profile starts at its end of smaller x. Vertices
    between curves are C0 breaks of the law. ``length``: the curves' x are mm along a trajectory
    that long (ProfileUnits Length); evaluate() gives the fraction x / length.
    """

    def __init__(self, curves, length=None):
        self.length = _length(length)
        curves = [c if c.dim == 2 else Nurbs(c.degree, c.knots, c.poles[:, :2], c.weights, c.periodic) for c in curves]
        path = Path(curves)
        start = path.point(0.0)[0]
        end = path.point(path.length)[0]
        if end[0] < start[0] - 1e-12:
            path = Path([c.reversed() for c in reversed(path.curves)])
        self.path = path
        self.breaks = tuple(path.joints / path.length)

    def evaluate(self, p):
        p = np.clip(np.atleast_1d(np.asarray(p, dtype=float)), 0.0, 1.0)
        xy = self.path.point(p * self.path.length)
        return (xy[:, 0] if self.length is None else xy[:, 0] / self.length), xy[:, 1]


def _forward_inverse(law, x, samples=2049, iterations=60):
    """p with law's x(p) = x, for a profile whose x increases with p (sampled bracket, then
    bisection to rounding)."""
    p = np.linspace(0.0, 1.0, samples)
    xs = law.evaluate(p)[0]
    k = int(np.clip(np.searchsorted(xs, x), 1, samples - 1))
    lo, hi = p[k - 1], p[k]
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        if law.evaluate(np.array([mid]))[0][0] < x:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _bracketed_root(law, lo, hi, x, iterations=200, samples=65):
    """p in [lo, hi] with law's x(p) = x (x clipped to the range of x over [lo, hi]), for law's
    x monotone on [lo, hi]: the bracket from a table of ``samples`` values, then the Illinois
    variant of regula falsi (the root stays bracketed, superlinear on a smooth piece), a
    bisection every fourth step so that the bracket at least halves every four evaluations
    whatever the curve, until x(p) matches to rounding or the bracket is a few ulps wide."""
    x = np.asarray(x, dtype=float)
    n = len(x)
    # the first bracket from a table of x over [lo, hi]: a narrow bracket is what makes the
    # steps fast by a turning point, where x is flat
    table = np.linspace(lo, hi, samples)
    xs = law.evaluate(table)[0]
    order = 1.0 if xs[-1] >= xs[0] else -1.0
    k = np.clip(np.searchsorted(order * xs, order * x), 1, samples - 1)
    lo, hi = table[k - 1], table[k]
    f_lo, f_hi = xs[k - 1] - x, xs[k] - x
    flip = f_hi < f_lo  # (x falling along [lo, hi]: solve for -x)
    f_lo, f_hi = np.where(flip, -f_lo, f_lo), np.where(flip, -f_hi, f_hi)
    out = np.where(f_lo >= 0.0, lo, np.where(f_hi <= 0.0, hi, np.nan))  # (a target outside: the end)
    todo = np.flatnonzero(np.isnan(out))
    scale = np.maximum(np.abs(x), 1.0)
    side = np.zeros(n, dtype=int)  # (the end kept last step: -1 lo, 1 hi, for Illinois' halving)
    for k in range(iterations):
        if not len(todo):
            break
        a, b, fa, fb = lo[todo], hi[todo], f_lo[todo], f_hi[todo]
        if k % 4 == 3:
            c = 0.5 * (a + b)
        else:
            with np.errstate(divide="ignore", invalid="ignore"):
                c = b - fb * (b - a) / (fb - fa)
            c = np.where((c > a) & (c < b), c, 0.5 * (a + b))
        fc = law.evaluate(c)[0] - x[todo]
        fc = np.where(flip[todo], -fc, fc)
        done = (np.abs(fc) <= 4.0 * np.finfo(float).eps * scale[todo]) | (b - a <= 4.0 * np.finfo(float).eps * np.maximum(np.abs(c), 1.0))
        out[todo[done]] = c[done]
        up = fc < 0.0  # (the root above c: c becomes lo)
        s = side[todo]
        # Illinois: the end kept twice running has its value halved, so the next step moves it
        lo[todo] = np.where(up, c, a)
        f_lo[todo] = np.where(up, fc, np.where(s == -1, 0.5 * fa, fa))
        hi[todo] = np.where(up, b, c)
        f_hi[todo] = np.where(up, np.where(s == 1, 0.5 * fb, fb), fc)
        side[todo] = np.where(up, 1, -1)
        todo = todo[~done]
    out[todo] = 0.5 * (lo[todo] + hi[todo])
    return out


class PartProfile(ProfileLaw):
    """The part of a profile over a stretch x in [a, b] of its trajectory, as the profile of the
    cone along that stretch alone: P'(p') = ((x(p) - a) / (b - a), y(p)), p = pa + p' (pb - pa),
    x(pa) = a, x(pb) = b. ``reverse`` first turns the profile round (x -> 1 - x, p -> 1 - p), for
    a trajectory run backwards. The profile must go forward: x rises from 0 at p = 0 to 1 at
    p = 1 (a branch of a branched cone is cut into such stretches at its limit sections)."""

    def __init__(self, law, a, b, reverse=False, name="profile"):
        self.law, self.reverse = law, bool(reverse)
        p = np.linspace(0.0, 1.0, _CHECK_SAMPLES)
        x = self._whole(p)[0]
        if abs(x[0]) > 1e-9 or abs(x[-1] - 1.0) > 1e-9 or np.any(np.diff(x) < -1e-12):
            raise ProfileError("the %s must go forward along its branch, x rising from 0 to 1 (from x=%.4g to x=%.4g%s)"
                               % (name, x[0], x[-1], ", turning back" if np.any(np.diff(x) < -1e-12) else ""))
        self.a, self.b = float(a), float(b)
        if law.identity_x:
            self.pa, self.pb = self.a, self.b
            self.identity_x = True
        else:
            self.pa, self.pb = (_forward_inverse(_Whole(self), v) for v in (self.a, self.b))
        self.is_constant = law.is_constant
        breaks = [1.0 - t for t in law.breaks] if self.reverse else list(law.breaks)
        self.breaks = tuple(sorted((t - self.pa) / (self.pb - self.pa) for t in breaks if self.pa < t < self.pb))

    def _whole(self, p):
        p = np.atleast_1d(np.asarray(p, dtype=float))
        if not self.reverse:
            return self.law.evaluate(p)
        x, y = self.law.evaluate(1.0 - p)
        return 1.0 - x, y

    def evaluate(self, p):
        p = np.atleast_1d(np.asarray(p, dtype=float))
        x, y = self._whole(self.pa + p * (self.pb - self.pa))
        if self.identity_x:
            return p.copy(), y
        return (x - self.a) / (self.b - self.a), y

    def largest(self, lo=0.0, hi=1.0, samples=_CHECK_SAMPLES):
        """The largest scale y of the whole profile over x in [lo, hi] (sampled)."""
        x, y = self._whole(np.linspace(0.0, 1.0, samples))
        keep = (x >= lo - 1e-12) & (x <= hi + 1e-12)
        return float(np.max(y[keep])) if keep.any() else float(np.max(y))


class _Whole:
    def __init__(self, part):
        self.part = part

    def evaluate(self, p):
        return self.part._whole(p)


class TwistLaw:
    """Base class: ``evaluate(q)`` gives the rotation (radians) of the section in its plane,
    q being p or P_x(p) depending on the cone's TwistAlong."""

    total_range = 0.0

    def evaluate(self, q):
        raise NotImplementedError


class LinearTwist(TwistLaw):
    """O(q) = angle * q: a total angle (degrees) reached at q = 1."""

    def __init__(self, degrees=0.0):
        degrees = float(degrees)
        if not np.isfinite(degrees):
            raise ProfileError("the twist angle must be a finite number of degrees, got %r" % (degrees,))
        self.angle = np.radians(degrees)
        self.total_range = abs(self.angle)

    def evaluate(self, q):
        return self.angle * np.atleast_1d(np.asarray(q, dtype=float))


class PointsTwist(TwistLaw):
    """A twist through points (x, degrees), x strictly increasing in 0..1, interpolated by a
    cubic spline in x; constant before the first and after the last point."""

    def __init__(self, points):
        pts = _point_array(points, "twist")
        if len(pts) < 2:
            raise ProfileError("a twist law needs at least 2 points (x, degrees), got %d" % len(pts))
        x = pts[:, 0]
        if np.any(x < -_RANGE_TOL) or np.any(x > 1 + _RANGE_TOL):
            i = int(np.nonzero((x < -_RANGE_TOL) | (x > 1 + _RANGE_TOL))[0][0])
            raise ProfileError("twist point %d has x=%.6g: x must be within 0..1" % (i + 1, x[i]))
        back = np.nonzero(np.diff(x) <= 0)[0]
        if len(back):
            i = int(back[0])
            raise ProfileError(
                "twist points must have increasing x (the orientation law is monotone in x, thesis III.1.3.2): "
                "point %d has x=%.6g after x=%.6g" % (i + 2, x[i + 1], x[i])
            )
        self.points = pts
        self.degree = 3 if len(pts) > 2 else 1
        if self.degree == 3:
            self.knots, self.poles = cubic_interpolation(x, np.radians(pts[:, 1]))
        else:
            self.knots, self.poles = np.array([x[0], x[0], x[1], x[1]]), np.radians(pts[:, 1])
        self.total_range = float(np.ptp(np.radians(pts[:, 1])))
        self._fast = PolyCurve(Nurbs(self.degree, self.knots, self.poles))  # (as PointsProfile's)

    def evaluate(self, q):
        q = np.clip(np.atleast_1d(np.asarray(q, dtype=float)), self.points[0, 0], self.points[-1, 0])
        out = self._fast(q)[:, 0]
        out[q <= self.knots[0]] = self.poles[0]  # the ends exactly, as PointsProfile's
        out[q >= self.knots[-1]] = self.poles[-1]
        return out


class PartTwist(TwistLaw):
    """The part of a twist over a stretch x in [a, b] of its trajectory (along the trajectory,
    TwistAlong "Trajectory"), as the twist of the cone along that stretch alone: O'(x') =
    O(a + x' (b - a)). ``reverse``: the trajectory runs the other way, O read from the other end
    and turned the other way round (about the reversed tangent): O'(x) = -O(1 - x)."""

    def __init__(self, law, a, b, reverse=False):
        self.law, self.a, self.b, self.reverse = law, float(a), float(b), bool(reverse)
        self.total_range = law.total_range

    def evaluate(self, q):
        x = self.a + np.atleast_1d(np.asarray(q, dtype=float)) * (self.b - self.a)
        return -self.law.evaluate(1.0 - x) if self.reverse else self.law.evaluate(x)


class OrientationLaw:
    """User orientation of the section in its frame (thesis III.2.2.1 and VI.5): keyframes
    (x, q) with q a unit quaternion in the frame's own axes (N, B, TG), interpolated by slerp
    between keys and constant before the first and after the last.

    Keys may be given as (x, degrees about N, degrees about B, degrees about TG), meaning the
    rotation R_B . R_N . R_TG (thesis order: the in-plane turn first, then about x, then y), or
    as (x, (w, x, y, z)). A turn of 90 degrees or more about N or B would lay the section plane
    along the tangent, so it is refused; x increases in 0..1 (p or P_x(p), as the twist).
    """

    def __init__(self, keys):
        from . import quaternion as quat

        parsed = []
        for i, key in enumerate(keys):
            key = list(key)
            try:
                x = float(key[0])
                if len(key) == 2 and hasattr(key[1], "__len__"):
                    q = quat.normalize(np.array([float(c) for c in key[1]]))
                    if q.shape != (4,):
                        raise ValueError
                    angles = None
                elif len(key) == 4:
                    angles = [float(a) for a in key[1:]]
                    q = None
                else:
                    raise ValueError
            except (TypeError, ValueError):
                raise ProfileError(
                    "orientation key %d must be (x, degrees about N, about B, about TG) or (x, (w, x, y, z)), got %r"
                    % (i + 1, key)
                )
            if not np.isfinite(x) or (q is not None and not np.all(np.isfinite(q))) or (
                    angles is not None and not np.all(np.isfinite(angles))):
                raise ProfileError("orientation key %d is not made of finite numbers: %r" % (i + 1, key))
            if x < -_RANGE_TOL or x > 1 + _RANGE_TOL:
                raise ProfileError("orientation key %d has x=%.6g: x must be within 0..1" % (i + 1, x))
            if angles is not None:
                a_n, a_b, a_t = np.radians(angles)
                q = quat.multiply(quat.from_axis_angle([0, 1, 0], a_b),
                                  quat.multiply(quat.from_axis_angle([1, 0, 0], a_n), quat.from_axis_angle([0, 0, 1], a_t)))
            tilt = np.degrees(np.arccos(np.clip(quat.rotate(q, np.array([0.0, 0.0, 1.0]))[2], -1, 1)))
            if tilt >= 90.0 - 1e-9:
                raise ProfileError(
                    "orientation key %d tilts the section by %.4g degrees out of its plane: turns about N and B "
                    "must stay below 90 degrees (thesis III.2.2.1), or the section would lie along the trajectory"
                    % (i + 1, tilt)
                )
            parsed.append((x, q))
        if not parsed:
            raise ProfileError("an orientation law needs at least one key")
        xs = np.array([x for x, _ in parsed])
        back = np.nonzero(np.diff(xs) <= 0)[0]
        if len(back):
            i = int(back[0])
            raise ProfileError(
                "orientation keys must have increasing x: key %d has x=%.6g after x=%.6g" % (i + 2, xs[i + 1], xs[i])
            )
        self.x = xs
        self.q = quat.align_signs(np.array([q for _, q in parsed]))
        self.breaks = tuple(float(v) for v in xs[1:-1])

    @property
    def roll_only(self):
        """Whether every key only turns the section about the tangent TG (its quaternion's
        axis is z): slerp between such keys turns it only about TG too."""
        return bool(np.all(np.abs(self.q[:, 1:3]) <= 1e-15))

    def check(self, samples=2001):
        """Raise :class:`ProfileError` where the interpolated orientation tilts the section by
        90 degrees or more out of its plane."""
        from . import quaternion as quat

        x = np.linspace(self.x[0], self.x[-1], samples)
        tilt = np.degrees(np.arccos(np.clip(quat.rotate(self.evaluate(x), np.array([0.0, 0.0, 1.0]))[:, 2], -1, 1)))
        if tilt.max() >= 90.0 - 1e-9:
            i = int(np.argmax(tilt))
            raise ProfileError(
                "the orientation between its keys tilts the section by %.4g degrees at x=%.4g: keep turns about "
                "N and B below 90 degrees all along (add a key there)" % (tilt[i], x[i])
            )

    def evaluate(self, x):
        """Unit quaternions (m, 4) at abscissas x."""
        from . import quaternion as quat

        x = np.clip(np.atleast_1d(np.asarray(x, dtype=float)), self.x[0], self.x[-1])
        if len(self.x) == 1:
            return np.broadcast_to(self.q[0], (len(x), 4)).copy()
        k = np.clip(np.searchsorted(self.x, x, side="right") - 1, 0, len(self.x) - 2)
        u = (x - self.x[k]) / (self.x[k + 1] - self.x[k])
        return quat.slerp(self.q[k], self.q[k + 1], u)

    def matrices(self, x):
        from . import quaternion as quat

        return quat.to_matrix(self.evaluate(x))


def turning_points(law, samples=4001):
    """Parameters p where the profile's abscissa x(p) turns back (vertical tangents and cusps of
    the profile curve, thesis III.2.1.1), with their abscissas, found as the extrema of x(p)."""
    p = np.linspace(0.0, 1.0, samples)
    if law.breaks:
        p = np.union1d(p, np.asarray(law.breaks))
    if getattr(law, "identity_x", False):
        return []
    x = law.evaluate(p)[0]
    dx = np.diff(x)
    idx = np.flatnonzero(np.abs(dx) > 1e-14)
    signs = np.sign(dx[idx])
    turn = np.flatnonzero(signs[:-1] != signs[1:])
    if not len(turn):
        return []
    # bracket each extremum of x between the moves before and after it (sign +1: x rises then falls)
    lo, hi, sign = p[idx[turn]], p[idx[turn + 1] + 1], signs[turn]
    for _ in range(80):  # ternary search for the extremum of x, all turns at once
        m1, m2 = lo + (hi - lo) / 3, hi - (hi - lo) / 3
        f = law.evaluate(np.concatenate([m1, m2]))[0]
        rising = f[:len(m1)] * sign < f[len(m1):] * sign
        lo, hi = np.where(rising, m1, lo), np.where(rising, hi, m2)
    t = 0.5 * (lo + hi)
    turns = [(float(ti), float(xi)) for ti, xi in zip(t, law.evaluate(t)[0])]
    return turns


class MatchedProfile:
    """A second (or third) profile, matched to the main one by abscissa (thesis III.2.1).

    Sampling follows the main profile P1; at its parameter p the section is at x = P1_x(p) and
    the other profile gives its scale P2_y at the point of P2 with the same abscissa, in the same
    monotone piece: both profiles are cut where their abscissa turns back (vertical tangents and
    cusps), and the rules of III.2.1.1 are checked: same x at both ends, and a turn back of one
    at each turn back of the other, at the same abscissa.

    The thesis keeps the two samplings compatible by inserting every point of one profile into
    the curve of the other (III.2.1.2). Reading the other profile at the same abscissa does the
    same without changing either curve: every point and vertex of both profiles is honoured
    exactly, and the other profile's vertices become creases (``breaks``) of the surface.
    """

    def __init__(self, main, other, name="profile 2"):
        self.name = name
        self.other = other
        self.constant = other.value if isinstance(other, ConstantProfile) else None
        self.breaks = ()
        self.direct = False
        if self.constant is not None:
            return
        if (isinstance(main, PointsProfile) and isinstance(other, PointsProfile)
                and main.points.shape == other.points.shape
                and np.all(np.abs(main.points[:, 0] - other.points[:, 0]) <= 1e-12)):
            # thesis III.2.1.2: points at the profile's abscissas, interpolated the same way,
            # so x(p) is the same curve and the scales are read at the same p
            self.direct = True
            return
        tol = 1e-6
        x1 = main.evaluate(np.array([0.0, 1.0]))[0]
        x2 = other.evaluate(np.array([0.0, 1.0]))[0]
        for end, a, b in (("start", x1[0], x2[0]), ("end", x1[1], x2[1])):
            if abs(a - b) > tol:
                raise ProfileError(
                    "the %s must %s at the same abscissa as the profile (thesis III.2.1.1): x=%.6g there, "
                    "not x=%.6g" % (name, end, a, b)
                )
        t1, t2 = turning_points(main), turning_points(other)
        for k in range(max(len(t1), len(t2))):
            if k >= len(t2):
                raise ProfileError(
                    "the profile turns back (vertical tangent or cusp) at x=%.6g, so the %s must turn back "
                    "there too (thesis III.2.1.1)" % (t1[k][1], name))
            if k >= len(t1):
                raise ProfileError(
                    "the %s turns back (vertical tangent or cusp) at x=%.6g where the profile does not: "
                    "both must turn back at the same abscissas (thesis III.2.1.1)" % (name, t2[k][1]))
            if abs(t1[k][1] - t2[k][1]) > tol:
                raise ProfileError(
                    "the profile turns back at x=%.6g but the %s at x=%.6g: they must turn back at the same "
                    "abscissa (thesis III.2.1.1)" % (t1[k][1], name, t2[k][1]))
        self.main = main
        self.cuts1 = np.array([0.0] + [t for t, _ in t1] + [1.0])
        self.cuts2 = np.array([0.0] + [t for t, _ in t2] + [1.0])
        breaks = []
        for b in other.breaks:
            k = int(np.clip(np.searchsorted(self.cuts2, b, side="right") - 1, 0, len(self.cuts2) - 2))
            xb = other.evaluate(np.array([b]))[0][0]
            breaks.append(float(self._solve(main, self.cuts1[k], self.cuts1[k + 1], np.array([xb]))[0]))
        self.breaks = tuple(b for b in breaks if 0 < b < 1)

    @staticmethod
    def _solve(law, lo, hi, x):
        """p in [lo, hi] (where law's x is monotone) with law's x(p) = x: the Illinois variant of
        regula falsi from a table's bracket (:func:`_bracketed_root`): a plain bisection to
        rounding takes 55 evaluations of the law, this about 8 (a cone with a second or third
        profile pays one such solve for every placement)."""
        return _bracketed_root(law, lo, hi, x)

    def scale(self, p):
        """The matched profile's scale at the main profile's parameters p."""
        p = np.atleast_1d(np.asarray(p, dtype=float))
        if self.constant is not None:
            return np.full(len(p), self.constant)
        if self.direct:
            return self.other.evaluate(p)[1]
        x = self.main.evaluate(p)[0]
        k = np.clip(np.searchsorted(self.cuts1, p, side="right") - 1, 0, len(self.cuts1) - 2)
        q = np.empty_like(p)
        for piece in np.unique(k):
            m = k == piece
            q[m] = self._solve(self.other, self.cuts2[piece], self.cuts2[piece + 1], x[m])
        return self.other.evaluate(q)[1]
