#!/usr/bin/python3
"""Fuzz two-cone junctions (ConeJunction, Method Bridge): the grid check against a judge that is
not GenCone's code, and what the check costs against OCC's boolean check.

Each case: a circle of random radius (1 to 4 mm) up the Z axis 50 mm, and a second cone (a
circle of random radius along a straight line of random length and direction) starting at a
random point round (0, 0, 60). The two specs are joined (``join_geometry``) and built
(``cone_shape``); GenCone's verdict is ``core.joining.bridge_crossings`` (0: valid), the judge's
is ``tests/freecad/fuzz_judge.judge`` (OCC's BRepCheck and boolean check, FreeCAD's mesh kernel).

Prints the counts: agreed valid, agreed invalid, missed (the grid passes what the judge
refuses: must be 0), refused wrongly (the grid refuses what the judge passes) and crashes, then
the timing on the README's case (a line and a tangent arc joined to a tapered pipe): the
junction's document recompute, the grid check alone and OCC's boolean check of the same shape
(``GenCone.occ.occ_guard``), best of --reps.

Run: /usr/bin/python3 benchmarks/fuzz_junction.py [--count 60] [--seed 1] [--reps 5]
"""

import argparse
import math
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
for lib in ("/usr/lib/freecad-python3/lib", "/usr/lib/freecad/lib"):
    if os.path.isdir(lib) and lib not in sys.path:
        sys.path.append(lib)

import numpy as np  # noqa: E402

import FreeCAD  # noqa: E402
import Part  # noqa: E402

sys.path.insert(0, ROOT)  # after FreeCAD: a GenCone under FreeCAD's Mod folder must not stand in for this one
sys.path.insert(0, os.path.join(ROOT, "tests", "freecad"))

import GenCone  # noqa: E402
from GenCone.core.joining import bridge_crossings  # noqa: E402
from GenCone.objects.cone import inputs_of  # noqa: E402
from GenCone.objects.junction import join_geometry  # noqa: E402
from GenCone.occ import cone_shape, cone_spec, occ_guard  # noqa: E402

import fuzz_judge  # noqa: E402

V = FreeCAD.Vector


def best(fn, reps):
    out = float("inf")
    for _ in range(reps):
        t = time.perf_counter()
        fn()
        out = min(out, time.perf_counter() - t)
    return out


def fuzz(count, seed, log):
    rng = np.random.default_rng(seed)
    doc = FreeCAD.newDocument("FuzzJunction")
    counts = {"agreed valid": 0, "agreed invalid": 0, "missed": 0, "refused wrongly": 0, "crashes": 0}
    for k in range(count):
        r1, r2 = (float(x) for x in rng.uniform(1, 4, 2))
        start = rng.normal(0, 1, 3) * 15 + np.array([0, 0, 60])
        d = rng.normal(0, 1, 3)
        end = start + d / np.linalg.norm(d) * rng.uniform(20, 50)
        try:
            first = GenCone.make_cone(Part.makeLine(V(0, 0, 0), V(0, 0, 50)), Part.makeCircle(r1), doc=doc)
            second = GenCone.make_cone(Part.makeLine(V(*start), V(*end)), Part.makeCircle(r2), doc=doc)
            geometry = join_geometry(cone_spec(**inputs_of(first)), cone_spec(**inputs_of(second)), None)
            crossings = bridge_crossings(geometry)
            verdict = fuzz_judge.judge(cone_shape(geometry, solid=True), 1e-3)
        except Exception as err:  # noqa: BLE001 (a crash is a count, printed)
            counts["crashes"] += 1
            log("case %d: crash %s: %s" % (k, type(err).__name__, err))
            continue
        sound = verdict.outcome != "invalid"
        key = ("agreed valid" if sound else "missed") if crossings == 0 else \
              ("refused wrongly" if sound else "agreed invalid")
        counts[key] += 1
        if key in ("missed", "refused wrongly"):
            log("case %d: %s: %d crossing facets, judge %s (%s); radii %.3f %.3f, second cone %s -> %s"
                % (k, key, crossings, verdict.outcome, verdict.reason, r1, r2, start.round(3), end.round(3)))
    FreeCAD.closeDocument(doc.Name)
    return counts


def timing(reps, log):
    doc = FreeCAD.newDocument("TimeJunction")
    s = math.sin(math.pi / 4)
    arc = Part.Arc(V(0, 0, 40), V(10 * (1 - s), 0, 40 + 10 * s), V(10, 0, 50)).toShape()
    first = GenCone.make_cone(Part.Wire([Part.makeLine(V(0, 0, 0), V(0, 0, 40)), arc]), Part.makeCircle(3.0), doc=doc)
    second = GenCone.make_cone(Part.makeLine(V(40, 0, 50), V(80, 0, 50)), Part.makeCircle(4.0),
                               profile=[(0, 1), (1, 0.7)], doc=doc)
    junction = GenCone.make_junction(first, second)
    geometry = join_geometry(cone_spec(**inputs_of(first)), cone_spec(**inputs_of(second)), None)
    shape = cone_shape(geometry, solid=True)

    def recompute():
        junction.touch()
        doc.recompute()
        assert junction.Status == "OK", junction.Status

    t_rec = best(recompute, reps)
    t_grid = best(lambda: bridge_crossings(geometry), reps)
    t_occ = best(lambda: occ_guard(shape), reps)
    log("line + tangent arc joined to a tapered pipe (%d faces): recompute %.1f ms, of which the grid check %.1f ms; "
        "OCC's boolean check of the same shape %.1f ms (%.0fx the grid)"
        % (len(shape.Faces), 1e3 * t_rec, 1e3 * t_grid, 1e3 * t_occ, t_occ / t_grid))
    FreeCAD.closeDocument(doc.Name)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=60)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--reps", type=int, default=5)
    args = parser.parse_args(argv)

    def log(text):
        print(text, flush=True)

    log("FreeCAD %s" % ".".join(FreeCAD.Version()[:3]))
    t = time.time()
    counts = fuzz(args.count, args.seed, log)
    log("%d cases (seed %d) in %.0f s: %s" % (args.count, args.seed, time.time() - t,
                                              ", ".join("%s %d" % kv for kv in counts.items())))
    timing(args.reps, log)
    return 1 if counts["missed"] or counts["crashes"] else 0


if __name__ == "__main__":
    sys.exit(main())
