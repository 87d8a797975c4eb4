"""GenCone: generalized cones for FreeCAD (profiled, twisted sweeps; thesis of G. Vatant, 1997).

``GenCone.core`` is pure numpy and imports without FreeCAD. The macro API
(``GenCone.make_cone``) needs FreeCAD and is loaded on first use.
"""

__version__ = "0.1.0"

__all__ = ["make_cone", "make_junction", "make_branched_cone", "import_skeleton", "check", "intersect_ray", "render_exact_view", "GenConeError",
           "InputError", "ValidityError"]

from .core.errors import GenConeError, InputError, ValidityError  # noqa: E402


def __getattr__(name):
    if name in ("make_cone", "make_junction", "make_branched_cone", "import_skeleton", "check", "intersect_ray", "render_exact_view", "view_camera"):
        from . import make

        return getattr(make, name)
    raise AttributeError("module 'GenCone' has no attribute %r" % (name,))
