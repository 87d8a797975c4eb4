"""The orchestrator of the validity check: runs the rules in order and collects their findings."""

from dataclasses import replace

from ..cone import prepare, validate
from ..errors import GenConeError, ValidityError
from .bands import band_overlaps
from .certificate import certify
from .curves import profile_crossings, trajectory_crossings
from .ends import end_face_overlaps
from .findings import INPUT_RULE, Finding, format_findings
from .local import local_folds
from .overlap import overlap_findings, section_overlaps, turnback_crossings
from .rows import place_rows
from .tolerances import TOLERANCES


def check_spec(spec, warn=(), prepared=None, tolerances=TOLERANCES, certificate=True):
    """All findings for the cone ``spec`` (a :class:`ConeSpec`), without building anything.

    The input rules (:func:`GenCone.core.cone.validate`) come first and stop the check; then
    the tube certificate (:func:`.certificate.certify`), which proves most tubes valid at once;
    for the cones it cannot prove, the curve rules, the local fold, the global looks (sections, bands, end faces) and the
    profile's turn-backs. The rules in ``warn`` are reported as warnings. ``prepared``: the
    spec's :class:`GenCone.core.cone.Prepared`, shared with the build (made here when not
    given); ``tolerances``: the check's :class:`CheckTolerances`; ``certificate=False`` runs
    the rules even on a cone the certificate proves valid (the tests compare the two)."""
    try:
        tol = validate(spec)
    except GenConeError as err:
        return [Finding(INPUT_RULE, str(err))]
    if prepared is None:
        prepared = prepare(spec)
    if certificate and certify(spec, prepared, tol, tolerances).valid:
        return []
    findings = profile_crossings(spec) + trajectory_crossings(spec, tol)
    try:
        rows = place_rows(spec, prepared, tol, tolerances)
    except GenConeError as err:
        return _graded(findings, warn) + [Finding(INPUT_RULE, str(err))]
    folds, runs = local_folds(rows)
    findings += folds
    if rows.distinct >= 3:
        near_folds = rows.travel_at(runs.ravel()).reshape(-1, 2)
        overlaps = (section_overlaps(rows, tolerances) + band_overlaps(rows, near_folds, tolerances)
                    + end_face_overlaps(rows, near_folds, tolerances))
        findings += overlap_findings(overlaps, rows, tolerances)
    findings += turnback_crossings(rows, prepared)
    return _graded(findings, warn)


def require_valid(spec, warn=(), prepared=None, tolerances=TOLERANCES):
    """Raise :class:`ValidityError` (listing every error found) unless ``spec`` passes; returns
    the findings (warnings only, then). ``prepared`` and ``tolerances`` as for :func:`check_spec`."""
    findings = check_spec(spec, warn, prepared, tolerances)
    errors = [f for f in findings if f.severity == "error"]
    if errors:
        raise ValidityError(format_findings(errors), findings)
    return findings


def _graded(findings, warn):
    """``findings`` with those of the rules in ``warn`` as warnings."""
    warn = set(warn)
    return [replace(f, severity="warning") if f.rule in warn else f for f in findings]
