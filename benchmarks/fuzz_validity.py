#!/usr/bin/python3
"""Fuzz the validity check: random cones (tests/freecad/fuzz_cases.py), each one checked, built
without the check and judged by an oracle (the final guard plus a fine grid of the built faces).

Prints the counts of: passed (check passed, solid valid; "by grid" when OCC's boolean check gave
up, OperationAborted, and the grid of the faces decided, as the final guard does), rejected (check refused; split into
rejected-invalid and rejected-valid), input (inputs refused before the check), build-refused
(check passed, the build stopped with a clear error), missed (check passed, solid NOT valid:
must be 0) and crashes (unexpected exceptions: must be 0), and the check's conservativeness:
the share of refused cones whose solid the oracle finds valid.

Run: /usr/bin/python3 benchmarks/fuzz_validity.py [--count 10000] [--start 0] [--jobs 2] [--log FILE]

With ``--log FILE`` every case's outcome is appended to FILE (one JSON line each, with a digest of
the code: GenCone/ and the case generator), a run that is stopped can be resumed with the same
command (cases already logged for the same code are not run again), and the figures count every
logged case of the range for that code. 10 000 cases take about 2.5 h on two cores.
"""

import argparse
import collections
import hashlib
import json
import multiprocessing
import os
import sys
import time
import traceback

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


MEMORY_LIMIT = 8 << 30  # bytes of address space per worker: a runaway case is a crash, not the machine's OOM


def _setup():
    try:
        import resource

        soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        if soft == resource.RLIM_INFINITY or soft > MEMORY_LIMIT:
            resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, hard))
    except (ImportError, ValueError, OSError):
        pass
    sys.path.append("/usr/lib/freecad-python3/lib")
    import FreeCAD  # noqa: F401

    # after FreeCAD, whose start-up puts the user's Mod folders first on sys.path: a GenCone
    # installed there must not stand in for the code the digest is about
    for p in (os.path.join(ROOT, "tests", "freecad"), ROOT):
        while p in sys.path:
            sys.path.remove(p)
        sys.path.insert(0, p)
    import GenCone

    where = os.path.realpath(GenCone.__file__)
    if not where.startswith(os.path.realpath(ROOT) + os.sep):
        raise RuntimeError("GenCone was imported from %s, not from %s" % (where, ROOT))


def code_digest():
    """A digest of the code a fuzz result is about: every file under GenCone/ and the generator."""
    digest = hashlib.sha256()
    files = [os.path.join(d, f) for d, _, names in os.walk(os.path.join(ROOT, "GenCone")) for f in names
             if f.endswith(".py")]
    for path in sorted(files) + [os.path.join(ROOT, "tests", "freecad", "fuzz_cases.py")]:
        digest.update(os.path.relpath(path, ROOT).encode())
        with open(path, "rb") as handle:
            digest.update(handle.read())
    return digest.hexdigest()[:16]


def _logged(path, code, seeds):
    done = {}
    if path and os.path.exists(path):
        with open(path) as handle:
            for line in handle:
                try:
                    row = json.loads(line)
                except ValueError:
                    continue  # a line cut short when a run was stopped
                if row.get("code") == code and row.get("seed") in seeds:
                    done[row["seed"]] = row
    return done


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
    parser.add_argument("--log", help="append each outcome to this JSON-lines file; resume from it")
    args = parser.parse_args()
    seeds = range(args.start, args.start + args.count)
    _setup()  # here too: refuses to run when GenCone would not come from this checkout
    code = code_digest()
    done = _logged(args.log, code, set(seeds))
    counts = collections.Counter(row["outcome"] for row in done.values())
    for row in done.values():
        if row["outcome"] in ("missed", "crash"):
            print("seed %d %s: %s %s (logged)" % (row["seed"], row["desc"], row["outcome"], row["info"]), flush=True)
    todo = [s for s in seeds if s not in done]
    print("code %s: %d cases logged, %d to run" % (code, len(done), len(todo)), flush=True)
    log = open(args.log, "a") if args.log else None
    t0 = time.time()
    with multiprocessing.get_context("spawn").Pool(args.jobs) as pool:
        for k, (seed, desc, outcome, info) in enumerate(pool.imap_unordered(run_case, todo, chunksize=4)):
            counts[outcome] += 1
            if log:
                log.write(json.dumps(dict(seed=seed, desc=desc, outcome=outcome, info=info, code=code)) + "\n")
                log.flush()
            if outcome in ("missed", "crash"):
                print("seed %d %s: %s %s" % (seed, desc, outcome, info), flush=True)
            if (k + 1) % 100 == 0:
                print("%d cases, %.0f s: %s" % (k + 1, time.time() - t0, dict(counts)), flush=True)
    rejected = counts["rejected-invalid"] + counts["rejected-valid"]
    print()
    print("cases %d (code %s; %d run now in %.0f s on %d jobs, %d from the log)"
          % (args.count, code, len(todo), time.time() - t0, args.jobs, len(done)))
    print("passed %d (of which %d kept after a second look because OCC's boolean check gave up or saw a false "
          "self-intersection), rejected %d "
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
