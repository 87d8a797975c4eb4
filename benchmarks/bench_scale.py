#!/usr/bin/python3
"""Benchmark: how the cost of a recompute grows with the size of the cone, beside Part Sweep.

Rows (each a circle r = 2 mm swept in Frenet mode unless said):

* helices of 2, 4, 8, 16, 32, 64 and 128 turns (``Part.makeHelix(pitch 12, height 12 n,
  radius 20)``, one edge as FreeCAD makes it);
* a long profiled cone: a circle r = 3 along a 3D B-spline through 41 points 5 mm apart with a
  profile of 12 points between 0.5 and 1.3;
* imported paths (issue 22): a circle r = 1.5 along a cubic B-spline interpolated through n
  points 1 mm apart in x with a gentle 3D wave (y = 2 sin 0.05 x, z = 1.5 (cos 0.031 x - 1)), as
  a path read from a measurement or a DXF: a knot per mm; n = 200, 1000 and 10 000 (--paths).
  Their rows print the peak memory of the process after them too (the 10 000-point row: below
  1 GB wanted) and are timed once when n >= 10 000 (Part Sweep takes seconds there).

For each: Part Sweep (``MakePipeShell``, Frenet, ``makeSolid``), GenCone's document recompute
(a GeneralizedCone on Part::Feature inputs, ``touch`` + ``doc.recompute()``: reading the inputs,
the validity check, the build, BRepCheck), and apart the build alone and the check alone; the
lateral face counts, and each solid's ``Shape.Volume`` against the exact one (Pappus: pi r^2 L
for the helices; for the profiled cone GenCone's own Gauss quadrature of the profile, pi r^2 L
times the integral of y^2 dx, is not used: its OCC volume is printed against Part Sweep's,
which has no profile and so is not comparable, and left out).

Timing: best of --reps, each configuration in turn, in one process; only ratios are meant.
Targets (issue 16): the recompute at most 0.5x Part Sweep on the 32-turn helix, the check at
most half the build; (issue 22) on the imported paths the recompute at most 2x Part Sweep, at
most one lateral face per 16 trajectory spans, memory below 1 GB; printed as met or missed.

Run: /usr/bin/python3 benchmarks/bench_scale.py [--reps 3] [--turns 2,4,...] [--paths 200,1000,10000]
     [--json out.json]
"""

import argparse
import json
import math
import os
import platform
import resource
import sys
import time

sys.path.append("/usr/lib/freecad-python3/lib")
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

import FreeCAD  # noqa: E402  (FreeCAD before Part)

while ROOT in sys.path:  # FreeCAD puts the user's Mod folders first: this checkout goes first again
    sys.path.remove(ROOT)
sys.path.insert(0, ROOT)

import Part  # noqa: E402

import GenCone  # noqa: E402
from GenCone.core.cone import prepare  # noqa: E402
from GenCone.core.validity import check_spec  # noqa: E402
from GenCone.occ import build_shape, cone_spec  # noqa: E402

V = FreeCAD.Vector
PITCH, HELIX_RADIUS, TUBE_RADIUS = 12.0, 20.0, 2.0


def helix(turns):
    wire = Part.makeHelix(PITCH, PITCH * turns, HELIX_RADIUS)
    return wire.Edges[0] if len(wire.Edges) == 1 else wire


def long_path():
    pts = [V(5.0 * i, 6.0 * math.sin(0.37 * i), 4.0 * math.cos(0.23 * i)) for i in range(41)]
    curve = Part.BSplineCurve()
    curve.interpolate(pts)
    return curve.toShape()


def imported_path(n):
    """A cubic B-spline through n points 1 mm apart in x with a gentle 3D wave, from the origin."""
    pts = [V(float(i), 2.0 * math.sin(0.05 * i), 1.5 * (math.cos(0.031 * i) - 1.0)) for i in range(n)]
    curve = Part.BSplineCurve()
    curve.interpolate(pts)
    return curve.toShape()


def peak_memory_mb():
    """The process's peak resident memory so far (Linux: ru_maxrss in KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


PROFILE = [(x, 0.9 + 0.4 * math.sin(7.0 * x)) for x in np.linspace(0.0, 1.0, 12)]


def part_sweep(spine, r):
    edge = spine.Edges[0]
    u0 = edge.FirstParameter
    circle = Part.makeCircle(r, edge.valueAt(u0), edge.tangentAt(u0))
    ps = Part.BRepOffsetAPI.MakePipeShell(spine if spine.ShapeType == "Wire" else Part.Wire(spine))
    ps.setFrenetMode(True)
    ps.add(Part.Wire(circle))
    ps.build()
    ps.makeSolid()
    return ps.shape()


def recompute_of(spine, r, profile, doc_name):
    doc = FreeCAD.newDocument(doc_name)
    spine_obj = doc.addObject("Part::Feature", "Spine")
    spine_obj.Shape = spine
    circle = doc.addObject("Part::Feature", "Circle")
    circle.Shape = Part.Wire(Part.makeCircle(r))
    cone = GenCone.make_cone(spine_obj, circle, profile=profile, frame="Frenet", doc=doc)

    def run():
        cone.touch()
        doc.recompute()
        if cone.Status != "OK":
            raise RuntimeError(cone.Status)
        return cone.Shape

    return run, cone


def best(fn, reps):
    out = fn()
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def lateral_count(shape):
    return sum(1 for f in shape.Faces if not isinstance(f.Surface, Part.Plane))


def row(name, spine, r, profile, reps, exact_volume):
    length = spine.Length
    try:
        ps_time, ps_shape = best(lambda: part_sweep(spine, r), reps)
    except Part.OCCError as err:  # MakePipeShell gives up on long helices (MakeSolid)
        ps_time, ps_shape = float("nan"), None
        print("  Part Sweep failed on %s: %s" % (name, err))
    run, cone = recompute_of(spine, r, profile, "Scale" + "".join(c for c in name if c.isalnum()))
    rec_time, shape = best(run, reps)
    spec = cone_spec(spine, Part.makeCircle(r), profile=profile, frame="Frenet")
    build_time, _ = best(lambda: build_shape(spec, check=False, guard=False), reps)
    check_time, _ = best(lambda: check_spec(spec, (), prepare(spec)), reps)
    out = {
        "name": name, "length": length,
        "part_sweep_s": ps_time, "recompute_s": rec_time, "build_s": build_time, "check_s": check_time,
        "ratio": rec_time / ps_time, "check_over_build": check_time / build_time,
        "faces_gencone": lateral_count(shape), "faces_sweep": lateral_count(ps_shape) if ps_shape else 0,
        "samples": cone.Samples,
    }
    if exact_volume is not None:
        out["vol_err_gencone"] = shape.Volume / exact_volume - 1
        if ps_shape is not None:
            out["vol_err_sweep"] = abs(ps_shape.Volume) / exact_volume - 1
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=3)
    parser.add_argument("--turns", default="2,4,8,16,32,64,128")
    parser.add_argument("--paths", default="200,1000,10000", help="point counts of the imported paths ('' for none)")
    parser.add_argument("--json")
    args = parser.parse_args(argv)
    print("GenCone's recompute against Part Sweep as the cone grows; FreeCAD %s, numpy %s, Python %s, best of %d"
          % (".".join(FreeCAD.Version()[:3]), np.__version__, platform.python_version(), args.reps))
    head = "%-22s %9s %10s %10s %8s %8s %8s %7s %11s %9s %9s" % (
        "case", "L mm", "Sweep ms", "recomp ms", "ratio", "build ms", "check ms", "chk/bld", "faces GC/PS",
        "volErrGC", "volErrPS")
    print(head)
    print("-" * len(head))
    rows = []
    cases = [("helix %d turns" % n, helix(n), TUBE_RADIUS, None) for n in (int(t) for t in args.turns.split(","))]
    cases.append(("profiled B-spline", long_path(), 3.0, PROFILE))
    cases += [("imported %d points" % n, imported_path(n), 1.5, None)
              for n in (int(t) for t in args.paths.split(",") if t.strip())]
    for name, spine, r, profile in cases:
        exact = math.pi * r * r * spine.Length if profile is None else None
        points = int(name.split()[1]) if name.startswith("imported") else 0
        try:
            res = row(name, spine, r, profile, 1 if points >= 10000 else args.reps, exact)
        except GenCone.GenConeError as err:  # printed and kept: a row GenCone refuses is a finding
            print("%-22s GenCone refused it: %s" % (name, err), flush=True)
            rows.append({"name": name, "refused": str(err)})
            continue
        if points:
            res["points"] = points
            res["spans"] = len(spine.Edges[0].Curve.getKnots()) - 1
            res["peak_memory_mb"] = peak_memory_mb()
        rows.append(res)
        print("%-22s %9.1f %10.1f %10.1f %7.2fx %8.1f %8.1f %7.2f %5d/%-5d %9s %9s" % (
            name, res["length"], 1e3 * res["part_sweep_s"], 1e3 * res["recompute_s"], res["ratio"],
            1e3 * res["build_s"], 1e3 * res["check_s"], res["check_over_build"], res["faces_gencone"],
            res["faces_sweep"], "%.1e" % res["vol_err_gencone"] if "vol_err_gencone" in res else "-",
            "%.1e" % res["vol_err_sweep"] if "vol_err_sweep" in res else "-"), flush=True)
        if "points" in res:
            print("%-22s %d trajectory spans, %.1f spans per lateral face; peak memory so far %.0f MB" % (
                "", res["spans"], res["spans"] / max(res["faces_gencone"], 1), res["peak_memory_mb"]), flush=True)
    targets = []
    refused = [r for r in rows if "refused" in r]
    rows = [r for r in rows if "refused" not in r]
    h32 = next((r for r in rows if r["name"] == "helix 32 turns"), None)
    if h32 is not None:
        targets.append(("recompute <= 0.5x Part Sweep on the 32-turn helix", bool(h32["ratio"] <= 0.5),
                        "%.2fx" % h32["ratio"]))
    for r in rows:
        if "points" in r:
            targets.append(("recompute <= 2x Part Sweep, imported %d points" % r["points"], bool(r["ratio"] <= 2.0),
                            "%.2fx" % r["ratio"]))
            targets.append(("<= 1 lateral face per 16 spans, imported %d points" % r["points"],
                            bool(r["faces_gencone"] * 16 <= r["spans"]),
                            "%d faces, %d spans" % (r["faces_gencone"], r["spans"])))
    big = [r for r in rows if r.get("points", 0) >= 10000]
    if big:
        targets.append(("peak memory < 1 GB after the %d-point path" % big[-1]["points"],
                        bool(big[-1]["peak_memory_mb"] < 1024), "%.0f MB" % big[-1]["peak_memory_mb"]))
    worst = max(rows, key=lambda r: r["check_over_build"])
    targets.append(("check <= half the build on every row", bool(worst["check_over_build"] <= 0.5),
                    "worst %.2f (%s)" % (worst["check_over_build"], worst["name"])))
    for what, ok, figure in targets:
        print("%s: %s -> %s" % (what, figure, "met" if ok else "missed"))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"rows": rows, "refused": refused, "targets": [{"target": t, "met": ok, "figure": f} for t, ok, f in targets]}, fh,
                      indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
