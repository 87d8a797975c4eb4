"""The OCC adapter: FreeCAD shapes in, Part B-spline shapes out. Thin by design."""

from .build import cone_shape, final_guard
from .inputs import cone_spec

__all__ = ["cone_shape", "cone_spec", "build_shape", "final_guard"]


def build_shape(spec, warn=(), check=True, guard=True):
    """Build the Part shape of a core :class:`ConeSpec`; returns (shape, geometry).

    ``check``: run the validity check first (:func:`GenCone.core.validity.require_valid`,
    raising :class:`ValidityError` with every finding; the rules in ``warn`` only warn; the
    warnings are in ``geometry.findings``). ``guard``: the final guard on the built solid
    (:func:`final_guard`). Both are on for documents; benchmarks of the build alone turn them off.
    """
    from ..core.cone import build_cone
    from ..core.validity import require_valid

    findings = require_valid(spec, warn) if check else []
    geometry = build_cone(spec)
    geometry.findings = findings
    shape = cone_shape(geometry, solid=spec.solid)
    if guard:
        final_guard(shape)
    return shape, geometry
