#!/usr/bin/python3
"""Benchmark: rays against generalized cones, GenCone's exact cone (GenCone.core.raycast) beside
OCC's intersection of the same lines with the built solid (issue 21).

Cases (each at Tolerance 1e-4):

* a round tube: a circle r = 2.5 along a 3D B-spline through 8 points (``wave``);
* a profiled, twisted ellipse (3 x 1.8, profile 1 -> 1.4 -> 0.8, 90 degrees of twist) along it;
* a 3D section (a circle r = 2.5 whose height waves by 0.8 twice round it) with a third profile
  1 -> 0.4 along it: cast as a surface (grid seeds, Newton on the exact X(p, v)).

Rays: --rays (10 000) from about 24 mm off the spine, aimed at points within 1.5 mm of it
(most hit the cone twice). GenCone casts all of them at once (``intersect``, the spec read
from the same inputs the shape is built from). OCC casts the first --occ-rays (100) two ways
through Part, the fastest route kept for the rate: ``Shape.section`` of the line segment with
the solid, and each face's own ``LineSegment.intersectCS(face.Surface)`` after a bounding-box
test (BRepIntCurveSurface's work, face by face, without its trimming: these faces are whole
B-spline patches).

Accuracy: the distance of each hit to the *exact* cone is not OCC's business: its hits lie on
the built faces, within Tolerance of the exact cone. Printed: the largest difference between
GenCone's hits and OCC's section hits (the build's error seen along the rays), and GenCone's
own residual (the hit's point, the exact cone evaluated at its (p, v), against its ray). Target: GenCone's
rate at least 10x OCC's, at the same or better accuracy.

Run: /usr/bin/python3 benchmarks/bench_raycast.py [--rays 10000] [--occ-rays 100] [--json out.json]
"""

import argparse
import json
import platform
import time

from _paths import ROOT  # noqa: E402,F401  (FreeCAD's libraries, this checkout first, tests/freecad)

import numpy as np  # noqa: E402

import FreeCAD  # noqa: E402

import Part  # noqa: E402

from GenCone.core.raycast import intersect  # noqa: E402
from GenCone.occ import build_shape, cone_spec  # noqa: E402
from helpers import wave, wavy_ring  # noqa: E402  (the tests' spine and 3D section)

V = FreeCAD.Vector
TOLERANCE = 1e-4
REACH = 400.0


def cases():
    spine = wave()
    yield "round tube", cone_spec(spine, Part.makeCircle(2.5), tolerance=TOLERANCE), spine
    ellipse = Part.Ellipse(V(0, 0, 0), 3.0, 1.8).toShape()
    yield "profiled twisted ellipse", cone_spec(spine, ellipse, profile=[(0, 1.0), (0.5, 1.4), (1, 0.8)], twist=90.0,
                                                tolerance=TOLERANCE), spine
    yield "3D section, third profile", cone_spec(spine, wavy_ring(2.5), profile3=[(0, 1.0), (1, 0.4)],
                                                 tolerance=TOLERANCE), spine


def make_rays(edge, count, seed=11):
    rng = np.random.default_rng(seed)
    a, b = edge.FirstParameter, edge.LastParameter
    aims = np.array([tuple(edge.valueAt(a + t * (b - a))) for t in rng.uniform(0.05, 0.95, count)])
    aims += rng.normal(size=(count, 3)) * 1.5
    starts = aims + 24.0 * rng.normal(size=(count, 3)) / np.sqrt(3.0)
    d = aims - starts
    return starts, d / np.linalg.norm(d, axis=1)[:, None]


def occ_section(shape, o, d):
    out = []
    for k in range(len(o)):
        cut = shape.section(Part.makeLine(V(*o[k]), V(*(o[k] + REACH * d[k]))))
        out.append(sorted(float(np.dot(np.array(x.Point) - o[k], d[k])) for x in cut.Vertexes))
    return out


def occ_faces(shape, o, d):
    faces = [(f.BoundBox, f.Surface) for f in shape.Faces]
    out = []
    for k in range(len(o)):
        line = Part.LineSegment(V(*o[k]), V(*(o[k] + REACH * d[k])))
        hits = []
        for box, surface in faces:
            if box.intersect(V(*o[k]), V(*d[k])):
                points, _ = line.intersectCS(surface)
                hits += [float(np.dot(np.array((p.X, p.Y, p.Z)) - o[k], d[k])) for p in points]
        out.append(sorted(hits))
    return out


def residual(o, d, hits):
    """The largest distance of GenCone's hit points from their rays: the points are the exact
    cone evaluated at the hits' (p, v), so this is how far the solve is from the ray."""
    rel = hits.point - o[hits.ray]
    along = np.einsum("mi,mi->m", rel, d[hits.ray])
    return float(np.max(np.linalg.norm(rel - along[:, None] * d[hits.ray], axis=1))) if len(along) else 0.0


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--rays", type=int, default=10000)
    parser.add_argument("--occ-rays", type=int, default=100)
    parser.add_argument("--json")
    args = parser.parse_args()
    print("FreeCAD %s, OCC %s, numpy %s, Python %s" % (".".join(FreeCAD.Version()[:3]), Part.OCC_VERSION,
                                                       np.__version__, platform.python_version()))
    rows = []
    for name, spec, spine in cases():
        shape, _ = build_shape(spec)
        o, d = make_rays(spine, args.rays)
        intersect(spec, o[:50], d[:50])  # (the first call imports and caches)
        t = time.perf_counter()
        hits = intersect(spec, o, d)
        gencone_time = time.perf_counter() - t
        m = args.occ_rays
        t = time.perf_counter()
        by_section = occ_section(shape, o[:m], d[:m])
        section_time = time.perf_counter() - t
        t = time.perf_counter()
        occ_faces(shape, o[:m], d[:m])
        faces_time = time.perf_counter() - t
        gencone_rate = args.rays / gencone_time
        occ_rate = m / min(section_time, faces_time)
        worst, mismatched = 0.0, 0
        for k in range(m):
            mine = hits.distance[hits.ray == k]
            if len(mine) != len(by_section[k]):
                mismatched += 1
                continue
            if len(mine):
                worst = max(worst, float(np.max(np.abs(mine - np.array(by_section[k])))))
        own = residual(o, d, hits)
        row = {"case": name, "rays": args.rays, "hits": int(len(hits.ray)), "gencone_s": gencone_time,
               "gencone_rays_per_s": gencone_rate, "occ_section_ms_per_ray": 1e3 * section_time / m,
               "occ_faces_ms_per_ray": 1e3 * faces_time / m, "occ_rays_per_s": occ_rate,
               "ratio": gencone_rate / occ_rate, "max_diff_to_occ_mm": worst, "count_mismatches": mismatched,
               "gencone_residual_mm": own, "faces": len(shape.Faces)}
        rows.append(row)
        print("%-26s GenCone %6d rays %.2f s (%.0f rays/s, %d hits, residual %.1e mm) | OCC section %.1f ms/ray, "
              "faces %.1f ms/ray (%d faces) | %.0fx OCC's rate [%s] | hits differ by %.1e mm (Tolerance %g), "
              "%d of %d rays with another count" % (
                  name, args.rays, gencone_time, gencone_rate, len(hits.ray), own, row["occ_section_ms_per_ray"],
                  row["occ_faces_ms_per_ray"], len(shape.Faces), row["ratio"],
                  "met" if row["ratio"] >= 10 else "MISSED", worst, TOLERANCE, mismatched, m))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
