"""The OCC adapter: FreeCAD shapes in, Part B-spline shapes out. Thin by design."""

from .build import cone_shape
from .inputs import cone_spec

__all__ = ["cone_shape", "cone_spec", "build_shape"]


def build_shape(spec):
    """Build the Part shape of a core :class:`ConeSpec`; returns (shape, geometry)."""
    from ..core.cone import build_cone

    geometry = build_cone(spec)
    return cone_shape(geometry, solid=spec.solid), geometry
