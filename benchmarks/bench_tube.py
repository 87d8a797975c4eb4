#!/usr/bin/python3
"""Benchmark: the same tube built by GenCone and by FreeCAD's Part Sweep, in one run.

A circle of radius r is swept along a 3D spine in Frenet mode twice:

* GenCone: ``cone_spec(spine, Part.makeCircle(r), frame="Frenet", tolerance=tol)`` then
  ``build_shape(spec)``;
* Part Sweep: ``Part.BRepOffsetAPI.MakePipeShell`` with ``setFrenetMode(True)``, the circle
  placed at the spine start perpendicular to its tangent, ``build()``, ``makeSolid()``.

Both timed regions start from the spine edge and the radius and end with the solid. The
headline is GenCone's document recompute ("GC rec"): a GeneralizedCone whose inputs are
Part::Feature objects, recomputed as FreeCAD does (reading the inputs, the validity check, the
build, BRepCheck), which is what the user waits for; the build alone ("GC = PS ...", no check
and no guard, as Part Sweep checks nothing) is printed beside it. Part Sweep's own document
recompute ("PS rec default": a Part::Sweep feature, Frenet, Solid, on the same Part::Feature
inputs, touched and recomputed the same way) is timed too, so that the headline can be read
against the same measuring method on both sides.

Measured for every shape (the exact tube is the set of points at distance r from the spine):

* tube error: max | dist(point, spine) - r | over surface samples of every non-planar face,
  the distance found by OCC (``Curve.parameter`` projection clamped to the edge range, then
  ``Curve.value``). Two sample sets: the plain 60x60 (u, v) grid of each face's parameter
  range ("err grid"), and that grid united with the midpoints of every knot span in u and in v
  ("err dense", where interpolating B-splines peak). "err dense" is the one the comparison uses.
* volume error: |V - pi r^2 L| / (pi r^2 L), L the spine length (Pappus/Guldin for a tube,
  exact while r is below the smallest curvature radius). V is OCC's ``shape.Volume`` ("vol
  OCC") and, because OCC's mass properties are an estimate, also a Gauss-Legendre quadrature of
  the divergence theorem over the faces ("vol quad": (1/3) sum of integrals of (x - x0).n dA,
  x0 at the spine start, enough Gauss points per knot span to be exact on polynomial patches,
  at least 2 per span on faces with very many spans).
* lateral area error: |A - 2 pi r L| / (2 pi r L), A the same quadrature of |S_u x S_v|.
* normal error ("normal", radians): the largest angle between a lateral face's normal
  (``Face.normalAt``) and the exact tube's (the unit direction from the nearest spine point), on
  40 x 40 points of each lateral face plus its knot spans' middles, with OCC alone
  (``tests/freecad/seams.py``'s ``tube_normal_error``, the one bench_normals.py uses).

Matching "at an error no larger": Part Sweep's dense tube error e_ps is measured first (its
default tolerances, and two ``setTolerance`` settings that change its result); GenCone's
tolerance is then the largest of e_ps * 2^k (k = 3, 2, ..., -10) whose measured dense tube
error is <= e_ps. GenCone at its default Tolerance 0.001 mm is compared too (at a different
error, for information).

Matching "at an angular error no larger" (Part Sweep's defaults only): Part Sweep's normal error
n_ps and dense tube error e_ps are the targets. GenCone's AngularTolerance is the largest of
n_ps * 2^k (the same ladder) whose normal error is <= n_ps with Tolerance left loose (e_ps * 8,
so that the angle decides); with that AngularTolerance, its Tolerance is then the largest of
e_ps * 2^k whose normal error <= n_ps AND dense tube error <= e_ps ("GC =a PS default", and
"GC rec =a PS default" its document recompute). The distance match above keeps GenCone's
default AngularTolerance (1e-4 rad).

Timing: ``time.perf_counter``, all configurations of a spine timed round-robin in the same
process, best of --reps. Only ratios within one run are meaningful.

Run:  /usr/bin/python3 benchmarks/bench_tube.py [--json out.json] [--reps 5] [--profile] [--stages]

``--stages`` prints where GenCone's build time goes on each spine at the matched tolerance:
cone_spec (FreeCAD edges to core curves, the trajectory's arc-length table, the section),
build_cone (the section's B-splines, frames, adaptive sampling and interpolation of the pole
tracks) and cone_shape (Part surfaces, caps, shell, solid), and within cone_shape the solid
(GenCone orients the shell from its own nets; ``Part.Solid``, which classifies a point against
every face, is timed too for comparison) and, for comparison, what sewing the same faces as
loose copies takes (a round tube is one surface whose faces share their edges: not sewn).

Target (issue 16): GenCone's recompute <= 2x Part Sweep (default tolerances) at an error no
larger, checked on every spine; prints TARGET MET or TARGET MISSED. The comparison at an angular
error no larger (issue 17) has its own summary line and ratios, and says whether it is within the
same 2x, but does not enter the TARGET line. The exit code is 0 unless something crashes.
"""

import argparse
import cProfile
import io
import json
import math
import os
import platform
import pstats
import sys
import time

sys.path.append("/usr/lib/freecad-python3/lib")
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

import numpy as np  # noqa: E402

import FreeCAD  # noqa: E402  (FreeCAD before Part, else Part segfaults)

# FreeCAD's start-up puts the user's Mod folders first on sys.path; this checkout goes first
# again, so a GenCone installed there cannot stand in for the code measured here
while ROOT in sys.path:
    sys.path.remove(ROOT)
sys.path.insert(0, ROOT)

import Part  # noqa: E402

from GenCone.occ import build_shape, cone_spec  # noqa: E402

# the normal error, the volume and the area are measured by the tests' OCC-only judges (no
# GenCone code judges GenCone)
_SEAMS_DIR = os.path.join(ROOT, "tests", "freecad")
if _SEAMS_DIR not in sys.path:
    sys.path.append(_SEAMS_DIR)
import seams  # noqa: E402
from helpers import flux_properties  # noqa: E402

V = FreeCAD.Vector

TARGET_RATIO = 2.0  # the user's recompute (check included) / Part Sweep, issue 16
RADIUS = 2.0
GENCONE_DEFAULT_TOL = 1e-3
GENCONE_DEFAULT_ANG = 1e-4  # GenCone's default AngularTolerance (rad), used when none is passed
# (label, setTolerance(Tol3d, BoundTol, TolAngular) arguments; None = MakePipeShell's defaults 1e-4, 1e-4, 1e-2)
SWEEP_SETTINGS = [
    ("default", None),
    ("loose", (1e-3, 1e-3, 1e-2)),
    ("tight", (1e-6, 1e-6, 1e-4)),
]
QUAD_CAP = 1200  # Gauss nodes per face direction, past which fewer per span are used (>= 2)
LADDER = [2.0 ** k for k in range(3, -11, -1)]


# --------------------------------------------------------------------------- spines


def bspline_spine():
    """A non-planar B-spline through 8 points of a helix-like curve of varying radius."""
    pts = []
    for i in range(8):
        t = i / 7.0 * 2.0 * math.pi * 1.25
        rad = 20.0 + 5.0 * math.sin(0.8 * t)
        pts.append(V(rad * math.cos(t), rad * math.sin(t), 4.0 * t))
    curve = Part.BSplineCurve()
    curve.interpolate(pts)
    return curve.toShape()


def helix_spine():
    """FreeCAD's helix: pitch 15 mm, height 30 mm (2 turns), radius 15 mm."""
    wire = Part.makeHelix(15.0, 30.0, 15.0)
    edges = wire.Edges
    if len(edges) != 1:
        raise RuntimeError("makeHelix gave %d edges, expected 1" % len(edges))
    return edges[0]


SPINES = [
    ("bspline", "B-spline through 8 points of (R(t) cos t, R(t) sin t, 4t), R = 20 + 5 sin 0.8t", bspline_spine),
    ("helix", "Part.makeHelix(pitch=15, height=30, radius=15)", helix_spine),
]


def spine_info(edge, r, samples=2001):
    """Length, curvature range; raises when the Frenet frame is undefined or the tube self-intersects."""
    curve = edge.Curve
    a, b = edge.FirstParameter, edge.LastParameter
    kappa = np.array([curve.curvature(float(u)) for u in np.linspace(a, b, samples)])
    kmin, kmax = float(kappa.min()), float(kappa.max())
    if not kmin > 1e-9:
        raise RuntimeError("the spine has (near) zero curvature (min %.3g): the Frenet frame is undefined" % kmin)
    if 1.0 / kmax <= r:
        raise RuntimeError("the tube radius %g is not below the smallest curvature radius %.4g" % (r, 1.0 / kmax))
    length = float(curve.length(a, b, 1e-12))
    box = edge.BoundBox
    return {
        "length": length,
        "edge_length": float(edge.Length),
        "curvature_min": kmin,
        "curvature_max": kmax,
        "min_curvature_radius": 1.0 / kmax,
        "bbox": [box.XLength, box.YLength, box.ZLength],
        "curve_type": curve.TypeId,
        "degree": getattr(curve, "Degree", None),
        "poles": getattr(curve, "NbPoles", None),
        "multiplicities": list(curve.getMultiplicities()) if hasattr(curve, "getMultiplicities") else None,
        "continuity": getattr(curve, "Continuity", None),
    }


# --------------------------------------------------------------------------- builders


def _angular(ang):
    """cone_spec / make_cone keyword for an AngularTolerance (None: GenCone's default)."""
    return {} if ang is None else {"angular_tolerance": ang}


def build_gencone(spine, r, tol, ang=None):
    """The build alone (like Part Sweep, which checks nothing); ``ang``: AngularTolerance (None: default)."""
    spec = cone_spec(spine, Part.makeCircle(r), frame="Frenet", tolerance=tol, **_angular(ang))
    shape, geometry = build_shape(spec, check=False, guard=False)
    return shape, geometry


_DOCUMENTS = []


def gencone_recompute(spine, r, tol, ang=None):
    """What the user gets: a GeneralizedCone in a document whose trajectory and section are
    Part::Feature objects, recomputed as FreeCAD recomputes it (``touch`` then
    ``doc.recompute()``: reading the inputs, the validity check, the build, BRepCheck and the
    shape stored in the object). Returns the callable to time."""
    import GenCone

    doc = FreeCAD.newDocument("BenchTube%d" % len(_DOCUMENTS))
    _DOCUMENTS.append(doc)
    spine_obj = doc.addObject("Part::Feature", "Spine")
    spine_obj.Shape = spine
    circle = doc.addObject("Part::Feature", "Circle")
    circle.Shape = Part.Wire(Part.makeCircle(r))
    cone = GenCone.make_cone(spine_obj, circle, frame="Frenet", tolerance=tol, doc=doc, **_angular(ang))

    def run():
        cone.touch()
        doc.recompute()
        if cone.Status != "OK":
            raise RuntimeError(cone.Status)
        return cone.Shape, None

    return run


def sweep_recompute(spine, r):
    """Part Sweep as the user runs it: a Part::Sweep feature (Frenet, Solid, MakePipeShell's default
    tolerances) on Part::Feature inputs, recomputed as ``gencone_recompute`` recomputes GenCone's
    feature. Returns the callable to time."""
    doc = FreeCAD.newDocument("BenchSweep%d" % len(_DOCUMENTS))
    _DOCUMENTS.append(doc)
    spine_obj = doc.addObject("Part::Feature", "Spine")
    spine_obj.Shape = spine
    curve = spine.Curve
    u0 = spine.FirstParameter
    circle = doc.addObject("Part::Feature", "Circle")
    circle.Shape = Part.Wire(Part.makeCircle(r, curve.value(u0), curve.tangent(u0)[0]))
    sweep = doc.addObject("Part::Sweep", "Sweep")
    sweep.Sections = [circle]
    sweep.Spine = (spine_obj, ["Edge1"])
    sweep.Solid = True
    sweep.Frenet = True

    def run():
        sweep.touch()
        doc.recompute()
        if sweep.Shape.isNull():
            raise RuntimeError("Part::Sweep failed")
        return sweep.Shape

    return run


def build_sweep(spine, r, tols=None):
    curve = spine.Curve
    u0 = spine.FirstParameter
    circle = Part.makeCircle(r, curve.value(u0), curve.tangent(u0)[0])
    ps = Part.BRepOffsetAPI.MakePipeShell(Part.Wire(spine))
    ps.setFrenetMode(True)
    if tols is not None:
        ps.setTolerance(*tols)
    ps.add(Part.Wire(circle))
    ps.build()
    ps.makeSolid()
    return ps.shape()


# --------------------------------------------------------------------------- measures


def is_plane(face):
    return isinstance(face.Surface, Part.Plane)


def span_midpoints(knots, lo, hi):
    k = np.asarray(knots, dtype=float)
    k = k[(k >= lo - 1e-12) & (k <= hi + 1e-12)]
    return 0.5 * (k[:-1] + k[1:]) if len(k) > 1 else np.array([])


def face_knots(surface, direction):
    getter = getattr(surface, "getUKnots" if direction == "u" else "getVKnots", None)
    return getter() if getter else []


def tube_error(shape, spine, r, grid=60):
    """(err on the grid x grid samples, err on grid + knot-span midpoints, points checked)."""
    curve = spine.Curve
    a, b = spine.FirstParameter, spine.LastParameter

    def dev(p):
        t = min(max(curve.parameter(p), a), b)
        return abs((p - curve.value(t)).Length - r)

    err_grid = err_dense = 0.0
    count = 0
    for face in shape.Faces:
        if is_plane(face):
            continue
        s = face.Surface
        u0, u1, v0, v1 = face.ParameterRange
        ug, vg = np.linspace(u0, u1, grid), np.linspace(v0, v1, grid)
        us = np.union1d(ug, span_midpoints(face_knots(s, "u"), u0, u1))
        vs = np.union1d(vg, span_midpoints(face_knots(s, "v"), v0, v1))
        on_u, on_v = np.isin(us, ug), np.isin(vs, vg)
        for i, u in enumerate(us):
            for j, v in enumerate(vs):
                d = dev(s.value(float(u), float(v)))
                count += 1
                if d > err_dense:
                    err_dense = d
                if on_u[i] and on_v[j] and d > err_grid:
                    err_grid = d
    return err_grid, err_dense, count


def measure(shape, spine, r, length, grid, quad=True):
    info = {
        "valid": bool(shape.isValid()),
        "type": shape.ShapeType,
        "faces": len(shape.Faces),
    }
    eg, ed, count = tube_error(shape, spine, r, grid)
    info.update(err_grid=eg, err_dense=ed, err_points=count)
    info["normal_err"] = seams.tube_normal_error(shape, spine)
    v_exact = math.pi * r * r * length
    a_exact = 2.0 * math.pi * r * length
    info["volume_occ"] = float(shape.Volume)
    info["vol_err_occ"] = abs(shape.Volume - v_exact) / v_exact
    if quad:
        vq, aq = flux_properties(shape, cap=QUAD_CAP, origin=spine.valueAt(spine.FirstParameter))
        vq = abs(vq)
        info.update(volume_quad=vq, vol_err_quad=abs(vq - v_exact) / v_exact, lateral_area_quad=aq,
                    area_err_quad=abs(aq - a_exact) / a_exact)
        info["lateral_area_occ"] = float(sum(f.Area for f in shape.Faces if not is_plane(f)))
        info["area_err_occ"] = abs(info["lateral_area_occ"] - a_exact) / a_exact
    surfaces = [f.Surface for f in shape.Faces if not is_plane(f)]
    info["surfaces"] = [
        {"type": type(s).__name__, "poles": [getattr(s, "NbUPoles", None), getattr(s, "NbVPoles", None)],
         "degree": [getattr(s, "UDegree", None), getattr(s, "VDegree", None)]}
        for s in surfaces
    ]
    return info


def gencone_stats(geometry):
    return {
        "samples": geometry.samples,
        "section_samples": geometry.section_samples,
        "error_bound": geometry.error_bound,
    }


# --------------------------------------------------------------------------- one spine


def timed(fn, reps):
    """Callables timed round-robin: best time of each over ``reps`` rounds (after one warm-up)."""
    for f in fn.values():
        f()
    best = {k: float("inf") for k in fn}
    for _ in range(reps):
        for k, f in fn.items():
            t0 = time.perf_counter()
            f()
            best[k] = min(best[k], time.perf_counter() - t0)
    return best


def match_gencone(spine, r, target, grid):
    """Largest tolerance of the ladder target * 2^k whose GenCone tube error is <= target."""
    tried = []
    for factor in LADDER:
        tol = target * factor
        try:
            shape, geometry = build_gencone(spine, r, tol)
        except Exception as err:  # e.g. InputError: too many samples for this tolerance
            tried.append({"tolerance": tol, "error": "%s: %s" % (type(err).__name__, err)})
            break
        eg, ed, _ = tube_error(shape, spine, r, grid)
        tried.append({"tolerance": tol, "err_dense": ed, "err_grid": eg})
        if ed <= target:
            return tol, tried
    return None, tried


def match_gencone_angular(spine, r, dist_target, normal_target, grid):
    """(Tolerance, AngularTolerance, ladder): the largest AngularTolerance normal_target * 2^k whose
    normal error is <= normal_target at a loose Tolerance (dist_target * 2^3), then with it the
    largest Tolerance dist_target * 2^k whose normal error <= normal_target and dense tube error
    <= dist_target; (None, None, ladder) when the ladder runs out or a build fails."""
    tried = []
    cache = {}

    def attempt(tol, ang, distance):
        try:
            shape = cache.get((tol, ang)) or build_gencone(spine, r, tol, ang)[0]
        except Exception as err:  # e.g. InputError: too many samples for this tolerance
            tried.append({"tolerance": tol, "angular_tolerance": ang, "error": "%s: %s" % (type(err).__name__, err)})
            return None
        cache[(tol, ang)] = shape
        step = {"tolerance": tol, "angular_tolerance": ang, "normal_err": seams.tube_normal_error(shape, spine)}
        ok = step["normal_err"] <= normal_target
        if distance:
            eg, ed, _ = tube_error(shape, spine, r, grid)
            step.update(err_dense=ed, err_grid=eg)
            ok = ok and ed <= dist_target
        tried.append(step)
        return ok

    loose = dist_target * LADDER[0]
    ang = None
    for factor in LADDER:
        ok = attempt(loose, normal_target * factor, False)
        if ok is None:
            return None, None, tried
        if ok:
            ang = normal_target * factor
            break
    if ang is None:
        return None, None, tried
    for factor in LADDER:
        ok = attempt(dist_target * factor, ang, True)
        if ok is None:
            break
        if ok:
            return dist_target * factor, ang, tried
    return None, None, tried


def ladder_text(tried):
    """One ladder's steps: tol[/ang] -> dense error and/or normal error (or the failure)."""
    out = []
    for t in tried:
        head = "%.3g" % t["tolerance"]
        if "angular_tolerance" in t:
            head += "/%.3g" % t["angular_tolerance"]
        if "error" in t:
            out.append("%s -> FAILED: %s" % (head, t["error"]))
            continue
        vals = []
        if "err_dense" in t:
            vals.append("%.2e mm" % t["err_dense"])
        if "normal_err" in t:
            vals.append("%.2e rad" % t["normal_err"])
        out.append("%s -> %s" % (head, " ".join(vals)))
    return ", ".join(out)


def run_spine(name, label, make, args, log):
    spine = make()
    r = RADIUS
    info = spine_info(spine, r)
    length = info["length"]
    log("")
    log("=" * 120)
    log("Spine %r: %s" % (name, label))
    log("  %s degree %s, %s poles, knot multiplicities %s (%s); L = %.6f mm; bbox %.1f x %.1f x %.1f mm"
        % (info["curve_type"], info["degree"], info["poles"], info["multiplicities"], info["continuity"], length,
           *info["bbox"]))
    log("  curvature %.4g .. %.4g /mm (never zero: Frenet defined); min curvature radius %.3f mm > r = %g mm"
        % (info["curvature_min"], info["curvature_max"], info["min_curvature_radius"], r))
    log("  exact tube: V = pi r^2 L = %.6f mm^3, lateral A = 2 pi r L = %.6f mm^2"
        % (math.pi * r * r * length, 2 * math.pi * r * length))

    configs = {}  # key -> builder, setting, tolerance, build callable
    results = {}
    notes = []
    for sname, tols in SWEEP_SETTINGS:
        key = "PS " + sname
        shape = build_sweep(spine, r, tols)
        results[key] = measure(shape, spine, r, length, args.grid)
        configs[key] = {"builder": "PartSweep", "setting": sname, "tolerance": list(tols or (1e-4, 1e-4, 1e-2)),
                        "build": (lambda t=tols: build_sweep(spine, r, t))}
    sweep_feature = sweep_recompute(spine, r)
    results["PS rec default"] = measure(sweep_feature(), spine, r, length, args.grid)
    configs["PS rec default"] = {"builder": "PartSweep", "setting": "default, a Part::Sweep feature recomputed in "
                                 "a document", "tolerance": [1e-4, 1e-4, 1e-2], "build": sweep_feature}

    def add_gencone(key, setting, tol, tried=None, ang=None):
        shape, geometry = build_gencone(spine, r, tol, ang)
        m = measure(shape, spine, r, length, args.grid)
        m.update(gencone_stats(geometry))
        if tried is not None:
            m["ladder"] = tried
        configs[key] = {"builder": "GenCone", "setting": setting, "tolerance": tol,
                        "build": (lambda t=tol, a=ang: build_gencone(spine, r, t, a))}
        if ang is not None:
            configs[key]["angular_tolerance"] = ang
        results[key] = m

    add_gencone("GC default", "GenCone default Tolerance", GENCONE_DEFAULT_TOL)
    configs["GC recompute"] = {"builder": "GenCone", "setting": "default Tolerance, a document recompute "
                               "(validity check, build, BRepCheck)", "tolerance": GENCONE_DEFAULT_TOL,
                               "build": gencone_recompute(spine, r, GENCONE_DEFAULT_TOL)}
    results["GC recompute"] = dict(results["GC default"])
    matched = {}
    unmatched = {}
    for sname, _ in SWEEP_SETTINGS:
        target = results["PS " + sname]["err_dense"]
        tol, tried = match_gencone(spine, r, target, args.grid)
        if tol is None:
            unmatched[sname] = tried
            continue
        key = "GC = PS " + sname
        add_gencone(key, "tolerance matched to PS " + sname, tol, tried)
        matched[sname] = key
        configs["GC rec = PS " + sname] = {"builder": "GenCone", "setting": "tolerance matched to PS %s, a document "
                                           "recompute" % sname, "tolerance": tol,
                                           "build": gencone_recompute(spine, r, tol)}
        results["GC rec = PS " + sname] = dict(results[key])
    # at an angular error no larger (and a distance no larger): Part Sweep's defaults
    ang_target = results["PS default"]["normal_err"]
    tol_a, ang_a, tried_a = match_gencone_angular(spine, r, results["PS default"]["err_dense"], ang_target, args.grid)
    if tol_a is None:
        msg = "  no GenCone AngularTolerance/Tolerance reaches PS default's normal error %.2e rad and error %.2e mm; " \
              "ladder: %s" % (ang_target, results["PS default"]["err_dense"], ladder_text(tried_a))
        unmatched_angular = tried_a
        notes.append(msg.strip())
    else:
        unmatched_angular = None
        add_gencone("GC =a PS default", "AngularTolerance and Tolerance matched to PS default's normal and distance "
                    "errors", tol_a, tried_a, ang_a)
        configs["GC rec =a PS default"] = {"builder": "GenCone", "setting": "AngularTolerance and Tolerance matched "
                                           "to PS default, a document recompute", "tolerance": tol_a,
                                           "angular_tolerance": ang_a,
                                           "build": gencone_recompute(spine, r, tol_a, ang_a)}
        results["GC rec =a PS default"] = dict(results["GC =a PS default"])

    times = timed({k: c["build"] for k, c in configs.items()}, args.reps)
    for k in configs:
        results[k]["time"] = times[k]

    log("")
    log("PS = Part Sweep: default = MakePipeShell defaults (Tol3d 1e-4, BoundTol 1e-4, TolAngular 1e-2), "
        "loose = setTolerance(1e-3, 1e-3, 1e-2), tight = setTolerance(1e-6, 1e-6, 1e-4)")
    log("GC = GenCone: default = Tolerance 1e-3 mm; 'GC = PS x' = the build alone at the largest tolerance whose "
        "dense error <= PS x's; 'GC rec ...' = the same cone recomputed in a document as FreeCAD does it (reading "
        "the inputs, the validity check, the build, BRepCheck): what the user waits for, the headline; "
        "'GC =a PS default' = AngularTolerance and Tolerance matched so that both the normal error and the dense "
        "error are <= PS default's")
    log("normal: the largest angle (rad) between the lateral faces' normals and the exact tube's (OCC alone); "
        "angTol: GenCone's AngularTolerance (Part Sweep: its TolAngular)")
    head = "%-20s %9s %9s %9s %9s %9s %9s %9s %9s %9s %9s %9s %5s  %s" % (
        "config", "tolerance", "angTol", "time ms", "err grid", "err dense", "normal", "GC bound", "volErrOCC",
        "volErrQuad", "areaErrQ", "areaErrOCC", "solid", "lateral surface (poles, degrees)")
    log(head)
    log("-" * len(head))
    for k, c in configs.items():
        m = results[k]
        tol = c["tolerance"]
        tol_s = "%.3g" % tol if not isinstance(tol, list) else "%.0e" % tol[0]
        surf = ", ".join("%s %sx%s d%s,%s" % (s["type"].replace("Surface", ""), s["poles"][0], s["poles"][1],
                                             s["degree"][0], s["degree"][1]) for s in m["surfaces"])
        bound = "%.2e" % m["error_bound"] if "error_bound" in m else "-"
        if isinstance(tol, list):
            ang_s = "%.0e" % tol[2]
        else:
            ang_s = "%.3g" % c.get("angular_tolerance", GENCONE_DEFAULT_ANG)
        log("%-20s %9s %9s %9.2f %9.2e %9.2e %9.2e %9s %9.2e %9.2e %9.2e %9.2e %5s  %s" % (
            k, tol_s, ang_s, 1000 * m["time"], m["err_grid"], m["err_dense"], m["normal_err"], bound, m["vol_err_occ"],
            m["vol_err_quad"], m["area_err_quad"], m["area_err_occ"],
            "yes" if m["valid"] and m["type"] == "Solid" else "NO", surf))
    for k, m in results.items():
        if "samples" in m:
            line = "  %s: %d profile samples x %d section poles" % (k, m["samples"], m["section_samples"])
            if "ladder" in m and k.endswith("=a PS default"):
                line += "; ladder (tol/angTol -> err dense, normal): " + ladder_text(m["ladder"])
            elif "ladder" in m:
                line += "; tolerance ladder (tol -> err dense): " + ", ".join(
                    "%.3g -> %.2e" % (t["tolerance"], t["err_dense"]) for t in m["ladder"])
            log(line)
    for sname, tried in unmatched.items():
        steps = ", ".join("%.3g -> %s" % (t["tolerance"], ("%.2e" % t["err_dense"]) if "err_dense" in t else
                                            "FAILED: " + t["error"]) for t in tried)
        msg = "  no GenCone tolerance reaches PS %s's error %.2e; ladder: %s" % (
            sname, results["PS " + sname]["err_dense"], steps)
        log(msg)
        notes.append(msg.strip())
    if unmatched_angular is not None:
        log("  " + notes[-1])

    log("")
    comparisons = [("GC rec = PS " + s, "PS " + s) for s, _ in SWEEP_SETTINGS if s in matched]
    comparisons += [(matched[s], "PS " + s) for s, _ in SWEEP_SETTINGS if s in matched]
    if unmatched_angular is None:
        comparisons += [("GC rec =a PS default", "PS default"), ("GC =a PS default", "PS default")]
    comparisons += [("GC recompute", "PS default"), ("GC default", "PS default")]
    if "default" in matched:
        comparisons += [("GC rec = PS default", "PS rec default")]
    comp_out = []
    log("%-20s vs %-12s %10s %12s %12s  %-23s %12s %12s  %s" % (
        "GenCone", "Part Sweep", "time ratio", "err GenCone", "err Sweep", "GenCone error no larger",
        "normal GC", "normal PS", "normal no larger"))
    for gk, sk in comparisons:
        g, s = results[gk], results[sk]
        ratio = g["time"] / s["time"]
        ok_err = g["err_dense"] <= s["err_dense"]
        ok_normal = g["normal_err"] <= s["normal_err"]
        log("%-20s vs %-12s %9.2fx %12.2e %12.2e  %-23s %12.2e %12.2e  %s" % (
            gk, sk, ratio, g["err_dense"], s["err_dense"], "yes" if ok_err else "no", g["normal_err"],
            s["normal_err"], "yes" if ok_normal else "no"))
        comp_out.append({"gencone": gk, "sweep": sk, "ratio": ratio, "err_gencone": g["err_dense"],
                         "err_sweep": s["err_dense"], "error_no_larger": ok_err, "normal_gencone": g["normal_err"],
                         "normal_sweep": s["normal_err"], "normal_no_larger": ok_normal})
    primary = next((c for c in comp_out if c["gencone"] == "GC rec = PS default" and c["sweep"] == "PS default"),
                   None)
    feature = next((c for c in comp_out if c["sweep"] == "PS rec default"), None)
    build = next((c for c in comp_out if c["gencone"] == "GC = PS default"), None)
    met = bool(primary and primary["ratio"] <= TARGET_RATIO and primary["error_no_larger"])
    log("Spine %r: GenCone's recompute / Part Sweep (default tolerances) at an error no larger = %s -> %s (target "
        "<= %gx); the build alone %s; against Part::Sweep's own document recompute %s"
        % (name, "%.2fx" % primary["ratio"] if primary else "n/a (no matching tolerance)", "met" if met else "missed",
           TARGET_RATIO, "%.2fx" % build["ratio"] if build else "n/a",
           "%.2fx" % feature["ratio"] if feature else "n/a"))
    primary_a = next((c for c in comp_out if c["gencone"] == "GC rec =a PS default"), None)
    build_a = next((c for c in comp_out if c["gencone"] == "GC =a PS default"), None)
    within_a = bool(primary_a and primary_a["ratio"] <= TARGET_RATIO and primary_a["error_no_larger"]
                    and primary_a["normal_no_larger"])
    log("Spine %r: GenCone's recompute / Part Sweep (default tolerances) at an angular error no larger (and an error "
        "no larger) = %s (within %gx: %s); the build alone %s; normal error GenCone %s, Part Sweep %.2e rad"
        % (name, "%.2fx" % primary_a["ratio"] if primary_a else "n/a (no matching tolerances)", TARGET_RATIO,
           "yes" if within_a else "no", "%.2fx" % build_a["ratio"] if build_a else "n/a",
           "%.2e" % primary_a["normal_gencone"] if primary_a else "n/a", ang_target))

    clean = {k: {kk: vv for kk, vv in v.items() if kk != "build"} for k, v in configs.items()}
    return {
        "name": name,
        "label": label,
        "spine": info,
        "radius": r,
        "configs": {k: {**clean[k], **results[k]} for k in configs},
        "comparisons": comp_out,
        "unmatched": unmatched,
        "unmatched_angular": unmatched_angular,
        "notes": notes,
        "primary_ratio": primary["ratio"] if primary else None,
        "build_ratio": build["ratio"] if build else None,
        "feature_ratio": feature["ratio"] if feature else None,
        "target_met": met,
        "angular_ratio": primary_a["ratio"] if primary_a else None,
        "angular_build_ratio": build_a["ratio"] if build_a else None,
        "angular_within_target": within_a,
        "normal_err_sweep_default": ang_target,
        "normal_err_gencone_angular": primary_a["normal_gencone"] if primary_a else None,
        "angular_matched": {"tolerance": tol_a, "angular_tolerance": ang_a},
        "_spine_edge": spine,
        "_matched_tol": configs[matched["default"]]["tolerance"] if "default" in matched else None,
    }


def profile_gencone(spine, r, tol, reps, log, top=25):
    build_gencone(spine, r, tol)
    prof = cProfile.Profile()
    prof.enable()
    for _ in range(reps):
        build_gencone(spine, r, tol)
    prof.disable()
    for order, count in (("cumulative", top), ("tottime", 15)):
        out = io.StringIO()
        stats = pstats.Stats(prof, stream=out)
        stats.sort_stats(order).print_stats(count)
        text = out.getvalue().replace(ROOT + os.sep, "")
        log("")
        log("cProfile of %d GenCone builds (B-spline spine, Tolerance %.3g), sorted by %s:" % (reps, tol, order))
        log("\n".join(line for line in text.splitlines() if line.strip()))


def stage_times(spine, r, tol, reps, log):
    """Best-of-``reps`` times of the stages of one GenCone build (see ``--stages``)."""
    from GenCone.core.cone import build_cone
    from GenCone.occ.build import cone_shape, oriented_solid

    def best(fn):
        out, value = float("inf"), None
        for _ in range(reps):
            t = time.perf_counter()
            value = fn()
            out = min(out, time.perf_counter() - t)
        return out, value

    circle = Part.makeCircle(r)
    t_spec, spec = best(lambda: cone_spec(spine, circle, frame="Frenet", tolerance=tol))
    t_cone, geometry = best(lambda: build_cone(spec))
    t_shape, shape = best(lambda: cone_shape(geometry))
    faces = [f.copy() for f in shape.Faces]  # copies share no edges: loose faces, as before sewing

    def sew():
        compound = Part.Compound(faces)
        compound.sewShape()
        return compound.Shells[0]

    t_sew, shell = best(sew)
    t_solid, _ = best(lambda: oriented_solid(shell, geometry))
    t_classify, _ = best(lambda: Part.Solid(shell))
    total = t_spec + t_cone + t_shape
    log("  stages at Tolerance %.3g (%d faces): cone_spec %.1f ms, build_cone %.1f ms, cone_shape %.1f ms "
        "(solid %.2f; sewing the same faces loose would take %.1f, where a single surface's faces share their "
        "edges instead; Part.Solid, which GenCone no longer calls, %.1f); total %.1f ms "
        "(the ratios are in the table above, timed round-robin)"
        % (tol, len(faces), 1e3 * t_spec, 1e3 * t_cone, 1e3 * t_shape, 1e3 * t_solid, 1e3 * t_sew, 1e3 * t_classify,
           1e3 * total))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", help="write a JSON summary to this path")
    parser.add_argument("--reps", type=int, default=5, help="timing repetitions (best of)")
    parser.add_argument("--grid", type=int, default=60, help="(u, v) samples per face direction for the tube error")
    parser.add_argument("--profile", action="store_true", help="cProfile GenCone on the B-spline spine at the matched tolerance")
    parser.add_argument("--stages", action="store_true", help="time GenCone's build stages on each spine")
    args = parser.parse_args(argv)

    lines = []

    def log(text=""):
        print(text, flush=True)
        lines.append(text)

    log("GenCone vs Part Sweep (MakePipeShell, Frenet): circle r = %g mm swept along 3D spines" % RADIUS)
    log("FreeCAD %s, OCC %s, numpy %s, Python %s, %s, %s cores" % (
        ".".join(FreeCAD.Version()[:3]), getattr(Part, "OCC_VERSION", "?"), np.__version__, platform.python_version(),
        platform.machine(), os.cpu_count()))
    log("time: best of %d, round-robin in one process; tube err: max |dist(p, spine) - r| (OCC projection);"
        % args.reps)
    log("err grid: %dx%d (u,v) grid per lateral face; err dense: grid + knot-span midpoints (used for matching)" % (args.grid, args.grid))
    log("volErr: |V - pi r^2 L| / (pi r^2 L), V by OCC (volErrOCC) or by Gauss quadrature (volErrQuad); "
        "areaErrQ: lateral area vs 2 pi r L")

    spines = [run_spine(name, label, make, args, log) for name, label, make in SPINES]

    log("")
    log("=" * 118)
    log("Summary (GenCone's document recompute / Part Sweep, at Part Sweep's default tolerances, GenCone's error no "
        "larger; the build alone beside it):")
    for s in spines:
        log("  %-8s recompute %s  %s   (build alone %s; recompute / Part::Sweep's own recompute %s)" % (
            s["name"], "%.2fx" % s["primary_ratio"] if s["primary_ratio"] else "n/a",
            "met" if s["target_met"] else "missed", "%.2fx" % s["build_ratio"] if s["build_ratio"] else "n/a",
            "%.2fx" % s["feature_ratio"] if s["feature_ratio"] else "n/a"))
    overall = all(s["target_met"] for s in spines)
    log("TARGET MET" if overall else "TARGET MISSED")
    log("Summary at an angular error no larger (GenCone's AngularTolerance and Tolerance chosen so that its normal "
        "error and its error are both <= Part Sweep's default; the build alone beside it):")
    for s in spines:
        m = s["angular_matched"]
        log("  %-8s recompute %s  (build alone %s)   AngularTolerance %s, Tolerance %s; normal error GenCone %s, "
            "Part Sweep %.2e rad" % (
                s["name"], "%.2fx" % s["angular_ratio"] if s["angular_ratio"] else "n/a",
                "%.2fx" % s["angular_build_ratio"] if s["angular_build_ratio"] else "n/a",
                "%.3g" % m["angular_tolerance"] if m["angular_tolerance"] else "-",
                "%.3g" % m["tolerance"] if m["tolerance"] else "-",
                "%.2e" % s["normal_err_gencone_angular"] if s["normal_err_gencone_angular"] is not None else "n/a",
                s["normal_err_sweep_default"]))

    if args.stages:
        log("")
        log("GenCone's build stages (best of %d):" % max(args.reps, 5))
        for s in spines:
            if s["_matched_tol"] is not None:
                log("%s:" % s["name"])
                stage_times(s["_spine_edge"], RADIUS, s["_matched_tol"], max(args.reps, 5), log)

    if args.profile:
        s = spines[0]
        if s["_matched_tol"] is not None:
            profile_gencone(s["_spine_edge"], RADIUS, s["_matched_tol"], args.reps, log)

    if args.json:
        summary = {
            "target_ratio": TARGET_RATIO,
            "target_met": overall,
            "reps": args.reps,
            "grid": args.grid,
            "versions": {"freecad": FreeCAD.Version()[:4], "occ": getattr(Part, "OCC_VERSION", None),
                         "numpy": np.__version__, "python": platform.python_version()},
            "spines": [{k: v for k, v in s.items() if not k.startswith("_")} for s in spines],
        }
        with open(args.json, "w") as fh:
            json.dump(summary, fh, indent=2, default=float)
        log("JSON summary written to %s" % args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
