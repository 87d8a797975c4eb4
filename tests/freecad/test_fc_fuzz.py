"""A bounded fuzz of the validity check in CI (benchmarks/fuzz_validity.py runs 10 000): random
cones either pass the check and give a solid the judge (fuzz_judge.py, none of GenCone's checking
code) accepts, or are refused. Zero may pass the check and fail the judge."""

import collections

import pytest

import fuzz_cases

SEEDS = list(range(100, 116)) + [1032, 1461, 1661, 1944, 2525, 2559, 3576, 3664, 3708, 4259, 4286, 7901]
# cases benchmarks/fuzz_validity.py found: OCC gave up; a section crossing its second pass; an OCC false
# self-intersection; a coarse-grid false crossing; a large section beside a helix running into itself one turn
# later (closer than two radii along the cone); flat triangles of two faces crossing along their concave shared
# edge (the grid oracle's, not the faces'); two cones closing to a point whose apex face OCC finds running into
# itself, its halves meeting on their common line (OCC's Length of that section is 1.8e-5 mm off); three helices
# whose earlier turn runs through the cone's start or end face (4286: 0.13 mm inside its rim); consecutive turns of
# a helix touching at one place by 3 um, inside the chords of the check's sections (7901). The cases the judge
# itself once got wrong are in test_fc_judge.py.


@pytest.fixture(scope="module")
def outcomes():
    return {seed: fuzz_cases.classify(fuzz_cases.case(seed)[1]) for seed in SEEDS}


def test_no_cone_passes_the_check_and_fails_the_judge(outcomes):
    missed = {seed: (fuzz_cases.case(seed)[0], verdict.reason) for seed, (outcome, _, verdict) in outcomes.items()
              if outcome == "missed"}
    assert missed == {}


def test_the_fuzz_exercises_both_sides(outcomes):
    counts = collections.Counter(outcome for outcome, _, _ in outcomes.values())
    assert counts["passed"] >= 3
    assert counts["rejected-invalid"] + counts["rejected-valid"] >= 3


def test_refusals_name_their_rule(outcomes):
    for outcome, findings, _ in outcomes.values():
        if outcome.startswith("rejected"):
            assert findings and all(f.rule and f.message for f in findings)


def test_the_judge_says_why(outcomes):
    for outcome, _, verdict in outcomes.values():
        if outcome in ("rejected-invalid", "missed") and verdict is not None:
            assert verdict.test and verdict.reason
        if outcome.endswith("by-mesh"):
            assert verdict.test.startswith("occ-") and verdict.reason


def test_cases_are_reproducible():
    (da, a), (db, b) = fuzz_cases.case(7), fuzz_cases.case(7)
    assert da == db and sorted(a) == sorted(b)
    for key in ("trajectory", "section"):
        box_a, box_b = a[key].BoundBox, b[key].BoundBox
        assert (box_a.XMin, box_a.YMax, box_a.ZMax, a[key].Length) == (box_b.XMin, box_b.YMax, box_b.ZMax, b[key].Length)
    assert fuzz_cases.case(8)[1]["trajectory"].Length != a["trajectory"].Length
