"""The OCC adapter: FreeCAD shapes in, Part B-spline shapes out. Thin by design."""

from .build import cone_shape, final_guard, halved_faces, relaxed_tolerance
from .inputs import cone_spec

__all__ = ["cone_shape", "cone_spec", "build_shape", "final_guard", "guarded_shape"]


def build_shape(spec, warn=(), check=True, guard=True):
    """Build the Part shape of a core :class:`ConeSpec`; returns (shape, geometry).

    ``check``: run the validity check first (:func:`GenCone.core.validity.require_valid`,
    raising :class:`ValidityError` with every finding; the rules in ``warn`` only warn; the
    warnings are in ``geometry.findings``). ``guard``: the final guard on the built solid
    (:func:`guarded_shape`). Both are on for documents; benchmarks of the build alone turn them off.
    """
    from ..core.cone import build_cone
    from ..core.validity import require_valid

    findings = require_valid(spec, warn) if check else []
    geometry = build_cone(spec)
    geometry.findings = findings
    shape = cone_shape(geometry, solid=spec.solid)
    if guard:
        shape = guarded_shape(shape, geometry)
    return shape, geometry


def guarded_shape(shape, geometry):
    """The final guard of a built cone (:func:`final_guard`); returns the shape to hand out,
    adding the guard's note to ``geometry.findings`` (the check's findings) when there is one.

    When a downgraded rule did warn, the guard first looks for the built faces crossing
    themselves on a fine grid (:func:`GenCone.core.validity.surface_crossings`, about a second):
    OCC's boolean check can take minutes on such a fold, and misses folds inside one face.
    When the guard's second look finds sound a face that OCC's check takes for running into
    itself, the face is handed out cut in pieces that pass (:func:`halved_faces`), so the solid
    passes FreeCAD's Check geometry as it is; only if that fails does the warning stay. When
    OCC's check reports faces running into each other although each passes alone and the grid
    finds no crossing (faces meeting tangentially on their common edge), the solid is handed
    out with its edge tolerance at 1e-5 mm if that passes (:func:`relaxed_tolerance`).
    """
    from ..core.errors import ValidityError
    from ..core.validity import Finding, crossings_text, surface_crossings

    findings = list(geometry.findings or [])
    patches = geometry.patches + list(geometry.cap_patches)
    warned = sorted({f.rule for f in findings if f.severity == "warning"})
    where = None
    if warned:
        where = ("the built solid, where the downgraded rule%s %s warned; the final guard cannot be downgraded: "
                 "fix what %s reported, the last good shape is kept"
                 % ("s" if len(warned) > 1 else "", ", ".join(warned), "they" if len(warned) > 1 else "it"))
        crossings = surface_crossings(patches)
        if crossings:
            raise ValidityError("final-guard: the faces run through themselves (%s on a fine grid) on %s"
                                % (crossings_text(crossings), where), findings)
    try:
        note = final_guard(shape, where, patches)
    except ValidityError as err:
        # faces that only meet tangentially on their common edge: OCC needs a little more
        # edge tolerance there (relaxed_tolerance), then the solid passes as it is
        relaxed = relaxed_tolerance(shape, patches) if "SelfIntersect" in str(err) else None
        if relaxed is None:
            raise ValidityError(str(err), findings) from None
        shape, note = relaxed, None
    if note and "running into itself" in note:
        halved = halved_faces(shape)  # the second look found the face sound: hand out its halves
        if halved is not None:
            shape, note = halved, None
    if note:
        geometry.findings = findings + [Finding("final-guard", note, "warning")]
    return shape
