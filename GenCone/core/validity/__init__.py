"""Validity of a generalized cone, checked before it is built (thesis chapter IV).

The thesis guards the construction with curve rules (IV.2), a local test comparing the
curvature radius with the section's circumscribed size (IV.3-IV.4) and a global test of each
section against the others by plane-plane lines and polygon intervals (IV.5). GenCone runs the
same families of tests on the exact placed sections, before building, and sharpens them:

* **Local overlap** (:mod:`.local`). Neighbouring sections cross each other exactly where the
  sweep map F(p, w) = T(p) + A(p) w stops being locally one-to-one: where the velocity of a
  section point across its plane, dF/dp . n, changes sign relative to the spine's. The same
  test covers mitred corners, twist, orientation keys and morphing; a fat section on the
  convex side passes, which the thesis' circumscribed-radius test would refuse.
* **Global overlap** (:mod:`.overlap`). Each placed section against the others (plane-plane
  line and the intervals the two polygons cut on it, IV.5), only for pairs whose bounding
  spheres meet and that are farther apart along the cone than their own size (closer pairs
  are the local test's business); and where the profile turns back, the two passes of the
  section at the same place.
* **Band overlap** (:mod:`.bands`). The case the thesis admits it misses: a section slipping
  between two others. The bands between consecutive sections are triangulated and tested
  against each other; bands that come close get a finer look for parts that touch.
* **End faces** (:mod:`.ends`). Another part of the cone running through the planar face that
  closes the first or last section.
* **Curve rules** (:mod:`.curves`). Self-intersecting profiles (in the (x, y) plane) and
  trajectories (3D, refined to the exact curves), besides the range, orientation and
  compatibility rules that :func:`GenCone.core.cone.validate` raises.

The rules read one :class:`~.rows.PlacedRows` (:mod:`.rows`) and one :class:`CheckTolerances`
(:mod:`.tolerances`); :mod:`.check` runs them in order. The broad phase (:mod:`.broadphase`)
and the primitives (:mod:`.primitives`) are shared; :mod:`.surface` looks at the built faces
instead (the final guard's grid).

:func:`check_spec` returns every finding instead of raising; :func:`require_valid` raises one
:class:`ValidityError` listing all of them. The rules in ``warn`` are reported as warnings and
do not stop the build (the final guard on the built solid, in the OCC adapter, always holds).
"""

from .arrays import check_points
from .broadphase import aabb_pair_runs, aabb_pairs
from .check import check_spec, require_valid
from .findings import INPUT_RULE, RULES, Finding, format_findings
from .primitives import crossing_pairs, segment_distance, segments_cross_2d, triangle_distances, triangles_cross
from .surface import crossings_text, surface_crossings
from .tolerances import TOLERANCES, CheckTolerances

__all__ = ["RULES", "INPUT_RULE", "Finding", "check_spec", "require_valid", "format_findings", "check_points",
           "surface_crossings", "crossings_text", "aabb_pairs", "aabb_pair_runs", "crossing_pairs",
           "segment_distance", "segments_cross_2d", "triangle_distances", "triangles_cross", "CheckTolerances",
           "TOLERANCES"]
