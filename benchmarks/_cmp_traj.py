import sys, os, importlib
sys.path.insert(0, os.path.dirname(__file__))
import bench_validity as bv
import FreeCAD, numpy as np
from GenCone.objects.cone import inputs_of
from GenCone.occ import cone_spec
from GenCone.core.validity.broadphase import aabb_pairs, near_pairs
doc = FreeCAD.newDocument("P")
import Part
V = FreeCAD.Vector
def fig8():
    pts = [V(30*np.sin(t), 15*np.sin(2*t), 0) for t in np.linspace(0, 2*np.pi, 40)]
    c = Part.BSplineCurve(); c.interpolate(pts[:-1], PeriodicFlag=True); return c.toShape()
specs = [cone_spec(**inputs_of(importlib.import_module(n).build(doc))) for n in ("picture_frame", "vase", "handrail", "ring")]
specs.append(cone_spec(fig8(), Part.makeCircle(1.0)))
specs.append(cone_spec(Part.makeHelix(3.0, 30.0, 5.0), Part.makeCircle(1.0)))
for spec in specs:
    path = spec.trajectory; L = path.length; n = 1024
    s = np.linspace(0, L, n + 1); pts = path.point(s); h = L / n
    lo = np.minimum(pts[:-1], pts[1:]) - 1e-9 * L; hi = np.maximum(pts[:-1], pts[1:]) + 1e-9 * L
    a, b = aabb_pairs(lo, hi); old = set(zip(a.tolist(), b.tolist()))
    a, b = near_pairs(0.5 * (pts[:-1] + pts[1:]), (h + 2e-9 * L) * (1 + 1e-9))
    keep = (a < b) & np.all((lo[a] <= hi[b]) & (lo[b] <= hi[a]), axis=1)
    new = set(zip(a[keep].tolist(), b[keep].tolist()))
    print(len(old), len(new), old == new)
