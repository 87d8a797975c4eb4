#!/usr/bin/python3
"""Benchmark: what the validity check costs against the build, on the examples and tubes.

For each case the cone's inputs are read once (``cone_spec``), then, best of --reps each:

* check: :func:`GenCone.core.validity.check_spec` with a fresh :class:`Prepared` (it computes
  the frame field and, for a morph, the sections' correspondence, which the build then reuses:
  that time is charged to the check here);
* build: :func:`GenCone.occ.build_shape` without check and guard, with the Prepared the check
  filled (what a recompute does after the check);
* build alone: the same from a fresh Prepared (what a recompute without the check would pay);
* the check's own cost: check + build - build alone, what the check adds to a recompute (the
  Prepared's data is the build's as much as the check's);
* guard: BRepCheck (``isValid``) on the built solid, the recompute's guard;
* OCC's full check (``check(True)``), which a recompute no longer runs, for comparison.

A recompute is check + build + guard. Printed: each time, check / recompute, check / build, and
the check's own cost / the build alone (issue 16 asks for the check to take at most half the
build's time; the target line reads the check's own cost).
Run: /usr/bin/python3 benchmarks/bench_validity.py [--reps 3]
"""

import argparse
import importlib
import math
import os
import sys
import time

sys.path.append("/usr/lib/freecad-python3/lib")
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
for extra in (ROOT, os.path.join(ROOT, "examples")):
    if extra not in sys.path:
        sys.path.insert(0, extra)

import FreeCAD  # noqa: E402

# FreeCAD's start-up puts the user's Mod folders first on sys.path; this checkout goes first
# again, so a GenCone installed there cannot stand in for the code measured here
while ROOT in sys.path:
    sys.path.remove(ROOT)
sys.path.insert(0, ROOT)

import Part  # noqa: E402

from GenCone.core.validity import check_spec  # noqa: E402
from GenCone.objects.cone import inputs_of  # noqa: E402
from GenCone.core.cone import build_cone, prepare  # noqa: E402
from GenCone.occ import brep_guard, cone_shape, cone_spec  # noqa: E402

V = FreeCAD.Vector
EXAMPLES = ["vase", "twisted_bar", "ring", "tapered_spring", "horn", "picture_frame", "handrail", "duct_transition",
            "oval_vase"]


def tube_cases():
    return {
        "tube on helix": dict(trajectory=Part.makeHelix(15.0, 30.0, 20.0).Edges[0], section=Part.makeCircle(2.0)),
        # turns 0.29 mm apart (4 % of the section radius): the band pairs of consecutive turns get the fine look
        "close spring": dict(trajectory=Part.makeHelix(15.0, 45.0, 20.0).Edges[0], section=Part.makeCircle(7.3)),
        "tube on arc": dict(trajectory=Part.Edge(Part.ArcOfCircle(Part.Circle(V(0, 0, 0), V(0, 0, 1), 30.0), 0, 2.0)),
                            section=Part.makeCircle(5.0)),
    }


def best(fn, reps):
    times = []
    out = None
    for _ in range(reps):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def measure(inputs, reps):
    spec = cone_spec(**inputs)
    check_t, findings = best(lambda: check_spec(spec, (), prepare(spec)), reps)
    prepared = prepare(spec)
    check_spec(spec, (), prepared)  # fills the frames as a recompute's check does
    build_t, shape = best(lambda: cone_shape(build_cone(spec, prepared), spec.solid), reps)
    alone_t, _ = best(lambda: cone_shape(build_cone(spec, prepare(spec)), spec.solid), reps)
    guard_t, _ = best(lambda: brep_guard(shape), reps)
    occ_t, _ = best(lambda: shape.check(True), 1)
    return check_t, build_t, alone_t, guard_t, occ_t, findings


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--reps", type=int, default=3)
    args = parser.parse_args()
    cases = {}
    doc = FreeCAD.newDocument("BenchValidity")
    for name in EXAMPLES:
        cone = importlib.import_module(name).build(doc)
        cases[name] = inputs_of(cone)
    cases.update(tube_cases())
    print("%-16s %9s %9s %9s %9s %9s %9s %12s %12s %10s  findings" % (
        "case", "check ms", "build ms", "alone ms", "own ms", "guard ms", "OCC ms", "check/recomp", "check/build",
        "own/alone"))
    ratios, build_ratios, own_ratios = [], [], []
    for name, inputs in cases.items():
        c, b, a, g, o, findings = measure(inputs, args.reps)
        own = max(c + b - a, 0.0)
        ratios.append(c / (c + b + g))
        build_ratios.append(c / b)
        own_ratios.append(own / a)
        print("%-16s %9.1f %9.1f %9.1f %9.1f %9.1f %9.0f %11.0f%% %11.0f%% %9.0f%%  %d" % (
            name, c * 1e3, b * 1e3, a * 1e3, own * 1e3, g * 1e3, o * 1e3, 100 * ratios[-1], 100 * build_ratios[-1],
            100 * own_ratios[-1], len(findings)))
    median = sorted(ratios)[len(ratios) // 2]
    worst = max(own_ratios)
    print("median check / recompute: %.0f%%; check / build: median %.0f%%, worst %.0f%%; the check's own cost / the "
          "build alone: median %.0f%%, worst %.0f%% (target <= 50%%: %s)"
          % (100 * median, 100 * sorted(build_ratios)[len(build_ratios) // 2], 100 * max(build_ratios),
             100 * sorted(own_ratios)[len(own_ratios) // 2], 100 * worst, "met" if worst <= 0.5 else "MISSED"))

if __name__ == "__main__":
    main()
