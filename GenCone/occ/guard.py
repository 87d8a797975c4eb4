"""The guard on a built shape, and OCC's full check of it on demand.

A recompute trusts the validity check and the construction (:mod:`GenCone.occ.build`), and
pays only for BRepCheck (:func:`brep_guard`, ``isValid``, cheap). OCC's boolean check
(``check(True)``: self-intersections, small edges, curves off their surfaces), which booleans,
fillets and STEP export rely on, costs tens to hundreds of times the build: it runs when an
expert has downgraded a validity rule to a warning (then nothing else vouches for the shape),
for a junction's bridge (which no check sees before it is built), in the tests and the fuzz,
and when a user asks (:func:`occ_problems`, ``GenCone.check(obj, occ=True)``, the "Check with
OCC" command).
"""

from ..core.errors import ValidityError


def occ_problems(shape):
    """What OCC's own checks find wrong with ``shape``: a list of strings, empty when BRepCheck
    (``isValid``) and the boolean operations' argument check (``check(True)``) both pass and no
    solid is inside out (BRepCheck accepts a solid whose faces point in; booleans and STEP
    readers do not)."""
    if shape.isNull():
        return ["the shape is empty"]
    problems = []
    if not shape.isValid():
        problems.append("OCC's shape check (BRepCheck) fails")
    if any(solid.Volume <= 0 for solid in shape.Solids):
        problems.append("a solid is inside out (its volume is negative)")
    if not problems:
        try:
            shape.check(True)
        except Exception as err:  # noqa: BLE001 - Part raises ValueError/RuntimeError with OCC's list
            lines = sorted({ln.strip() for ln in str(err).splitlines()[1:] if ln.strip()} or {str(err).strip()})
            problems.append("OCC's boolean check fails (%s)" % "; ".join(lines[:4]))
    return problems


def _refuse(problem, what):
    if what is not None:
        raise ValidityError("final-guard: %s on %s" % (problem, what))
    raise ValidityError("final-guard: %s on the built solid although the validity check passed: this is a GenCone "
                        "defect, the last good shape is kept; please report it with this file" % problem)


def brep_guard(shape, what=None):
    """The guard of every recompute: the built shape must pass BRepCheck (``isValid``), or
    :class:`ValidityError`; ``what`` describes the shape when a failure is the input's fault
    rather than a GenCone defect."""
    if shape.isNull() or not shape.isValid():
        _refuse("OCC's shape check (BRepCheck) fails", what)


def occ_guard(shape, what=None):
    """The full guard: :func:`occ_problems` must find nothing, or :class:`ValidityError`
    naming what OCC found."""
    problems = occ_problems(shape)
    if problems:
        _refuse("; ".join(problems), what)
