"""User-level inputs (objects, shapes, numbers, point lists) to a core :class:`ConeSpec`."""

import numbers

import numpy as np

from ..core.cone import ConeSpec, Section
from ..core.errors import InputError
from ..core.laws import ConstantProfile, CurveProfile, LinearTwist, OrientationLaw, PointsProfile, PointsTwist
from ..core.path import Path
from .convert import planar_local_curves, trajectory_curves


def is_number(value):
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def is_point_list(value):
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
        return False
    try:
        return all(hasattr(p, "__len__") or hasattr(p, "x") for p in value)
    except TypeError:
        return False


def _xy_points(value):
    """True for one law's points: (x, y) pairs of numbers or vectors (a list of such lists is
    one law per entry)."""
    if not is_point_list(value) or not len(value):
        return False
    return all(hasattr(p, "x") or (len(p) == 2 and all(is_number(c) for c in p)) for p in value)


def per_entry(value, count, what):
    """``value`` as one per entry of ``count`` (the branches of a branched cone): a list or tuple
    holds one per entry, unless it is (x, y) points or an (object, sub-names) pair, which are
    one value for all; InputError naming ``what`` when a list has another length."""
    linked = isinstance(value, tuple) and len(value) == 2 and hasattr(value[0], "Document")
    if isinstance(value, (list, tuple)) and not linked and not _xy_points(value):
        if len(value) != count:
            raise InputError("give one %s for all branches or one per branch: %d branches, %d %ss"
                             % (what, count, len(value), what))
        return list(value)
    return [value] * count


def xy(point):
    if hasattr(point, "x"):
        return (point.x, point.y)
    return tuple(point)


def law_input(value):
    """The one reading of a law given as make_cone takes it (the profiles, the twist): (kind,
    value) with kind "none", "number" (a float), "points" (a list of (x, y) float pairs) or
    "curve" (the object, shape or (object, sub-names) as given). make_cone, the object's
    properties and :func:`cone_spec` all go through it."""
    if value is None:
        return "none", None
    if is_number(value):
        return "number", float(value)
    if is_point_list(value):
        return "points", [xy(p) for p in value]
    return "curve", value


PROFILE_UNITS = ("Fraction", "Length")


def profile_law(profile, length=None):
    """None, a number, (x, y) points, or a planar curve (sketch, edge, wire) drawn in XY.
    ``length``: the trajectory's length when the x are mm along it (ProfileUnits Length)."""
    kind, value = law_input(profile)
    if kind == "none":
        return ConstantProfile(1.0)
    if kind == "number":
        return ConstantProfile(value)
    if kind == "points":
        return PointsProfile(value, length)
    return CurveProfile(planar_local_curves(value, "profile"), length)


def trajectory_length(trajectory):
    """The length (mm) of a trajectory as make_cone takes it (an object, an (object, sub-names)
    link or a shape), None when it cannot be read (cone_spec then names what is wrong)."""
    from .convert import shape_of

    try:
        return float(sum(e.Length for e in shape_of(trajectory).Edges))
    except Exception:  # noqa: BLE001 - a bad trajectory: cone_spec names it
        return None


def fitting_units(profiles, trajectory=None):
    """The ProfileUnits that fit profile curves as drawn: "Length" when one of them (a sketch,
    edge or wire; point lists are numbers a script chose, they stay "Fraction") reaches beyond
    x = 1, which no fraction of the trajectory does, and not beyond the ``trajectory``'s length
    (a profile sketched beside the part at its own size), else "Fraction". Bad profiles give
    "Fraction" (the recompute then names what is wrong with them, and suggests Length where
    their x looks like millimetres)."""
    length = None if trajectory is None else trajectory_length(trajectory)
    for profile in profiles:
        kind, value = law_input(profile)
        if kind != "curve":
            continue
        try:
            top = float(np.max(CurveProfile(planar_local_curves(value, "profile")).evaluate(np.linspace(0, 1, 257))[0]))
        except (InputError, ValueError, TypeError):
            continue
        if top > 1.0 + 1e-9 and (length is None or top <= length * (1 + 1e-6)):
            return "Length"
    return "Fraction"


def _units(profile_units):
    if profile_units not in PROFILE_UNITS:
        raise InputError("ProfileUnits must be one of %s, got %r" % (", ".join(PROFILE_UNITS), profile_units))
    return profile_units


def twist_law(twist):
    """None, a total angle in degrees, or (x, degrees) points."""
    kind, value = law_input(twist)
    if kind == "none":
        return LinearTwist(0.0)
    if kind == "number":
        return LinearTwist(value)
    if kind == "points":
        return PointsTwist(value)
    raise InputError("the twist must be None, a number of degrees or a list of (x, degrees) points, got %r" % (twist,))


def orientation_law(keys):
    """None, or orientation keys (x, degrees about N, B, TG) or (x, (w, x, y, z))."""
    if keys is None or (hasattr(keys, "__len__") and len(keys) == 0):
        return None
    if not is_point_list(keys):
        raise InputError("the orientation must be a list of keys (x, about N, about B, about TG), got %r" % (keys,))
    return OrientationLaw(keys)


def vector3(value, name):
    if value is None:
        return (0.0, 0.0, 1.0)
    try:
        v = (value.x, value.y, value.z) if hasattr(value, "x") else tuple(float(c) for c in value)
    except (TypeError, ValueError):
        raise InputError("the %s must be a direction (x, y, z), got %r" % (name, value))
    if len(v) != 3:
        raise InputError("the %s must be a direction (x, y, z), got %r" % (name, value))
    return tuple(float(c) for c in v)


def arc_length_accuracy(tolerance):
    """How close (relative to L) the trajectory's arc-length inverse must be: 1e-4 of the
    Tolerance per mm, between 1e-11 and 1e-8. A section found at arc length s + e instead of s
    is the exact section there: the cone's surface does not move, only the label p of its
    points slides along it by e (at most a tenth of the Tolerance over a metre-long path, a
    sixtieth on bench_tube's 162 mm spine); the laws read at P_x move it by their slope times
    e / L, and the ends and vertices are exact. The inverse's table is then smaller (bench_tube's
    B-spline spine: 138 intervals and 2.7 ms at 1e-11, 84 and 1.3 ms at 1e-9)."""
    try:
        tol = float(tolerance)
    except (TypeError, ValueError):
        return 1e-11
    if not np.isfinite(tol) or tol <= 0:
        return 1e-11  # validate() reports the bad Tolerance
    return float(np.clip(tol * 1e-4, 1e-11, 1e-8))


def cone_spec(trajectory, section, profile=None, twist=None, twist_along="Trajectory", frame="Frenet",
              solid=True, tolerance=1e-3, up=None, spread_closing_twist=True, orientation=None,
              profile2=None, profile3=None, sections=None, angular_tolerance=1e-4, profile_units="Fraction"):
    """A :class:`ConeSpec` from FreeCAD inputs; raises :class:`InputError` subclasses on bad input.
    ``profile_units``: "Fraction" (the profiles' x in 0..1 of the trajectory length) or "Length"
    (their x in mm of arc length from the trajectory's start)."""
    units = _units(profile_units)
    if trajectory is None:
        raise InputError("no trajectory given: pick a sketch, edge or wire to sweep along")
    if section is None:
        raise InputError("no section given: pick a closed sketch or wire to sweep")
    path = Path(trajectory_curves(trajectory), accuracy=arc_length_accuracy(tolerance))
    sec = Section.from_curves(planar_local_curves(section, "section", allow_3d=True))
    length = path.length if units == "Length" else None
    return ConeSpec(
        trajectory=path,
        section=sec,
        profile=profile_law(profile, length),
        twist=twist_law(twist),
        twist_along=twist_along,
        frame_mode=frame,
        solid=bool(solid),
        tolerance=tolerance,
        angular_tolerance=angular_tolerance,
        up_vector=vector3(up, "up vector"),
        spread_closing_twist=bool(spread_closing_twist),
        orientation=orientation_law(orientation),
        profile2=None if profile2 is None else profile_law(profile2, length),
        profile3=None if profile3 is None else profile_law(profile3, length),
        sections=key_sections(sections),
    )


def key_sections(sections):
    """[(p, section)] with sections as document objects or shapes -> [(p, Section)], or None."""
    if not sections:
        return None
    out = []
    for item in sections:
        try:
            p, section = item
            p = float(p)
        except (TypeError, ValueError):
            raise InputError("sections must be (p, section) pairs, got %r" % (item,))
        curves = planar_local_curves(section, "section at p=%.4g" % p, allow_3d=True)
        out.append((p, Section.from_curves(curves)))
    return out
