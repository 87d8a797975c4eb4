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
   (the general junction's bridges; GenCone fills it with three quads, exactly G1), beside
   GenCone's own fill of the same hole, its time and seam angle by the same normals.
3. Binary trees in 3D with one section per branch (random_3d_tree): the general junction's
   time per junction, certificates and tilts.
4. Random trees on a lattice (tests/freecad/lattice_trees.py: junctions of valence 3 to 6,
   branches straight, a circle r = 1): 10 to 1 000 branches, each size in a fresh process,
   total time, time per junction and the process's peak memory (the issue's targets: 100
   branches under 10 s, 1 000 without running out of memory).

Run: /usr/bin/python3 benchmarks/bench_branching.py [--depth 5] [--json out.json]
"""

import argparse
import json
import math
import os
import sys
import time

from _paths import ROOT  # noqa: E402,F401  (FreeCAD's libraries, this checkout first, tests/freecad)

import numpy as np  # noqa: E402

import FreeCAD  # noqa: E402
import Part  # noqa: E402

from GenCone.core import branching  # noqa: E402
from GenCone.core.cone import build_cone  # noqa: E402
from GenCone.core.g1.bridge import patch_end  # noqa: E402
from GenCone.core.bspline import Nurbs  # noqa: E402
from GenCone.occ import cone_spec  # noqa: E402
from GenCone.occ.branched import _bridge_surface, _hole_face, _quad_face, branched_shape  # noqa: E402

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


def random_3d_tree(depth, seed=1, length=40.0):
    """A binary tree in 3D: each fork turns 35-50 degrees off its parent about a random axis, each
    level 0.8 times as long, and every branch gets its own section (radius 1 at the trunk, 0.85
    times its parent's at each level, one twig of a pair thinner): the general junction's case."""
    rng = np.random.default_rng(seed)
    pieces, radii = [Part.makeLine(V(0, 0, -length), V(0, 0, 0))], [1.0]
    tips = [(np.zeros(3), np.array([0.0, 0.0, 1.0]), length, 1.0)]
    for level in range(depth):
        new = []
        for p, heading, size, r in tips:
            side = np.cross(heading, rng.normal(size=3))
            side /= np.linalg.norm(side)
            for k, sign in enumerate((-1, 1)):
                turn = math.radians(rng.uniform(35, 50))
                h = math.cos(turn) * heading + sign * math.sin(turn) * side
                q = p + h * (0.8 * size)
                pieces.append(Part.makeLine(V(*p), V(*q)))
                rk = r * 0.85 * (1.0 if k == 0 else 0.8)
                radii.append(rk)
                new.append((q, h, 0.8 * size, rk))
        tips = new
    return pieces, radii


def scale_rows_3d(depth):
    rows = []
    for k in range(1, depth + 1):
        branches, radii = random_3d_tree(k)
        start = time.perf_counter()
        solid, report = branched_shape(branches, [Part.makeCircle(r) for r in radii], tolerance=1e-3)
        total = time.perf_counter() - start
        fills = [f for j in report["junctions"].values() for f in j.fills]
        row = {"branches": len(branches), "junctions": len(report["junctions"]), "total_s": total,
               "per_junction_s": total / len(report["junctions"]), "faces": len(solid.Faces),
               "valid": solid.isValid(), "volume": solid.Volume,
               "certificate_max": max(max(f.seams) for f in fills),
               "tilts_deg": sorted({round(math.degrees(j.tilt), 2) for j in report["junctions"].values()})}
        if k <= 2:
            row["seam_max_rad"] = smooth_max(solid)
        rows.append(row)
        print("%4d branches %4d junctions: %.3f s total, %.1f ms a junction (all stages), %d faces, valid %s, "
              "fills certified to %.2g, tilts %s deg%s" % (
                  row["branches"], row["junctions"], total, 1e3 * row["per_junction_s"], row["faces"], row["valid"],
                  row["certificate_max"], row["tilts_deg"],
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
        row, cross, cross2 = patch_end(geometry.patches[0], 0, second=True)
        ends.append((branching.JunctionEnd(row, cross, np.array([a.x, a.y, a.z]), np.array([u.x, u.y, u.z]), cross2),
                     geometry))
    return ends, normal


def _edge_angles(edges_faces, other):
    """The largest angle between ``other``'s normals (a face) and each face's along its edge."""
    worst = 0.0
    for edge, face in edges_faces:
        for k in range(1, 101):
            p = edge.valueAt(edge.FirstParameter + k * (edge.LastParameter - edge.FirstParameter) / 101)
            f = other(p)
            n1 = f.normalAt(*f.Surface.parameter(p))
            n2 = face.normalAt(*face.Surface.parameter(p))
            # (atan2 of the cross and dot products: getAngle's arccos cannot tell below 1.5e-8 rad)
            a = math.atan2(n1.cross(n2).Length, abs(n1.dot(n2)))
            worst = max(worst, a)
    return worst


def occ_fill(radii):
    """Surface::Filling with G1 on the bridges round the upper hole of a Y of these radii, and
    GenCone's own fill of the same hole: planar (equal sections: a plane) or the general
    junction's three quads (its bridges: both fills get the same)."""
    ends, normal = y_ends(radii)
    planar = max(radii) == min(radii)
    if planar:
        junction = branching.planar_y_junction([e for e, _ in ends], normal)
    else:
        junction = branching.y_junction([e for e, _ in ends])
    bridges = [_bridge_surface(*b).toShape() for b in junction.bridges]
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
        pairs = [(shell.Shape.getElement(e), shell.Shape.getElement(f)) for e, f in boundary]
        worst = _edge_angles(pairs, lambda p: filled.Faces[0])
        # GenCone's fill of the same hole, timed as built, judged by the same normals
        start = time.perf_counter()
        if planar:
            faces = [_hole_face(junction.holes[0])]
        else:
            from GenCone.core.g1.fill import fill_hole

            hole = fill_hole(*zip(*[branching._side(*b, 0) for b in junction.bridges]))
            faces = [_quad_face(q) for q in hole.quads]
        gencone = time.perf_counter() - start

        def nearest(p):
            return min(faces, key=lambda f: f.distToShape(Part.Vertex(p))[0])

        ours = _edge_angles(pairs, nearest)
        inner = 0.0
        if not planar:  # the seams between GenCone's quads (the spokes)
            from GenCone.occ.build import _sewn_shell

            sewn, _ = _sewn_shell(faces)
            inner = max([s.angle for s in seams.seam_angles(sewn, samples=100)] or [0.0])
        return {"radii": list(radii), "boundary_edges": len(boundary), "occ_time_s": seconds, "occ_seam_max_rad": worst,
                "occ_valid": filled.isValid(), "gencone_s": gencone, "gencone_seam_max_rad": max(ours, inner),
                "gencone_faces": len(faces)}
    finally:
        FreeCAD.closeDocument(doc.Name)


def curve_mid(curve):
    from GenCone.core.g1 import bezier

    return bezier.evaluate(curve, [0.5])[0]


def lattice_row(edges):
    """One lattice tree built in this process: its figures (run by lattice_rows in a child)."""
    import resource
    from collections import Counter

    from lattice_trees import lattice_tree

    pieces = lattice_tree(edges)
    start = time.perf_counter()
    solid, report = branched_shape(pieces, Part.makeCircle(1.0), tolerance=1e-3)
    total = time.perf_counter() - start
    valences = Counter(n.valence for n in report["tree"].junctions)
    return {"edges": edges, "branches": len(report["tree"].branches), "junctions": len(report["junctions"]),
            "valences": {str(k): v for k, v in sorted(valences.items())}, "total_s": total,
            "per_junction_s": total / len(report["junctions"]), "faces": len(solid.Faces), "valid": solid.isValid(),
            "volume_positive": solid.Volume > 0,
            "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


def lattice_rows(sizes):
    import subprocess

    rows = []
    for edges in sizes:
        out = subprocess.run([sys.executable, os.path.abspath(__file__), "--lattice-row", str(edges)],
                             capture_output=True, text=True, timeout=3600)
        lines = [line for line in out.stdout.splitlines() if line.startswith("{")]
        if out.returncode or not lines:
            print("  %d lattice edges: failed (%s)" % (edges, (out.stderr.strip().splitlines() or ["?"])[-1]))
            continue
        row = json.loads(lines[-1])
        rows.append(row)
        print("%5d branches %4d junctions (valences %s): %.2f s total, %.0f ms a junction, %d faces, valid %s, "
              "peak memory %.0f MB" % (row["branches"], row["junctions"], ", ".join(
                  "%s: %d" % kv for kv in row["valences"].items()), row["total_s"], 1e3 * row["per_junction_s"],
                  row["faces"], row["valid"], row["peak_mb"]))
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--depth", type=int, default=5)
    parser.add_argument("--json")
    parser.add_argument("--lattice", default="10,30,100,300,1000",
                        help="lattice tree sizes (edges), comma-separated; empty: none")
    parser.add_argument("--lattice-row", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.lattice_row:
        print(json.dumps(lattice_row(args.lattice_row)))
        return
    print("1. Binary planar trees: the whole build (tree, checks, cones, junctions, sewing, solid) against their size")
    rows = scale_rows(args.depth)
    print()
    print()
    print("2. Binary trees in 3D, one section per branch (the general junction)")
    rows3d = scale_rows_3d(min(args.depth, 4))
    print()
    print("3. A Y junction's upper hole: OCC's Surface::Filling (G1 on the bridges) against GenCone's fill of it")
    fills = []
    for radii, label in (((3.0, 3.0, 3.0), "planar hole (equal sections)"),
                         ((3.0, 3.0, 4.0), "non-planar hole (third section r 4)")):
        row = occ_fill(radii)
        fills.append(row)
        print("  %-38s Surface::Filling: %.1f ms, seam angle %.3g rad, valid %s; GenCone (%s): %.2f ms, seam angle %.3g rad" % (
            label, 1e3 * row["occ_time_s"], row["occ_seam_max_rad"], row["occ_valid"],
            "a plane" if row["gencone_faces"] == 1 else "%d quads" % row["gencone_faces"],
            1e3 * row["gencone_s"], row["gencone_seam_max_rad"]))
    print()
    print("4. Random lattice trees (junctions of valence 3 to 6), each size in a fresh process")
    lattice = lattice_rows([int(x) for x in args.lattice.split(",") if x.strip()])
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"trees": rows, "trees_3d": rows3d, "fills": fills, "lattice": lattice}, f, indent=1)
        print("JSON written to %s" % args.json)


if __name__ == "__main__":
    main()
