"""A junction of two cones by a bridge (thesis III.2.3.1 joins them by one C2 surface through
both point matrices; that needs both cones smooth, and its one interpolation rings back into
both cones near the bridge). Here each cone is built as it would be alone, whatever its
trajectory has before its end (G1 vertices: a line and a tangent arc, fillets), and a bridge
joins the end of the first to the start of the second:

    R(t) = A (1-t)^3 + 3 (A + la/3 A_u) (1-t)^2 t + 3 (B - lb/3 B_u) (1-t) t^2 + B t^3,

pole for pole: A, A_u the first cone's last row of poles and its derivative across (u, along
the cone) there, B, B_u the second's first row and its derivative. Both cones are given section
pieces of one structure (:func:`GenCone.core.morph.plan_morph`: the same pieces, degrees and
knots), so the rows match pole for pole. Across each seam the bridge's derivative is a positive
multiple of the cone's (la A_u, lb B_u) and along it both share the boundary curve: the tangent
planes are the same, G1 by construction (C1 up to the scale). la = lb = tension x chord / |A_u|
(medians over the poles): the natural Hermite length at tension 1.
"""

import numpy as np

from .bspline import evaluate_poles
from .cone import DEGREE, ConeGeometry, SectionPiece, SurfacePatch, build_cone, validate
from .errors import InputError
from .morph import plan_morph

#: the bridge's share of the joined parameter (u_range labels only: faces keep their knots)
BRIDGE_RANGE = (1.0 / 3.0, 2.0 / 3.0)


def _end_rows(geometry, end):
    """Per section piece: (patch, row of poles, derivative row d/du) at u = 0 or 1."""
    segment = geometry.segments[-1 if end else 0]
    out = {}
    for patch in geometry.patches:
        if patch.u_range != segment:
            continue
        u = patch.u_knots[-1] if end else patch.u_knots[0]
        value, slope = evaluate_poles(patch.u_knots, patch.u_degree, patch.poles, [u], 1)[:, 0]
        out[patch.section_index] = (patch, value, slope)
    return [out[k] for k in sorted(out)]


def _relabel(patch, lo, hi):
    a, b = patch.u_range
    return SurfacePatch(patch.u_degree, patch.u_knots, patch.u_periodic, patch.v_degree, patch.v_knots,
                        patch.v_periodic, patch.poles, (lo + a * (hi - lo), lo + b * (hi - lo)), patch.section_index)


def bridge_cones(first, second, tolerance=None, tension=1.0):
    """The :class:`ConeGeometry` of cone ``first``, a bridge and cone ``second`` (ConeSpecs), in
    that order along u; the first cone's start cap and the second's end cap close it."""
    tension = float(tension)
    if not np.isfinite(tension) or tension <= 0:
        raise InputError("the junction's Tension must be a positive number (1: the natural length), got %r" % tension)
    tol = min(validate(first), validate(second)) if tolerance is None else float(tolerance)
    for spec, name in ((first, "first"), (second, "second")):
        if spec.sections:
            raise InputError("the %s cone of a junction morphs its section: join cones with one section each" % name)
        if spec.trajectory.closed:
            raise InputError("the %s cone of a junction runs round a closed trajectory: it has no end to join" % name)
    if first.solid != second.solid or first.section.closed != second.section.closed:
        raise InputError("a junction joins two solids or two shells with sections both closed or both open")
    scale = 1.0
    for spec in (first, second):
        scale = max(scale, float(np.abs(spec.profile.evaluate(np.linspace(0.0, 1.0, 2001))[1]).max()))
    plan = plan_morph([(0.0, first.section), (1.0, second.section)], tol / (4 * scale), DEGREE)
    geometries = []
    for key, spec in ((0, first), (1, second)):
        pieces = [SectionPiece(d, k, pl[key], per, plan.error) for d, k, pl, per in
                  zip(plan.degrees, plan.knots, plan.poles, plan.periodic)]
        geometries.append(build_cone(spec, pieces=pieces))
    g1, g2 = geometries
    ends, starts = _end_rows(g1, True), _end_rows(g2, False)
    if len(ends) != len(starts):
        raise InputError("GenCone defect: the junction's cones have %d and %d section pieces" % (len(ends), len(starts)))
    a_rows = np.concatenate([v for _, v, _ in ends])
    b_rows = np.concatenate([v for _, v, _ in starts])
    a_slopes = np.concatenate([d for _, _, d in ends])
    b_slopes = np.concatenate([d for _, _, d in starts])
    chord = float(np.median(np.linalg.norm(b_rows - a_rows, axis=1)))
    if chord <= 1e-9 * max(1.0, float(np.abs(a_rows).max())):
        raise InputError("the second cone starts exactly where the first ends: there is nothing to bridge, "
                         "join them as one cone instead")
    speeds = [float(np.median(np.linalg.norm(d, axis=1))) for d in (a_slopes, b_slopes)]
    for speed, rows, name, where in ((speeds[0], a_rows, "first", "ends"), (speeds[1], b_rows, "second", "starts")):
        if speed <= 1e-12 * chord or float(np.ptp(rows, axis=0).max()) <= tol:
            raise InputError("the %s cone %s in a point (its profile reaches 0 there): a bridge needs a section "
                             "to start from" % (name, where))
    la, lb = (tension * chord / speed for speed in speeds)
    bridges = []
    for (pa, a, da), (pb, b, db) in zip(ends, starts):
        poles = np.stack([a, a + la / 3.0 * da, b - lb / 3.0 * db, b])
        bridges.append(SurfacePatch(3, np.array([0.0] * 4 + [1.0] * 4), False, pa.v_degree, pa.v_knots, pa.v_periodic,
                                    poles, BRIDGE_RANGE, pa.section_index))
    lo, hi = BRIDGE_RANGE
    patches = ([_relabel(p, 0.0, lo) for p in g1.patches] + bridges + [_relabel(p, hi, 1.0) for p in g2.patches])
    segments = ([(s0 * lo, s1 * lo) for s0, s1 in g1.segments] + [BRIDGE_RANGE]
                + [(hi + s0 * (1 - hi), hi + s1 * (1 - hi)) for s0, s1 in g2.segments])
    caps = [p for p in g1.cap_patches if _is_start_cap(p, g1)] + [p for p in g2.cap_patches if not _is_start_cap(p, g2)]
    return ConeGeometry(patches, segments, g1.start_cap, g2.end_cap, False, g1.samples + g2.samples,
                        g1.section_samples, max(g1.error_bound, g2.error_bound), caps,
                        max(g1.angle_error_bound, g2.angle_error_bound))


def bridge_crossings(geometry, refinements=2, caps=True):
    """The crossing facets of a fine grid on a :func:`bridge_cones` geometry: 0 when its bridge
    runs neither through itself nor through either cone, and the cones not through each other.

    The bridges are gridded as a junction's patches (:mod:`GenCone.core.validity.junction`,
    a band left out along their sides, where their G1 neighbours' flat triangles would cross
    by their chord error alone), every face of both cones at the bridges' cell size, one band
    off the bridge where a face ends at it. Two faces of one cone are not compared: the cone's
    own validity check judges it whole, the caller runs it on both specs. A planar cap (the
    first cone's start, the second's end) is not a grid: the edges of the other cone's and the
    bridges' cells that pass through it are counted
    (:func:`GenCone.core.validity.junction.cap_crossings`). The other cone can reach a cap
    without crossing any side: in through the first cone's start cap, coming round to run up
    its axis, or out through the second's end cap from inside it (tests/freecad/test_fc_junction.py,
    invalid by the fuzz's judge, which a grid of the sides alone passed).

    Flat triangles of two faces that pass closer than their chord error cross where the faces
    do not, fewer at each finer grid; a true crossing stays at every resolution. So a few
    crossings (fewer than the check's ``crossings_enough``) are counted again on a grid twice
    as fine, up to ``refinements`` times, as :func:`GenCone.core.validity.surface_crossings`
    does (case 99 of ``benchmarks/fuzz_junction.py --seed 3``, valid by the fuzz's judge: 3
    crossings at 24 cells, 4 at 48, none at 96). ``caps=False`` leaves the planar caps out (the
    tests and the fuzz, to show what they add)."""
    from .validity.junction import CELLS
    from .validity.tolerances import TOLERANCES

    count = 0
    for level in range(refinements + 1):
        count = _bridge_crossings(geometry, CELLS << level, caps)
        if count == 0 or count >= TOLERANCES.crossings_enough:
            break
    return count


def _bridge_crossings(geometry, cells, caps=True):
    from .validity.junction import cap_crossings, cap_rim, cone_grid, grid_crossings, patch_grids

    lo, hi = BRIDGE_RANGE
    bridges = [p for p in geometry.patches if p.u_range == BRIDGE_RANGE]
    grids = patch_grids(bridges, cells=cells)
    size = max(max(float(np.max(np.linalg.norm(np.diff(g, axis=k), axis=2))) for k in (0, 1)) for g in grids)
    groups = list(range(len(grids)))
    starts = [p.poles[0] for p in geometry.patches if p.u_range[0] == 0.0]
    for p in geometry.patches:
        a, b = p.u_range
        if p.u_range != BRIDGE_RANGE:
            grids.append(cone_grid(p, 1 if b == lo else 0 if a == hi else None, size, cells))
            groups.append(-1 if b <= lo else -2)
    for p in geometry.cap_patches:  # ruled caps: the first cone's start, the second's end
        grids.append(cone_grid(p, None, size, cells))
        rim = p.poles[-1]
        groups.append(-1 if any(r.shape == rim.shape and np.allclose(r, rim) for r in starts) else -2)
    count = grid_crossings(grids, skip_self=range(len(bridges), len(grids)), groups=groups)
    for cap, segment, end, group in ((geometry.start_cap, geometry.segments[0], 0, -1),
                                     (geometry.end_cap, geometry.segments[-1], 1, -2)):
        if caps and cap == "planar":
            others = [g for g, label in zip(grids, groups) if label != group]
            boundary = cap_rim([p for p in geometry.patches if p.u_range == segment], end, 4 * cells)
            count += cap_crossings(boundary, others)
    return count



def _is_start_cap(patch, geometry):
    """Whether a ruled cap patch closes its cone's start (its apex row is at the start row's
    centroid: the start section's)."""
    rows = [p.poles[0] for p in geometry.patches if p.u_range == geometry.segments[0]]
    if not rows:
        return False
    centre = np.concatenate(rows).mean(axis=0)
    return bool(np.allclose(patch.poles[0], centre, atol=1e-9 * max(1.0, float(np.abs(centre).max()))))
