#!/usr/bin/python3
"""Fuzz branched cones: random planar trees (1 to 4 forks at random angles, straight or arc
branches of random lengths, a circle of random radius) or, with --kind 3d, random 3D trees with
a circle of its own on every branch (the general junction), each built (GenCone.occ.branched) and,
when GenCone builds it, judged by code that is not GenCone's: BRepCheck, OCC's boolean check,
FreeCAD's mesh kernel (self-intersections of a triangulation at 1 % of the radius, confirmed on
one of triangles at most r/4 long, its volume
within 2.5 % of the solid's: a chord's deficit is 1.3 %) and OCC's normals across every seam off the caps (G1 below 1e-9 rad).

Prints the counts: ok (built and judged sound), refused (a GenConeError, its message printed),
bad (built but the judge disagrees: must be 0) and crashes (any other exception: must be 0).

Run: /usr/bin/python3 benchmarks/fuzz_branching.py [--count 300] [--start 0] [--kind planar|3d]
"""

import argparse
import math
import random
import sys
import time

from _paths import ROOT  # noqa: E402,F401  (FreeCAD's libraries, this checkout first, tests/freecad)

import FreeCAD  # noqa: E402
import Mesh  # noqa: E402,F401
import MeshPart  # noqa: E402
import Part  # noqa: E402

from GenCone.core.errors import GenConeError  # noqa: E402
from GenCone.occ.branched import branched_shape  # noqa: E402

import seams  # noqa: E402
from helpers import well_shaped_crossings  # noqa: E402

V = FreeCAD.Vector


def direction(angle):
    a = math.radians(angle)
    return V(math.cos(a), math.sin(a), 0)


def random_tree(seed):
    """(branches, radius) of case ``seed``."""
    rng = random.Random(seed)
    radius = rng.uniform(0.5, 4.0)
    pieces = [Part.makeLine(V(0, -rng.uniform(15, 50), 0), V(0, 0, 0))]
    tips = [(V(0, 0, 0), 90.0)]
    for _ in range(rng.randint(1, 4)):
        p, heading = tips.pop(rng.randrange(len(tips)))
        left, right = rng.uniform(15, 80), rng.uniform(15, 80)
        for t in (heading - left, heading + right):
            length = rng.uniform(10, 50)
            q = p + direction(t) * length
            if rng.random() < 0.3:  # an arc through a point off the chord
                mid = p + direction(t) * (length / 2) + direction(t + 90) * rng.uniform(-0.3, 0.3) * length
                edge = Part.Arc(p, mid, q).toShape()
                tangent = edge.tangentAt(edge.LastParameter)
                pieces.append(edge)
                tips.append((q, math.degrees(math.atan2(tangent.y, tangent.x))))
            else:
                pieces.append(Part.makeLine(p, q))
                tips.append((q, t))
    return pieces, radius


def random_tree_3d(seed):
    """(branches, radii) of 3D case ``seed``: 1 to 4 forks turning 20-80 degrees off their parent
    about random axes, straight or arc branches, and a radius per branch (0.5 to 4 at the trunk,
    each child 0.6 to 1 times its parent's): the general junction's case."""
    rng = random.Random(10000 + seed)
    radii = [rng.uniform(0.5, 4.0)]
    pieces = [Part.makeLine(V(0, 0, -rng.uniform(15, 50)), V(0, 0, 0))]
    tips = [(V(0, 0, 0), V(0, 0, 1), radii[0])]
    for _ in range(rng.randint(1, 4)):
        p, heading, r = tips.pop(rng.randrange(len(tips)))
        axis = heading.cross(V(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)))
        if axis.Length < 1e-6:
            axis = heading.cross(V(1, 0, 0)) if abs(heading.x) < 0.9 else heading.cross(V(0, 1, 0))
        axis.normalize()
        side = axis.cross(heading)
        for sign in (-1, 1):
            turn = math.radians(rng.uniform(20, 80))
            h = heading * math.cos(turn) + side * (sign * math.sin(turn))
            length = rng.uniform(10, 50)
            q = p + h * length
            rk = r * rng.uniform(0.6, 1.0)
            if rng.random() < 0.3:  # an arc through a point off the chord, in a random plane
                off = h.cross(V(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)))
                if off.Length > 1e-6:
                    off.normalize()
                    edge = Part.Arc(p, p + h * (length / 2) + off * (rng.uniform(-0.3, 0.3) * length), q).toShape()
                    pieces.append(edge)
                    radii.append(rk)
                    tangent = edge.tangentAt(edge.LastParameter)
                    tangent.normalize()
                    tips.append((q, tangent, rk))
                    continue
            pieces.append(Part.makeLine(p, q))
            radii.append(rk)
            tips.append((q, h, rk))
    return pieces, radii


def case(kind, seed):
    """(branches, sections, radius) of case ``seed`` of ``kind`` ("planar": one circle for all;
    "3d": a circle per branch, ``radius`` the smallest, which the judge's mesh reads)."""
    if kind == "planar":
        branches, radius = random_tree(seed)
        return branches, Part.makeCircle(radius), radius
    branches, radii = random_tree_3d(seed)
    return branches, [Part.makeCircle(r) for r in radii], min(radii)


def judge(solid, radius):
    """None when the solid is sound, else what is wrong (no GenCone code). The mesh's deflection
    is 1 % of the section's radius."""
    from GenCone.occ.guard import occ_problems  # OCC's own checks, as Part's Check geometry runs them

    if not solid.isValid():
        return "BRepCheck fails"
    problems = occ_problems(solid)
    if problems:
        return "OCC's check: %s" % "; ".join(problems)[:200]
    mesh = MeshPart.meshFromShape(Shape=solid, LinearDeflection=0.01 * radius)
    # BRepMesh's triangles on long thin faces (sections of r 0.2 over 40 mm) are slivers that
    # cross each other where the faces do not (one face alone: 1, 12, then 1 crossing at
    # deflections 1, 0.3, 0.1 % of r): the faces the crossing triangles lie on are meshed again
    # with triangles at most r/4 long
    _, crossings = well_shaped_crossings(solid, mesh, near=0.05 * radius, length=0.25 * radius)
    if crossings:
        return "the mesh intersects itself (%d pairs; %d in a mesh of triangles at most r/4 long)" % (
            len(mesh.getSelfIntersections()), crossings)
    # chords 1 % of the radius deep hold (4/3) 1 % less than their circle: 2.5 % is a chord's
    # deficit, a face missing from the mesh is far more
    if abs(mesh.Volume - solid.Volume) > 0.025 * abs(solid.Volume):
        return "volume %.6g, the mesh's %.6g" % (solid.Volume, mesh.Volume)
    smooth = [s.angle for s in seams.seam_angles(solid, samples=30) if s.angle < 1.0]
    if max(smooth) >= 1e-9:
        return "a seam off the caps at %.3g rad" % max(smooth)
    return None


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--count", type=int, default=300)
    parser.add_argument("--start", type=int, default=0)
    parser.add_argument("--kind", choices=("planar", "3d"), default="planar",
                        help="planar trees with one section, or 3D trees with one section per branch")
    args = parser.parse_args()
    counts = {"ok": 0, "refused": 0, "bad": 0, "crashes": 0}
    start = time.perf_counter()
    for seed in range(args.start, args.start + args.count):
        branches, sections, radius = case(args.kind, seed)
        try:
            solid, _ = branched_shape(branches, sections, tolerance=1e-3)
        except GenConeError as err:
            counts["refused"] += 1
            print("%5d refused: %s" % (seed, str(err)[:150]))
            continue
        except Exception as err:  # noqa: BLE001 (a crash is what the fuzz is for)
            counts["crashes"] += 1
            print("%5d CRASH %s: %s" % (seed, type(err).__name__, err))
            continue
        verdict = judge(solid, radius)
        if verdict is None:
            counts["ok"] += 1
        else:
            counts["bad"] += 1
            print("%5d BAD: %s" % (seed, verdict))
    print("cases %d..%d: %s in %.0f s" % (args.start, args.start + args.count - 1, counts, time.perf_counter() - start))
    return 0 if counts["bad"] == counts["crashes"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
