#!/usr/bin/python3
"""Benchmark: branched cones (GenCone.make_branched_cone's shape, GenCone.occ.branched).

1. Time per junction against the number of branches: planar binary trees of depth 1..D
   (3, 7, 15, 31, 63 branches, straight, see binary_tree; a circle r = 1),
   the whole build (tree, per-branch check and cone, junctions, sewing, the solid) and the
   junctions' share, with each solid's validity and largest seam angle off the caps (OCC's
   normals, tests/freecad/seams.py, on the smaller trees).
2. OCC's route to the same holes, side by side: FreeCAD's Surface::Filling (BRepFill_Filling /
   GeomPlate) with G1 conditions on the bridges around a hole, its time and its largest seam
   angle against them, (a) on a planar hole of a symmetric Y (which GenCone closes by a plane,
   exactly G1) and (b) on the non-planar hole of a Y whose third branch has a larger section
   (GenCone's bridges there, built without the planar test; GenCone refuses that junction today).

Run: /usr/bin/python3 benchmarks/bench_branching.py [--depth 5] [--json out.json]
"""

import argparse
import json
import math
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
for lib in ("/usr/lib/freecad-python3/lib", "/usr/lib/freecad/lib"):
    if os.path.isdir(lib) and lib not in sys.path:
        sys.path.append(lib)

import numpy as np  # noqa: E402

import FreeCAD  # noqa: E402
import Part  # noqa: E402

sys.path.insert(0, ROOT)  # after FreeCAD: a GenCone under FreeCAD's Mod folder must not stand in for this one
sys.path.insert(0, os.path.join(ROOT, "tests", "freecad"))

from GenCone.core import branching  # noqa: E402
from GenCone.core.cone import build_cone  # noqa: E402
from GenCone.core.g1.bridge import patch_end  # noqa: E402
from GenCone.core.bspline import Nurbs  # noqa: E402
from GenCone.occ import cone_spec  # noqa: E402
from GenCone.occ.branched import _bridge_face, _hole_face, branched_shape  # noqa: E402

import seams  # noqa: E402

V = FreeCAD.Vector


def direction(angle):
    a = math.radians(angle)
    return V(math.cos(a), math.sin(a), 0)


def binary_tree(depth, length=40.0, turn=40.0, shrink=0.8, decay=0.75):
    """A planar binary tree: each fork turns +-turn * decay^level off its parent (80 to 19 degrees
    apart over five levels), each level 0.8 times as long: the largest that stays clear of itself
    at depth 5 (63 branches); deeper, its twigs cross (refused)."""
    pieces, tips = [Part.makeLine(V(0, -length, 0), V(0, 0, 0))], [(V(0, 0, 0), 90.0, length)]
    for level in range(depth):
        new = []
        for p, heading, size in tips:
            for t in (-turn * decay ** level, turn * decay ** level):
                q = p + direction(heading + t) * (shrink * size)
                pieces.append(Part.makeLine(p, q))
                new.append((q, heading + t, shrink * size))
        tips = new
    return pieces


def smooth_max(shape):
    return max(s.angle for s in seams.seam_angles(shape, samples=100) if s.angle < 1.0)


def scale_rows(depth):
    rows = []
    for k in range(1, depth + 1):
        branches = binary_tree(k)
        start = time.perf_counter()
        solid, report = branched_shape(branches, Part.makeCircle(1.0), tolerance=1e-3)
        total = time.perf_counter() - start
        row = {"branches": len(branches), "junctions": len(report["junctions"]), "total_s": total,
               "per_junction_s": total / len(report["junctions"]), "faces": len(solid.Faces),
               "valid": solid.isValid(), "volume": solid.Volume}
        if k <= 3:
            row["seam_max_rad"] = smooth_max(solid)
        rows.append(row)
        print("%4d branches %4d junctions: %.3f s total, %.1f ms a junction (all stages), %d faces, valid %s%s" % (
            row["branches"], row["junctions"], total, 1e3 * row["per_junction_s"], row["faces"], row["valid"],
            ", seams off the caps <= %.2g rad" % row["seam_max_rad"] if "seam_max_rad" in row else ""))
    return rows


def y_ends(radii, length=40.0, angles=(180, 60, -60)):
    """The JunctionEnds of a planar Y at the origin (one cone per branch, circle radii[k]), at the
    limit distance for the largest section."""
    normal = np.array([0.0, 0.0, 1.0])
    d = 1.8 * max(radii)
    ends = []
    for angle, r in zip(angles, radii):
        u = direction(angle)
        a, b = u * d, u * length  # each branch from its limit section outwards
        spec = cone_spec(Part.makeLine(a, b), Part.makeCircle(r), frame="UpVector", up=(0, 0, 1), tolerance=1e-4,
                         solid=False)
        geometry = build_cone(spec)
        row, cross = patch_end(geometry.patches[0], 0)
        ends.append((branching.JunctionEnd(row, cross, np.array([a.x, a.y, a.z]), np.array([u.x, u.y, u.z])), geometry))
    return ends, normal


def occ_fill(radii):
    """Surface::Filling with G1 on the bridges round the upper hole of a Y of these radii."""
    ends, normal = y_ends(radii)
    junction = branching.planar_y_junction([e for e, _ in ends], normal, require_planar=False)
    bridges = [_bridge_face(*b) for b in junction.bridges]
    hole = _hole_face(junction.holes[0]) if max(radii) == min(radii) else None
    doc = FreeCAD.newDocument("Fill")
    try:
        shell = doc.addObject("Part::Feature", "Bridges")
        shell.Shape = Part.Compound(bridges)
        boundary = []
        for curve in junction.holes[0]:
            first, last = curve[0], curve[-1]
            for fi, face in enumerate(shell.Shape.Faces):
                for ei, edge in enumerate(face.Edges):
                    a, b = edge.valueAt(edge.FirstParameter), edge.valueAt(edge.LastParameter)
                    pa, pb = V(*first), V(*last)
                    if min((a - pa).Length + (b - pb).Length, (a - pb).Length + (b - pa).Length) < 1e-7 and \
                            (edge.valueAt(0.5 * (edge.FirstParameter + edge.LastParameter)) - V(*curve_mid(curve))).Length < 1e-6:
                        index = [i for i, e in enumerate(shell.Shape.Edges) if e.isSame(edge)][0]
                        boundary.append(("Edge%d" % (index + 1), "Face%d" % (fi + 1)))
        fill = doc.addObject("Surface::Filling", "Fill")
        fill.BoundaryEdges = [(shell, e) for e, _ in boundary]
        fill.BoundaryFaces = [f for _, f in boundary]
        fill.BoundaryOrder = [1] * len(boundary)
        start = time.perf_counter()
        doc.recompute()
        seconds = time.perf_counter() - start
        filled = fill.Shape
        worst = 0.0
        for (e, f) in boundary:
            edge, face = shell.Shape.getElement(e), shell.Shape.getElement(f)
            for k in range(1, 101):
                p = edge.valueAt(edge.FirstParameter + k * (edge.LastParameter - edge.FirstParameter) / 101)
                n1 = filled.Faces[0].normalAt(*filled.Faces[0].Surface.parameter(p))
                n2 = face.normalAt(*face.Surface.parameter(p))
                a = n1.getAngle(n2)
                worst = max(worst, min(a, math.pi - a))
        gencone = None
        if hole is not None:
            start = time.perf_counter()
            _hole_face(junction.holes[0])
            gencone = time.perf_counter() - start
        return {"radii": list(radii), "boundary_edges": len(boundary), "occ_time_s": seconds, "occ_seam_max_rad": worst,
                "occ_valid": filled.isValid(), "gencone_plane_s": gencone}
    finally:
        FreeCAD.closeDocument(doc.Name)


def curve_mid(curve):
    from GenCone.core.g1 import bezier

    return bezier.evaluate(curve, [0.5])[0]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--depth", type=int, default=5)
    parser.add_argument("--json")
    args = parser.parse_args()
    print("1. Binary planar trees: the whole build (tree, checks, cones, junctions, sewing, solid) against their size")
    rows = scale_rows(args.depth)
    print()
    print("2. A Y junction's upper hole: OCC's Surface::Filling (G1 on the bridges) against GenCone")
    fills = []
    for radii, label in (((3.0, 3.0, 3.0), "planar hole (equal sections)"),
                         ((3.0, 3.0, 4.0), "non-planar hole (third section r 4)")):
        row = occ_fill(radii)
        fills.append(row)
        gencone = ("a planar face, exactly G1 (normals equal: 0 rad), %.2f ms" % (1e3 * row["gencone_plane_s"])
                   if row["gencone_plane_s"] is not None else "refused today (the G1 hole fill is to come)")
        print("  %-38s Surface::Filling: %.1f ms, seam angle %.3g rad, valid %s; GenCone: %s" % (
            label, 1e3 * row["occ_time_s"], row["occ_seam_max_rad"], row["occ_valid"], gencone))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"trees": rows, "fills": fills}, f, indent=1)
        print("JSON written to %s" % args.json)


if __name__ == "__main__":
    main()
