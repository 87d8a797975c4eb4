"""Random generalized cones for fuzzing the validity check (seeded, reproducible).

``case(seed)`` returns make_cone-style keyword inputs (Part shapes and numbers) drawn from
trajectories (lines, arcs, helices, B-splines, polylines), sections (circles, ellipses,
rectangles, polygons, stars, off-centre circles), profiles (constant, points), twists and frame
modes, sized so that a good share of them fold or overlap. ``classify(inputs)`` runs the
check, then builds the cone without the check and without the final guard and asks the
independent judge (fuzz_judge.py) whether that solid is valid.
"""

import math

import numpy as np

import FreeCAD
import Part

from fuzz_judge import judge
from GenCone.core.errors import GenConeError
from GenCone.core.validity import check_spec
from GenCone.occ import build_shape, cone_spec

V = FreeCAD.Vector


def _trajectory(rng):
    kind = rng.choice(["line", "arc", "helix", "bspline", "polyline"], p=[0.1, 0.25, 0.25, 0.25, 0.15])
    if kind == "line":
        d = rng.normal(size=3)
        return kind, Part.makeLine(V(0, 0, 0), V(*(d / np.linalg.norm(d) * rng.uniform(20, 120))))
    if kind == "arc":
        r = rng.uniform(4, 60)
        angle = rng.uniform(0.5, 5.5)
        axis = rng.normal(size=3)
        circle = Part.Circle(V(0, 0, 0), V(*axis), r)
        return kind, Part.Edge(Part.ArcOfCircle(circle, 0.0, angle))
    if kind == "helix":
        pitch = rng.uniform(3, 25)
        radius = rng.uniform(4, 30)
        height = pitch * rng.uniform(0.5, 3.0)
        return kind, Part.makeHelix(pitch, height, radius).Edges[0]
    if kind == "bspline":
        n = int(rng.integers(4, 8))
        size = rng.uniform(20, 100)
        pts = [V(*p) for p in np.cumsum(rng.uniform(-1, 1, (n, 3)) * size / 2 + [0, 0, size / 3], axis=0)]
        curve = Part.BSplineCurve()
        curve.interpolate(pts)
        return kind, curve.toShape()
    n = int(rng.integers(3, 6))
    size = rng.uniform(20, 100)
    pts = [V(0, 0, 0)]
    for _ in range(n - 1):
        pts.append(pts[-1] + V(*(rng.uniform(-1, 1, 3) * size / 2 + [0, 0, size / 4])))
    return kind, Part.makePolygon(pts)


def _section(rng):
    kind = rng.choice(["circle", "ellipse", "rectangle", "polygon", "star", "offset"])
    size = rng.uniform(1, 14)
    if kind == "circle":
        return kind, Part.Wire(Part.makeCircle(size))
    if kind == "ellipse":
        return kind, Part.Wire(Part.Ellipse(V(0, 0, 0), size, size * rng.uniform(0.2, 0.9)).toShape())
    if kind == "offset":
        c = V(*(rng.uniform(-1, 1, 2) * size * 1.2), 0)
        return kind, Part.Wire(Part.makeCircle(size * rng.uniform(0.3, 0.8), c))
    if kind == "rectangle":
        w, h = size, size * rng.uniform(0.2, 1.0)
        pts = [V(-w, -h, 0), V(w, -h, 0), V(w, h, 0), V(-w, h, 0)]
        return kind, Part.makePolygon(pts + pts[:1])
    k = int(rng.integers(3, 7))
    pts = []
    for i in range(k * (2 if kind == "star" else 1)):
        r = size if (kind == "polygon" or i % 2 == 0) else size * 0.45
        a = 2 * math.pi * i / (k * (2 if kind == "star" else 1))
        pts.append(V(r * math.cos(a), r * math.sin(a), 0))
    return kind, Part.makePolygon(pts + pts[:1])


def case(seed):
    """(description, make_cone-style inputs) of case ``seed``."""
    rng = np.random.default_rng(seed)
    tkind, trajectory = _trajectory(rng)
    skind, section = _section(rng)
    inputs = dict(trajectory=trajectory, section=section)
    pkind = rng.choice(["none", "constant", "points"], p=[0.4, 0.2, 0.4])
    if pkind == "constant":
        inputs["profile"] = float(rng.uniform(0.3, 2.0))
    elif pkind == "points":
        n = int(rng.integers(2, 5))
        xs = np.r_[0.0, np.sort(rng.uniform(0.05, 0.95, n - 2)), 1.0]
        ys = rng.uniform(0.2, 1.8, n)
        if rng.random() < 0.2:
            ys[-1] = 0.0
        inputs["profile"] = [(float(x), float(y)) for x, y in zip(xs, ys)]
    if rng.random() < 0.4:
        inputs["twist"] = float(rng.uniform(-360, 360))
    inputs["frame"] = str(rng.choice(["Frenet", "RotationMinimizing", "UpVector"], p=[0.5, 0.35, 0.15]))
    return "%s/%s/%s%s/%s" % (tkind, skind, pkind, "/twist" if "twist" in inputs else "", inputs["frame"]), inputs


def classify(inputs):
    """(outcome, findings, verdict) of one case; ``verdict`` is the judge's
    (:func:`fuzz_judge.judge`, on the solid built without GenCone's check and guard), or None
    when nothing was built. Outcomes:

    * "input": cone_spec or the check's input rules refuse the inputs (range, planarity...);
    * "passed": the check passed and the judge finds the solid valid; "passed-by-mesh" when the
      judge's mesh decided alone (OCC's boolean check gave up, or found faces running into
      themselves that the mesh finds sound);
    * "missed": the check passed but the judge finds the solid invalid (must never happen);
    * "build-refused": the check passed and the build itself stops with a GenConeError (a
      clear error, no solid handed out);
    * "rejected-invalid": the check refused it, and the unchecked solid is not valid either
      (or cannot be built);
    * "rejected-valid": the check refused a solid the judge finds valid (its conservativeness).
    """
    try:
        spec = cone_spec(**inputs)
    except GenConeError:
        return "input", [], None
    findings = check_spec(spec)
    errors = [f for f in findings if f.severity == "error"]
    if errors and errors[0].rule == "input":
        return "input", errors, None
    try:
        shape, _ = build_shape(spec, check=False, guard=False)
    except GenConeError:
        verdict = None
        outcome = "unbuildable"
    else:
        verdict = judge(shape, spec.tolerance)
        outcome = verdict.outcome
    if errors:
        return ("rejected-valid" if outcome.startswith("valid") else "rejected-invalid"), errors, verdict
    return {"valid": "passed", "valid-by-mesh": "passed-by-mesh", "invalid": "missed",
            "unbuildable": "build-refused"}[outcome], findings, verdict
