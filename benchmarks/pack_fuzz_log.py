#!/usr/bin/python3
"""Pack the part of a fuzz_validity.py log that belongs to one code digest, for the repository.

Keeps every row of that digest (so a run can be resumed from the packed file on a new machine:
``gunzip -c benchmarks/results/fuzz_validity-DIGEST.jsonl.gz > LOG``), drops the findings'
text of the rows that need none (passed, refused-and-invalid, input) and gzips the rest.

Run: /usr/bin/python3 benchmarks/pack_fuzz_log.py LOG [--code DIGEST]
(DIGEST defaults to the current code's; writes benchmarks/results/fuzz_validity-DIGEST.jsonl.gz
and prints the counts of its outcomes.)
"""

import argparse
import collections
import gzip
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
KEEP_INFO = ("missed", "crash", "rejected-valid", "build-refused")


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("log")
    parser.add_argument("--code", help="code digest (default: the current code's, as fuzz_validity.py computes it)")
    args = parser.parse_args(argv)
    code = args.code
    if code is None:
        sys.path.insert(0, os.path.join(ROOT, "benchmarks"))
        from fuzz_validity import code_digest

        code = code_digest()
    rows = {}
    with open(args.log) as fh:
        for line in fh:
            try:
                row = json.loads(line)
            except ValueError:
                continue  # a line cut short when a run was stopped
            if row.get("code") != code:
                continue
            if row["outcome"] not in KEEP_INFO:
                row["info"] = []
            rows[row["seed"]] = row
    out = os.path.join(ROOT, "benchmarks", "results", "fuzz_validity-%s.jsonl.gz" % code)
    with gzip.open(out, "wt") as fh:
        for seed in sorted(rows):
            fh.write(json.dumps(rows[seed]) + "\n")
    counts = collections.Counter(r["outcome"] for r in rows.values())
    seeds = sorted(rows)
    print("%s: %d cases (seeds %s), %s" % (out, len(rows), "%d-%d" % (seeds[0], seeds[-1]) if seeds else "none",
                                         dict(sorted(counts.items()))))
    return 0


if __name__ == "__main__":
    sys.exit(main())
