#!/usr/bin/python3
"""Fuzz two-cone junctions (ConeJunction, Method Bridge): the grid check against a judge that is
not GenCone's code, and what the check costs against OCC's boolean check.

Each case: a circle of random radius (1 to 4 mm) up the Z axis 50 mm, and a second cone (a
circle of random radius along a straight line of random length and direction) starting at a
random point round (0, 0, 60). The two specs are joined (``join_geometry``) and built
(``cone_shape``); GenCone's verdict is ``core.joining.bridge_crossings`` (0: valid), the judge's
is ``tests/freecad/fuzz_judge.judge`` (OCC's BRepCheck and boolean check, FreeCAD's mesh kernel).

With ``--kind returning`` the second cone is a spline instead: from a random point round
(0, 0, 70) up 15 mm, out to a random point 25 to 40 mm from the Z axis (40 to 80 mm up), down
the side, under the first cone in a wide bend and
back up near its axis to end at a random height from -10 to 15 mm, with a radius from a third
to twice the first's: it ends short of the first cone, inside it through its start cap (the
second thinner), or round it with the first inside its end (the second wider): cases where the
cones meet through a planar cap, which a grid of their sides alone passes. Cases whose second
cone is refused alone (a bend tighter than its radius) are counted apart: the junction refuses
them by that cone's own check.

Prints the counts: agreed valid, agreed invalid, missed (the grid passes what the judge
refuses: must be 0), refused wrongly (the grid refuses what the judge passes) and crashes, then
the timing on the README's case (a line and a tangent arc joined to a tapered pipe): the
junction's document recompute, the grid check alone and OCC's boolean check of the same shape
(``GenCone.occ.occ_guard``), best of --reps.

Run: /usr/bin/python3 benchmarks/fuzz_junction.py [--count 60] [--seed 1] [--reps 5] [--kind lines|returning]
"""

import argparse
import math
import sys
import time

from _paths import ROOT  # noqa: E402,F401  (FreeCAD's libraries, this checkout first, tests/freecad)

import numpy as np  # noqa: E402

import FreeCAD  # noqa: E402
import Part  # noqa: E402


import GenCone  # noqa: E402
from GenCone.core.errors import GenConeError  # noqa: E402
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


def second_path(kind, rng, r1, r2):
    """(trajectory, radius, where) of a case's second cone (see the module); ``r2`` drawn from 1
    to 4 with ``r1``, the second's radius for lines (the seeds' cases as before), its share of
    ``r1`` for the returning splines."""
    if kind == "lines":
        start = rng.normal(0, 1, 3) * 15 + np.array([0, 0, 60])
        d = rng.normal(0, 1, 3)
        end = start + d / np.linalg.norm(d) * rng.uniform(20, 50)
        return Part.makeLine(V(*start), V(*end)), r2, "%s -> %s" % (start.round(3), end.round(3))
    start = rng.normal(0, 1, 3) * np.array([3, 3, 2]) + np.array([0, 0, 70])
    rise = start + np.array([0, 0, 15])  # leaving upwards: the bridge runs nearly straight
    a = rng.uniform(0, 2 * np.pi)
    out = np.array([np.cos(a), np.sin(a), 0.0]) * rng.uniform(25, 40) + np.array([0, 0, rng.uniform(40, 80)])
    side = out * np.array([0.9, 0.9, 0.0]) + np.array([0, 0, -20.0])
    below = out * np.array([0.45, 0.45, 0.0]) + np.array([0, 0, -42.0])
    foot = np.append(rng.normal(0, 0.1 * r1, 2), -30.0)
    tip = np.append(foot[:2] + rng.normal(0, 0.05 * r1, 2), rng.uniform(-10, 15))
    points = [start, rise, out, side, below, foot, foot * np.array([1, 1, 0.4]), tip]
    curve = Part.BSplineCurve()
    curve.interpolate([V(*p) for p in points])
    share = 1 / 3 + (r2 - 1) / 3 * (2 - 1 / 3)  # 1/3 to 2
    return curve.toShape(), r1 * share, " -> ".join(str(p.round(3)) for p in points)


def fuzz(count, seed, log, kind="lines"):
    rng = np.random.default_rng(seed)
    doc = FreeCAD.newDocument("FuzzJunction")
    counts = {"agreed valid": 0, "agreed invalid": 0, "missed": 0, "refused wrongly": 0, "crashes": 0}
    if kind != "lines":
        counts["second cone refused alone"] = 0
    through_caps = 0  # invalid cases that only the planar caps' test refuses
    for k in range(count):
        r1, r2 = (float(x) for x in rng.uniform(1, 4, 2))
        path, r2, where = second_path(kind, rng, r1, r2)
        try:
            first = GenCone.make_cone(Part.makeLine(V(0, 0, 0), V(0, 0, 50)), Part.makeCircle(r1), doc=doc)
            try:
                second = GenCone.make_cone(path, Part.makeCircle(r2), doc=doc)
            except GenConeError:
                if kind == "lines":
                    raise
                counts["second cone refused alone"] += 1
                continue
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
        if key == "agreed invalid" and bridge_crossings(geometry, caps=False) == 0:
            through_caps += 1
        if key in ("missed", "refused wrongly"):
            log("case %d: %s: %d crossings, judge %s (%s); radii %.3f %.3f, second cone %s"
                % (k, key, crossings, verdict.outcome, verdict.reason, r1, r2, where))
    FreeCAD.closeDocument(doc.Name)
    counts["of the invalid, refused by the caps' test alone"] = through_caps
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
    parser.add_argument("--kind", choices=["lines", "returning"], default="lines",
                        help="the second cone's trajectory: a random line, or a spline returning to the first cone")
    args = parser.parse_args(argv)

    def log(text):
        print(text, flush=True)

    log("FreeCAD %s" % ".".join(FreeCAD.Version()[:3]))
    t = time.time()
    counts = fuzz(args.count, args.seed, log, args.kind)
    log("%d cases (%s, seed %d) in %.0f s: %s" % (args.count, args.kind, args.seed, time.time() - t,
                                              ", ".join("%s %d" % kv for kv in counts.items())))
    timing(args.reps, log)
    return 1 if counts["missed"] or counts["crashes"] else 0


if __name__ == "__main__":
    sys.exit(main())
