#!/usr/bin/python3
"""Benchmark: GenCone's frame modes against FreeCAD's sweep modes on the same spines.

For each spine and each pair of comparable modes, a 2 x 8 rectangle is swept by GenCone
(``build_shape``) and by Part Sweep (``Part.BRepOffsetAPI.MakePipeShell``):

    GenCone Frenet             <->  MakePipeShell setFrenetMode(True)
    GenCone RotationMinimizing <->  MakePipeShell setFrenetMode(False) (OCC's corrected Frenet)
    GenCone UpVector (UP)      <->  MakePipeShell setBiNormalMode(UP)

Printed per case: both build times and their ratio, whether each result is a valid solid, and
the smoothness figure: the largest rate (degrees per mm) at which the section turns about the
trajectory. It is measured on the shapes themselves, the same way for both: the solid is cut by
the normal plane at 60 points of the spine, the long side of the rectangle in each cut gives the
section's orientation, and consecutive orientations are compared after carrying one onto the
next by the smallest rotation between the two tangents. A flip of the section shows as a rate
of ~180 degrees over one step.

Run: /usr/bin/python3 benchmarks/bench_frames.py [--reps 3] [--json out.json]
Only ratios within one run mean anything.
"""

import argparse
import json
import math
import os
import sys
import time

sys.path.append("/usr/lib/freecad-python3/lib")
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

import FreeCAD  # noqa: E402

# FreeCAD's start-up puts the user's Mod folders first on sys.path; this checkout goes first
# again, so a GenCone installed there cannot stand in for the code measured here
while ROOT in sys.path:
    sys.path.remove(ROOT)
sys.path.insert(0, ROOT)

import Part  # noqa: E402
import numpy as np  # noqa: E402

if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

from GenCone.occ import build_shape, cone_spec  # noqa: E402

V = FreeCAD.Vector
W, H = 1.0, 4.0  # rectangle half sizes: the long side is local y (the binormal)
UP = (0.3, 0.4, 1.0)  # up vector: never along any of the spines below


def rectangle_local():
    pts = [V(-W, -H, 0), V(W, -H, 0), V(W, H, 0), V(-W, H, 0)]
    return Part.makePolygon(pts + pts[:1])


def spines():
    helix = Part.makeHelix(30, 60, 25).Edges[0]
    pts = [V((40 + 8 * math.sin(0.8 * t)) * math.cos(t), (40 + 8 * math.sin(0.8 * t)) * math.sin(t), 6 * t)
           for t in np.linspace(0, 5, 8)]
    bs = Part.BSplineCurve()
    bs.interpolate(pts)
    s_pts = [V(0, 0, 0), V(40, 30, 0), V(80, 0, 0), V(120, -30, 0), V(160, 0, 0)]
    s_curve = Part.BSplineCurve()
    s_curve.interpolate(s_pts)
    bend = Part.Wire([
        Part.makeLine(V(0, 0, 0), V(0, 0, 60)),
        Part.Arc(V(0, 0, 60), V(40 - 40 * math.cos(math.pi / 4), 0, 60 + 40 * math.sin(math.pi / 4)), V(40, 0, 100)).toShape(),
        Part.makeLine(V(40, 0, 100), V(140, 0, 100)),
    ])
    poly = Part.makePolygon([V(0, 0, 0), V(0, 0, 60), V(50, 0, 100), V(50, 70, 100), V(120, 70, 60)])
    return [("helix", helix), ("bspline3d", bs.toShape()), ("s-curve", s_curve.toShape()),
            ("line-arc-line", bend), ("polyline", poly)]


def wire_of(spine):
    return spine if spine.ShapeType == "Wire" else Part.Wire([spine])


def gencone(spine, mode):
    shape, _ = build_shape(cone_spec(spine, rectangle_local(), frame=mode, up=UP))
    return shape


def start_frame(spine, mode):
    """The section placement GenCone uses at the start, so both tools sweep the same section."""
    from GenCone.core.frames import make_frames

    spec = cone_spec(spine, rectangle_local(), frame=mode, up=UP)
    return spec.trajectory.point(np.array([0.0]))[0], make_frames(spec.trajectory, mode, UP).at(np.array([0.0]))[0]


def part_sweep(spine, mode):
    origin, frame = start_frame(spine, mode)
    n, b = frame[:, 0], frame[:, 1]
    corners = [origin + x * n + y * b for x, y in ((-W, -H), (W, -H), (W, H), (-W, H))]
    section = Part.makePolygon([V(*c) for c in corners + corners[:1]])
    ps = Part.BRepOffsetAPI.MakePipeShell(wire_of(spine))
    if mode == "Frenet":
        ps.setFrenetMode(True)
    elif mode == "RotationMinimizing":
        ps.setFrenetMode(False)
    else:
        ps.setBiNormalMode(V(*UP))
    ps.add(section)
    ps.build()
    ps.makeSolid()
    return ps.shape()


def timed(fn, reps):
    best, result, error = float("inf"), None, None
    for _ in range(reps):
        start = time.perf_counter()
        try:
            result = fn()
        except Exception as err:  # a tool that fails is reported, not fatal
            error = "%s: %s" % (type(err).__name__, str(err).splitlines()[0] if str(err) else "")
            return None, float("nan"), error
        best = min(best, time.perf_counter() - start)
    return result, best, error


def orientation_rate(shape, spine, samples=60):
    """Largest rate (degrees/mm) at which the rectangle turns about the spine, from cuts."""
    edge_list = spine.Edges
    length = sum(e.Length for e in edge_list)
    vertex_s = np.cumsum([0.0] + [e.Length for e in edge_list])
    directions, tangents, positions = [], [], []
    for k in range(samples):
        s = length * (0.02 + 0.96 * k / (samples - 1))
        if np.min(np.abs(vertex_s[1:-1] - s), initial=np.inf) < 10.0:
            continue
        acc = 0.0
        for e in edge_list:
            if acc + e.Length >= s:
                par = e.getParameterByLength(s - acc)
                p, t = e.valueAt(par), e.tangentAt(par)
                break
            acc += e.Length
        d = t.dot(p)
        cut = shape.slice(t, d)
        wires = [w for w in cut if w.isClosed()]
        if not wires:
            return float("nan")
        wire = min(wires, key=lambda w: (w.CenterOfMass - p).Length)
        longest = max(wire.Edges, key=lambda e: e.Length)
        a, b = longest.Vertexes[0].Point, longest.Vertexes[-1].Point
        u = np.array([b.x - a.x, b.y - a.y, b.z - a.z])
        tv = np.array([t.x, t.y, t.z])
        u -= (u @ tv) * tv
        directions.append(u / np.linalg.norm(u))
        tangents.append(tv)
        positions.append(s)
    rate = 0.0
    for i in range(1, len(directions)):
        t0, t1 = tangents[i - 1], tangents[i]
        axis = np.cross(t0, t1)
        sin = np.linalg.norm(axis)
        u = directions[i - 1]
        if sin > 1e-12:
            axis /= sin
            ang = math.atan2(sin, t0 @ t1)
            u = u * math.cos(ang) + np.cross(axis, u) * math.sin(ang) + axis * (axis @ u) * (1 - math.cos(ang))
        turn = math.degrees(math.atan2(np.cross(u, directions[i]) @ t1, u @ directions[i]))
        turn = (turn + 90) % 180 - 90  # the long side has no arrow: directions are modulo 180
        rate = max(rate, abs(turn) / (positions[i] - positions[i - 1]))
    return rate


def describe(shape):
    if shape is None:
        return "failed"
    return "valid solid" if (shape.ShapeType == "Solid" and shape.isValid()) else "%s, valid=%s" % (shape.ShapeType, shape.isValid())


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--reps", type=int, default=3)
    parser.add_argument("--json")
    args = parser.parse_args()
    print("GenCone frame modes vs Part Sweep modes: 2 x 8 rectangle, FreeCAD %s" % ".".join(FreeCAD.Version()[:3]))
    print("rate = largest turn of the section about the spine, degrees per mm (cuts at 60 spine points)")
    print("%-14s %-19s %9s %9s %7s %10s %10s  %-14s %s" % ("spine", "mode", "GC ms", "PS ms", "ratio", "GC rate",
                                                            "PS rate", "GenCone", "Part Sweep"))
    rows = []
    for name, spine in spines():
        for mode in ("Frenet", "RotationMinimizing", "UpVector"):
            gc, t_gc, e_gc = timed(lambda: gencone(spine, mode), args.reps)
            ps, t_ps, e_ps = timed(lambda: part_sweep(spine, mode), args.reps)
            r_gc = orientation_rate(gc, spine) if gc is not None else float("nan")
            r_ps = orientation_rate(ps, spine) if ps is not None and ps.Solids else float("nan")
            row = dict(spine=name, mode=mode, gencone_ms=1e3 * t_gc, sweep_ms=1e3 * t_ps,
                       ratio=t_gc / t_ps if t_ps == t_ps and t_ps > 0 else float("nan"),
                       gencone_rate=r_gc, sweep_rate=r_ps, gencone=e_gc or describe(gc), sweep=e_ps or describe(ps))
            rows.append(row)
            print("%-14s %-19s %9.1f %9.1f %7.2f %10.3f %10.3f  %-14s %s" % (
                name, mode, row["gencone_ms"], row["sweep_ms"], row["ratio"], r_gc, r_ps, row["gencone"][:14],
                row["sweep"][:60]))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
