#!/usr/bin/python3
"""Benchmark (issue 17): how good a tube's normals are, GenCone against Part Sweep.

bench_tube's tubes (a circle r = 2.5 along the 3D B-spline and along FreeCAD's helix, Frenet),
built by GenCone (at Tolerance 1e-3 and 1e-5 mm) and by Part Sweep (MakePipeShell defaults).
Measured with OCC alone (tests/freecad/seams.py: no GenCone code judges GenCone):

* normal error: the largest angle between a face's normal (``Face.normalAt``) and the exact
  tube's (the unit direction from the nearest spine point), on 40 x 40 points of each lateral
  face plus its knot spans' middles;
* seams: the largest normal angle across the seams between lateral faces (100 points each),
  where the exact tube is smooth; the planar caps' edges are creases and are left out;
* the lateral face count.

Run: /usr/bin/python3 benchmarks/bench_normals.py
"""

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "tests", "freecad"))

import bench_tube  # noqa: E402  (sets up FreeCAD and this checkout first on sys.path)
import Part  # noqa: E402

import seams  # noqa: E402
from GenCone.occ import build_shape, cone_spec  # noqa: E402

R = 2.5


def lateral(shape, seam):
    return all(not isinstance(shape.Faces[i].Surface, Part.Plane) for i in seam.faces)


def measure(shape, spine):
    normal = seams.tube_normal_error(shape, spine)
    smooth = [s.angle for s in seams.seam_angles(shape) if lateral(shape, s)]
    faces = sum(1 for f in shape.Faces if not isinstance(f.Surface, Part.Plane))
    return normal, max(smooth) if smooth else 0.0, faces


def main():
    print("%-8s %-22s %12s %12s %6s" % ("spine", "build", "normal rad", "seam rad", "faces"))
    for name, _, make in bench_tube.SPINES:
        spine = make()
        rows = [("Part Sweep (defaults)", bench_tube.build_sweep(spine, R))]
        for tol in (1e-3, 1e-5):
            spec = cone_spec(spine, Part.makeCircle(R), frame="Frenet", tolerance=tol)
            rows.append(("GenCone Tol %g" % tol, build_shape(spec)[0]))
        for label, shape in rows:
            normal, seam, faces = measure(shape, spine)
            print("%-8s %-22s %12.3g %12.3g %6d" % (name, label, normal, seam, faces))
    print("(issue 17 asks for normals within AngularTolerance, 1e-4 rad by default, and smooth seams under 1e-6 rad)")


if __name__ == "__main__":
    main()
