"""The OCC adapter: FreeCAD shapes in, Part B-spline shapes out. Thin by design."""

from .build import cone_shape, final_guard, halved_faces
from .inputs import cone_spec

__all__ = ["cone_shape", "cone_spec", "build_shape", "final_guard"]


def build_shape(spec, warn=(), check=True, guard=True):
    """Build the Part shape of a core :class:`ConeSpec`; returns (shape, geometry).

    ``check``: run the validity check first (:func:`GenCone.core.validity.require_valid`,
    raising :class:`ValidityError` with every finding; the rules in ``warn`` only warn; the
    warnings are in ``geometry.findings``). ``guard``: the final guard on the built solid
    (:func:`final_guard`). Both are on for documents; benchmarks of the build alone turn them off.
    When a downgraded rule did warn, the guard first looks for the built faces crossing
    themselves on a fine grid (:func:`GenCone.core.validity.surface_crossings`, about a second):
    OCC's boolean check can take minutes on such a fold, and misses folds inside one face.
    When the guard's second look finds sound a face that OCC's check takes for running into
    itself, the face is handed out cut in pieces that pass (:func:`halved_faces`), so the solid
    passes FreeCAD's Check geometry as it is; only if that fails does the warning stay.
    """
    from ..core.cone import build_cone
    from ..core.errors import ValidityError
    from ..core.validity import Finding, require_valid, surface_crossings

    findings = require_valid(spec, warn) if check else []
    geometry = build_cone(spec)
    geometry.findings = findings
    shape = cone_shape(geometry, solid=spec.solid)
    if guard:
        patches = geometry.patches + list(geometry.cap_patches)
        warned = sorted({f.rule for f in findings if f.severity == "warning"})
        where = None
        if warned:
            where = ("the built solid, where the downgraded rule%s %s warned; the final guard cannot be downgraded: "
                     "fix what %s reported, the last good shape is kept"
                     % ("s" if len(warned) > 1 else "", ", ".join(warned), "they" if len(warned) > 1 else "it"))
            crossings = surface_crossings(patches)
            if crossings:
                raise ValidityError("final-guard: the faces run through themselves (%d crossing facets on a fine "
                                    "grid) on %s" % (crossings, where), findings)
        try:
            note = final_guard(shape, where, patches)
        except ValidityError as err:
            raise ValidityError(str(err), findings) from None
        if note and "running into itself" in note:
            halved = halved_faces(shape)  # the second look found the face sound: hand out its halves
            if halved is not None:
                shape, note = halved, None
        if note:
            geometry.findings = findings + [Finding("final-guard", note, "warning")]
    return shape, geometry
