import sys, os, importlib, time
sys.path.insert(0, os.path.dirname(__file__))
import bench_validity as bv
import FreeCAD
from GenCone.core.validity.check import check_spec
from GenCone.objects.cone import inputs_of
from GenCone.core.cone import prepare
from GenCone.occ import cone_spec
doc = FreeCAD.newDocument("P")
name = sys.argv[1]
spec = cone_spec(**inputs_of(importlib.import_module(name).build(doc)))
prep = prepare(spec); check_spec(spec, (), prep)
for _ in range(8):
    t = time.perf_counter(); check_spec(spec, (), prep); print("%.1f" % (1e3*(time.perf_counter()-t)), end=" ")
print()
