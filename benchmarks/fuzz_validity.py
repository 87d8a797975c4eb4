#!/usr/bin/python3
"""Fuzz the validity check: random cones (tests/freecad/fuzz_cases.py), each one checked, built
without the check and judged by an oracle (the final guard plus a fine grid of the built faces).

Prints the counts of: passed (check passed, solid valid; "by grid" when OCC's boolean check gave
up, OperationAborted, and the grid of the faces decided, as the final guard does), rejected (check refused; split into
rejected-invalid and rejected-valid), input (inputs refused before the check), build-refused
(check passed, the build stopped with a clear error), missed (check passed, solid NOT valid:
must be 0) and crashes (unexpected exceptions: must be 0), and the check's conservativeness:
the share of refused cones whose solid the oracle finds valid.

Run: /usr/bin/python3 benchmarks/fuzz_validity.py [--count 10000] [--start 0] [--jobs 2]
"""

import argparse
import collections
import multiprocessing
import os
import sys
import time
import traceback

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _setup():
    for p in (ROOT, os.path.join(ROOT, "tests", "freecad")):
        if p not in sys.path:
            sys.path.insert(0, p)
    sys.path.append("/usr/lib/freecad-python3/lib")
    import FreeCAD  # noqa: F401


def run_case(seed):
    _setup()
    import fuzz_cases

    try:
        desc, inputs = fuzz_cases.case(seed)
        outcome, findings = fuzz_cases.classify(inputs)
        return seed, desc, outcome, [str(f) for f in findings][:2]
    except Exception:  # noqa: BLE001 - reported as a crash
        return seed, "?", "crash", [traceback.format_exc(limit=3)]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--count", type=int, default=10000)
    parser.add_argument("--start", type=int, default=0)
    parser.add_argument("--jobs", type=int, default=max(1, min(2, os.cpu_count() or 1)))
    args = parser.parse_args()
    seeds = range(args.start, args.start + args.count)
    counts = collections.Counter()
    notable = []
    t0 = time.time()
    with multiprocessing.get_context("spawn").Pool(args.jobs) as pool:
        for k, (seed, desc, outcome, info) in enumerate(pool.imap_unordered(run_case, seeds, chunksize=4)):
            counts[outcome] += 1
            if outcome in ("missed", "crash"):
                notable.append((seed, desc, outcome, info))
                print("seed %d %s: %s %s" % (seed, desc, outcome, info), flush=True)
            if (k + 1) % 100 == 0:
                print("%d cases, %.0f s: %s" % (k + 1, time.time() - t0, dict(counts)), flush=True)
    rejected = counts["rejected-invalid"] + counts["rejected-valid"]
    print()
    print("cases %d in %.0f s (%d jobs)" % (args.count, time.time() - t0, args.jobs))
    print("passed %d (of which %d kept after a second look because OCC's boolean check gave up or saw a false self-intersection), rejected %d "
          "(invalid %d, valid %d), input %d, build-refused %d" % (
        counts["passed"] + counts["passed-by-grid"], counts["passed-by-grid"], rejected, counts["rejected-invalid"], counts["rejected-valid"], counts["input"],
        counts["build-refused"]))
    print("missed folds %d (must be 0), crashes %d (must be 0)" % (counts["missed"], counts["crash"]))
    if rejected:
        print("conservativeness: %.1f%% of the refused cones were found valid by the oracle"
              % (100.0 * counts["rejected-valid"] / rejected))
    return 1 if counts["missed"] or counts["crash"] else 0


if __name__ == "__main__":
    sys.exit(main())
