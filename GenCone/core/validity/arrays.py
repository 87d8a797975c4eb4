"""The validity check of a cone given as plain arrays (no FreeCAD, no ConeSpec to make)."""

import numpy as np

from ..bspline import Nurbs, interpolate_uniform, spline_interpolation
from ..cone import ConeSpec, Section
from ..errors import GenConeError, InputError
from ..laws import ConstantProfile, LinearTwist, PointsProfile, PointsTwist
from ..path import Path, nurbs_line
from .check import check_spec
from .findings import INPUT_RULE, Finding


def check_points(trajectory, section, profile=None, twist=None, frame="Frenet", smooth_trajectory=True,
                 smooth_section=False, warn=(), **options):
    """The validity findings of a cone given as plain arrays, without FreeCAD and without
    building anything (an empty list when it is valid).

    ``trajectory``: (n, 3) points, interpolated by a cubic B-spline through them (chord-length
    parameters) or, with ``smooth_trajectory=False``, joined as a polyline (corners mitred).
    ``section``: (m, 2) or (m, 3) points in the section plane (x along N, y along B), a closed
    polygon (a repeated closing point is dropped), or with ``smooth_section`` a closed uniform
    cubic through them (thesis Annexe 2). ``profile``: None, a scale, or (x, y) points;
    ``twist``: None, degrees, or (x, degrees) points. ``options``: the other
    :class:`GenCone.core.cone.ConeSpec` fields (``solid``, ``tolerance``, ``up_vector``...).
    Inputs that cannot be read give one finding of the ``input`` rule, as
    :func:`GenCone.check` does.
    """
    def law(value, number, points, name):
        if value is None:
            return number()
        if np.ndim(value) == 0:
            return number(float(value))
        if np.ndim(value) != 2 or np.shape(value)[1] != 2:
            raise InputError("the %s must be a number or (x, y) points, got an array of shape %s"
                             % (name, np.shape(value)))
        return points(np.asarray(value, dtype=float))

    try:
        pts = np.asarray(trajectory, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 2:
            raise InputError("the trajectory must be at least 2 points (x, y, z), got an array of shape %s"
                             % (pts.shape,))
        if not np.all(np.isfinite(pts)):
            raise InputError("the trajectory points must be finite numbers (NaN or infinity found)")
        step = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        if np.any(step <= 0):
            raise InputError("trajectory point %d repeats the one before it" % (int(np.argmin(step)) + 2))
        if smooth_trajectory and len(pts) > 2:
            knots, poles = spline_interpolation(np.concatenate([[0.0], np.cumsum(step)]), pts, 3)
            path = Path([Nurbs(3, knots, poles)])
        else:
            path = Path([nurbs_line(a, b) for a, b in zip(pts[:-1], pts[1:])])
        sec = np.asarray(section, dtype=float)
        if sec.ndim != 2 or sec.shape[1] not in (2, 3) or len(sec) < 3:
            raise InputError("the section must be at least 3 points (x, y), got an array of shape %s" % (sec.shape,))
        if not np.all(np.isfinite(sec)):
            raise InputError("the section points must be finite numbers (NaN or infinity found)")
        sec = np.c_[sec, np.zeros(len(sec))] if sec.shape[1] == 2 else sec
        if np.allclose(sec[0], sec[-1]):
            sec = sec[:-1]
        if smooth_section:
            curves = [interpolate_uniform(sec, closed=True)]
        else:
            curves = [nurbs_line(a, b) for a, b in zip(sec, np.roll(sec, -1, axis=0))]
        spec = ConeSpec(path, Section.from_curves(curves), law(profile, ConstantProfile, PointsProfile, "profile"),
                        law(twist, LinearTwist, PointsTwist, "twist"), frame_mode=frame, **options)
    except GenConeError as err:
        return [Finding(INPUT_RULE, str(err))]
    except TypeError as err:  # an unknown option
        return [Finding(INPUT_RULE, "check_points: %s" % err)]
    return check_spec(spec, warn)
