#!/usr/bin/python3
"""Benchmark the fuzz's judge (tests/freecad/fuzz_judge.py) on fuzz cases: its verdicts at other
deflections (is the chosen one fine enough, does a finer one change anything) and its time per
case, against GenCone's own grid of the built faces and OCC's checks (the oracle the fuzz had
before the judge, with GenCone's checking code in it) on the same solids.

Each case is built as the fuzz builds it (without the check and the final guard); cases whose
inputs are refused are skipped. Printed: every case where a verdict differs from the judge's
at the standard deflection, the counts, and the seconds a case (mean, median, slowest).

Run: /usr/bin/python3 benchmarks/bench_fuzz_judge.py [--start 0] [--count 100] [--scales 1,0.5,2] [--grid]
(--scales: the judge's deflection times these factors, 1 first; --grid: also GenCone's grid
and OCC's checks.)
"""

import argparse
import collections
import dataclasses
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fuzz_validity  # noqa: E402  (its _setup: the memory cap, FreeCAD, this checkout first)


def grid_oracle(shape, geometry):
    """("valid" / "invalid" / "valid-by-grid", seconds): GenCone's grid of the built faces, then
    OCC's checks as GenCone runs them (``occ_problems``); what the fuzz judged with before."""
    from GenCone.core.validity import surface_crossings
    from GenCone.occ import occ_problems

    t0 = time.time()
    if surface_crossings(geometry.patches + list(geometry.cap_patches)):
        return "invalid", time.time() - t0
    problems = occ_problems(shape)
    if problems and all("OperationAborted" in p for p in problems):
        return "valid-by-grid", time.time() - t0
    return ("invalid" if problems else "valid"), time.time() - t0


def one_case(seed, scales, grid):
    import fuzz_cases
    import fuzz_judge
    from GenCone.core.errors import GenConeError
    from GenCone.core.validity import check_spec
    from GenCone.occ import build_shape, cone_spec

    desc, inputs = fuzz_cases.case(seed)
    try:
        spec = cone_spec(**inputs)
    except GenConeError:
        return None
    errors = [f for f in check_spec(spec) if f.severity == "error"]
    if errors and errors[0].rule == "input":
        return None
    try:
        shape, geometry = build_shape(spec, check=False, guard=False)
    except GenConeError:
        return None
    row = dict(seed=seed, desc=desc, refused=bool(errors))
    for k in scales:
        settings = dataclasses.replace(fuzz_judge.SETTINGS, tolerances=fuzz_judge.SETTINGS.tolerances * k,
                                       size_share=fuzz_judge.SETTINGS.size_share * k)
        v = fuzz_judge.judge(shape, spec.tolerance, settings)
        row[k] = (v.outcome, v.test, v.seconds, v.triangles)
    if grid:
        row["grid"] = grid_oracle(shape, geometry)
    return row


def stats(times):
    times = sorted(times)
    return "mean %.2f s, median %.2f s, slowest %.1f s" % (sum(times) / len(times), times[len(times) // 2], times[-1])


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--start", type=int, default=0)
    parser.add_argument("--count", type=int, default=100)
    parser.add_argument("--scales", default="1,0.5,2")
    parser.add_argument("--grid", action="store_true")
    args = parser.parse_args()
    fuzz_validity._setup()
    scales = [float(x) for x in args.scales.split(",")]
    rows = []
    for seed in range(args.start, args.start + args.count):
        try:
            row = one_case(seed, scales, args.grid)
        except Exception as err:  # noqa: BLE001 - reported, the run goes on
            print("seed %d: %s: %s" % (seed, type(err).__name__, err), flush=True)
            continue
        if row is None:
            continue
        rows.append(row)
        base = row[scales[0]][0]
        others = {k: row[k][0] for k in scales[1:] if row[k][0] != base}
        if args.grid and row["grid"][0].startswith("valid") != base.startswith("valid"):
            others["grid"] = row["grid"][0]
        if others:
            print("seed %d %s (%s): judge %s (%s)%s" % (
                seed, row["desc"], "refused" if row["refused"] else "passed the check", base, row[scales[0]][1],
                "".join("; %s: %s" % (k if k == "grid" else "deflection x%g" % k, v) for k, v in others.items())),
                flush=True)
    print()
    print("%d cases judged (seeds %d-%d, inputs refused skipped)"
          % (len(rows), args.start, args.start + args.count - 1))
    for k in scales:
        counts = collections.Counter(r[k][0] for r in rows)
        same = sum(r[k][0] == r[scales[0]][0] for r in rows)
        print("deflection x%g: %s; same verdict as x%g: %d of %d; %s a case; triangles median %d" % (
            k, dict(sorted(counts.items())), scales[0], same, len(rows), stats([r[k][2] for r in rows]),
            sorted(r[k][3] for r in rows)[len(rows) // 2]))
    if args.grid:
        counts = collections.Counter(r["grid"][0] for r in rows)
        same = sum(r["grid"][0].startswith("valid") == r[scales[0]][0].startswith("valid") for r in rows)
        print("GenCone's grid and OCC's checks: %s; same as the judge: %d of %d; %s a case"
              % (dict(sorted(counts.items())), same, len(rows), stats([r["grid"][1] for r in rows])))
    return 0


if __name__ == "__main__":
    sys.exit(main())
