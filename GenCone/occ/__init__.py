"""The OCC adapter: FreeCAD shapes in, Part B-spline shapes out. Thin by design."""

from .build import cone_shape
from .guard import brep_guard, occ_guard, occ_problems
from .inputs import cone_spec

__all__ = ["cone_shape", "cone_spec", "build_shape", "brep_guard", "occ_guard", "occ_problems"]


def build_shape(spec, warn=(), check=True, guard=True):
    """Build the Part shape of a core :class:`ConeSpec`; returns (shape, geometry).

    The recompute: ``check`` runs the validity check first
    (:func:`GenCone.core.validity.require_valid`, raising :class:`ValidityError` with every
    finding; the rules in ``warn`` only warn, and the warnings are in ``geometry.findings``);
    the build; then with ``guard`` BRepCheck on the built shape (:func:`brep_guard`). The check
    and the construction vouch for the rest: OCC's boolean check is not run, unless a rule that
    was downgraded did warn (:func:`downgraded_guard`). Benchmarks of the build alone turn
    ``check`` and ``guard`` off.
    """
    from ..core.cone import build_cone, prepare
    from ..core.validity import require_valid

    prepared = prepare(spec)  # the path's frames, roll and turning points, made once for both
    findings = require_valid(spec, warn, prepared) if check else []
    geometry = build_cone(spec, prepared)
    geometry.findings = findings
    shape = cone_shape(geometry, solid=spec.solid)
    if guard:
        brep_guard(shape)
        if any(f.severity == "warning" for f in findings):
            downgraded_guard(shape, geometry)
    return shape, geometry


def downgraded_guard(shape, geometry):
    """The guard of a cone built although a downgraded rule warned: nothing vouches for it, so
    the built faces must not cross (GenCone's grid of the faces,
    :func:`GenCone.core.validity.surface_crossings`, about a second: OCC's boolean check can
    take minutes on a fold, and misses folds inside one face) and the shape must pass OCC's own
    checks (:func:`occ_guard`). Raises :class:`ValidityError` naming the downgraded rules."""
    from ..core.errors import ValidityError
    from ..core.validity import crossings_text, surface_crossings

    findings = list(geometry.findings or [])
    warned = sorted({f.rule for f in findings if f.severity == "warning"})
    where = ("the built solid, where the downgraded rule%s %s warned; the final guard cannot be downgraded: "
             "fix what %s reported, the last good shape is kept"
             % ("s" if len(warned) > 1 else "", ", ".join(warned), "they" if len(warned) > 1 else "it"))
    crossings = surface_crossings(geometry.patches + list(geometry.cap_patches))
    if crossings:
        raise ValidityError("final-guard: the faces run through themselves (%s on a fine grid) on %s"
                            % (crossings_text(crossings), where), findings)
    try:
        occ_guard(shape, where)
    except ValidityError as err:
        raise ValidityError(str(err), findings) from None
