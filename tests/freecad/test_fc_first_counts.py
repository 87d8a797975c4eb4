"""The sampling's first counts (GenCone.core.cone: _initial_counts, ANGLE_FIRST, FIRST_MARGIN).

A round of the adaptive sampling costs an evaluation of the cone and of the normals' estimate
(3-5 ms on a tube, as much as the whole of Part Sweep): the first counts follow the error laws
of both Tolerance and AngularTolerance, with a margin, so that bench_tube's tubes are sampled
in one round from 1e-5 to 1e-3 (mm and rad), and not with many more samples than the sampling
itself would settle on from a sparse start (an even first sampling needs more than an adaptive
one: it is as dense everywhere as the worst place asks).
"""

import os
import sys

import Part
import pytest

import GenCone.core.cone as cone
from GenCone.occ import cone_spec

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "benchmarks"))
import bench_tube  # noqa: E402

SETTINGS = [(1e-3, 1e-4), (1e-4, 1e-4), (1e-3, 1e-5), (1e-4, 1e-5), (1e-5, 1e-5), (1e-3, 3e-5), (1e-3, 3e-4)]


SPINES = {name: make for name, _, make in bench_tube.SPINES}  # bench_tube's own spines, as it builds them


def sampled(monkeypatch, spine, tol, ang, margin=None):
    """(rounds, samples): how many times the normals' estimate ran (once a round) and the samples."""
    if margin is not None:
        monkeypatch.setattr(cone, "FIRST_MARGIN", margin)
    rounds = []
    plain = cone.adaptive_segments

    def counted(*args, **kwargs):
        bound, estimate, found = kwargs["angle"]

        def once(ready):
            rounds.append(len(ready))
            return estimate(ready)

        kwargs["angle"] = (bound, once, found)
        return plain(*args, **kwargs)

    monkeypatch.setattr(cone, "adaptive_segments", counted)
    spec = cone_spec(spine, Part.makeCircle(2.0), frame="Frenet", tolerance=tol, angular_tolerance=ang)
    geometry = cone.build_cone(spec)
    monkeypatch.undo()
    return len(rounds), geometry.samples


@pytest.mark.parametrize("name", sorted(SPINES))
def test_bench_tubes_are_sampled_in_one_round(monkeypatch, name):
    spine = SPINES[name]()
    rounds = [sampled(monkeypatch, spine, tol, ang)[0] for tol, ang in SETTINGS]
    assert rounds == [1] * len(SETTINGS), rounds


def test_a_smaller_margin_takes_more_rounds(monkeypatch):
    """FIRST_MARGIN 10 % lower: a second round on some of the settings (so the test above pins it)."""
    low = 0.9 * cone.FIRST_MARGIN
    rounds = [sampled(monkeypatch, SPINES[name](), tol, ang, low)[0] for name in sorted(SPINES) for tol, ang in SETTINGS]
    assert max(rounds) >= 2, rounds


@pytest.mark.parametrize("name", sorted(SPINES))
def test_the_first_counts_are_not_much_above_what_the_sampling_settles_on(monkeypatch, name):
    """From half the first counts the sampling adds samples only where they are needed; from
    the first counts themselves (even, one round) it keeps at most 1.8 x as many (measured
    1.15-1.72: 1.87 with FIRST_MARGIN 10 % higher)."""
    spine = SPINES[name]()
    for tol, ang in SETTINGS:
        full = sampled(monkeypatch, spine, tol, ang)[1]
        settled = sampled(monkeypatch, spine, tol, ang, 0.5 * cone.FIRST_MARGIN)[1]
        assert full <= 1.8 * settled, (tol, ang, full, settled)
