import sys, os, importlib, time, importlib.util
sys.path.insert(0, os.path.dirname(__file__))
import bench_validity as bv
import FreeCAD, numpy as np
from GenCone.objects.cone import inputs_of
from GenCone.core.cone import prepare
from GenCone.occ import cone_spec
import GenCone.core.validity.overlap as new
src = open('/tmp/sp/old_overlap.py').read().replace("from ..", "from GenCone.core.").replace("from .", "from GenCone.core.validity.")
old = type(sys)('old'); exec(compile(src, 'old', 'exec'), old.__dict__)
doc = FreeCAD.newDocument("P")
for name in ("vase", "oval_vase"):
    spec = cone_spec(**inputs_of(importlib.import_module(name).build(doc)))
    prep = prepare(spec)
    turns = prep.profile_turns
    cuts = np.array([0.0] + turns + [1.0])
    xs = np.linspace(0.2, 0.5, 50)
    wanted = [(cuts[i], cuts[i+1], xs) for i in range(len(cuts)-1)]
    a = new._invert_pieces(spec.profile, wanted)
    b = [old._invert_piece(spec.profile, p0, p1, x) for p0, p1, x in wanted]
    print(name, turns, max(float(np.abs(x - y).max()) for x, y in zip(a, b)))
    from GenCone.core.validity.check import check_spec
    t = time.perf_counter(); f = check_spec(spec, (), prep); print(" check", f, "%.1f ms" % (1e3*(time.perf_counter()-t)))
