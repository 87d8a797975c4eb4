#!/usr/bin/python3
"""Fuzz the validity check: random cones (tests/freecad/fuzz_cases.py), each one checked, built
without the check and without the final guard, and judged by an independent judge
(tests/freecad/fuzz_judge.py: BRepCheck and the volume's sign, FreeCAD's mesh kernel on a fine
triangulation of the faces, OCC's boolean check; none of GenCone's checking code).

Prints the counts of: passed (check passed, solid valid; "by mesh" when the judge's mesh decided
alone: OCC's boolean check gave up, or found faces running into themselves that the mesh finds
sound), rejected (check refused; split into
rejected-invalid and rejected-valid), input (inputs refused before the check), build-refused
(check passed, the build stopped with a clear error), missed (check passed, solid NOT valid:
must be 0) and crashes (unexpected exceptions, the judge's own failures among them: must be 0),
the check's conservativeness (the share of refused cones the judge finds valid) and the judge's
time per case.

Run: /usr/bin/python3 benchmarks/fuzz_validity.py [--count 10000] [--start 0] [--jobs 2] [--log FILE]
The full run: nice -n 10 /usr/bin/python3 benchmarks/fuzz_validity.py --count 10000 --jobs 2 --log fuzz.log

With ``--log FILE`` every case's outcome is appended to FILE (one JSON line each, with the
judge's reason and time and a digest of the code: GenCone/, the case generator and the judge), a
run that is stopped can be resumed with the same command (cases already logged for the same code
are not run again), and the figures count every logged case of the range for that code.
10 000 cases take about 6.5 h on one core, about 3.2 h with --jobs 2 on two free cores (2.3 s a
case, most of it the judge's).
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
    """A digest of the code a fuzz result is about: every file under GenCone/, the generator and the judge."""
    digest = hashlib.sha256()
    files = [os.path.join(d, f) for d, _, names in os.walk(os.path.join(ROOT, "GenCone")) for f in names
             if f.endswith(".py")]
    tests = [os.path.join(ROOT, "tests", "freecad", name) for name in ("fuzz_cases.py", "fuzz_judge.py")]
    for path in sorted(files) + tests:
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
    """The log row of case ``seed`` (without the code digest)."""
    _setup()
    import fuzz_cases

    row = dict(seed=seed, desc="?")
    try:
        row["desc"], inputs = fuzz_cases.case(seed)
        outcome, findings, verdict = fuzz_cases.classify(inputs)
        row.update(outcome=outcome, info=[str(f) for f in findings][:2])
        if verdict is not None:
            row.update(judge=verdict.reason, judge_test=verdict.test, judge_s=round(verdict.seconds, 3),
                       triangles=verdict.triangles)
    except Exception:  # noqa: BLE001 - reported as a crash
        row.update(outcome="crash", info=[traceback.format_exc(limit=3)])
    return row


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
    rows = list(done.values())
    with multiprocessing.get_context("spawn").Pool(args.jobs) as pool:
        for k, row in enumerate(pool.imap_unordered(run_case, todo, chunksize=4)):
            row["code"] = code
            rows.append(row)
            counts[row["outcome"]] += 1
            if log:
                log.write(json.dumps(row) + "\n")
                log.flush()
            if row["outcome"] in ("missed", "crash"):
                print("seed %d %s: %s %s %s" % (row["seed"], row["desc"], row["outcome"], row.get("judge", ""),
                                                row["info"]), flush=True)
            if (k + 1) % 100 == 0:
                print("%d cases, %.0f s: %s" % (k + 1, time.time() - t0, dict(counts)), flush=True)
    print()
    print("cases %d (code %s; %d run now in %.0f s on %d jobs, %d from the log)"
          % (args.count, code, len(todo), time.time() - t0, args.jobs, len(done)))
    print(summary(rows))
    return 1 if counts["missed"] or counts["crash"] else 0


def summary(rows):
    """The figures of a set of log rows, as printed at the end of a run."""
    counts = collections.Counter(row["outcome"] for row in rows)
    alone = collections.Counter(row.get("judge_test") for row in rows if row["outcome"] in ("passed-by-mesh",
                                                                                          "rejected-valid"))
    by_mesh = {k: n for k, n in alone.items() if k in ("occ-gave-up", "occ-self-intersection")}
    rejected = counts["rejected-invalid"] + counts["rejected-valid"]
    lines = ["passed %d (of which %d by the judge's mesh alone), rejected %d (invalid %d, valid %d), input %d, "
             "build-refused %d" % (counts["passed"] + counts["passed-by-mesh"], counts["passed-by-mesh"], rejected,
                                   counts["rejected-invalid"], counts["rejected-valid"], counts["input"],
                                   counts["build-refused"]),
             "missed folds %d (must be 0), crashes %d (must be 0)" % (counts["missed"], counts["crash"])]
    if by_mesh:
        lines.append("decided by the judge's mesh alone (passed or refused-valid): %s"
                     % ", ".join("%s %d" % kv for kv in sorted(by_mesh.items())))
    if rejected:
        lines.append("conservativeness: %d of the %d refused cones (%.1f%%) were found valid by the judge"
                     % (counts["rejected-valid"], rejected, 100.0 * counts["rejected-valid"] / rejected))
    times = sorted(row["judge_s"] for row in rows if "judge_s" in row)
    if times:
        lines.append("judge: %.2f s a case on average, median %.2f s, slowest %.1f s (%d cases judged)"
                     % (sum(times) / len(times), times[len(times) // 2], times[-1], len(times)))
    failed = collections.Counter(row.get("judge_test") for row in rows if row.get("judge_test")
                                 and row["outcome"] in ("missed", "rejected-invalid"))
    if failed:
        lines.append("the judge's failing tests: %s" % ", ".join("%s %d" % kv for kv in sorted(failed.items())))
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
