import sys, os, importlib, time
sys.path.insert(0, os.path.dirname(__file__))
import bench_validity as bv
import FreeCAD
import GenCone.core.validity.bands as B
from GenCone.core.validity.check import check_spec
from GenCone.objects.cone import inputs_of
from GenCone.core.cone import prepare
from GenCone.occ import cone_spec
doc = FreeCAD.newDocument("P")
for name in ("vase", "oval_vase", "picture_frame", "close spring", "duct_transition"):
    inputs = inputs_of(importlib.import_module(name).build(doc)) if name in bv.EXAMPLES else bv.tube_cases()[name]
    spec = cone_spec(**inputs); prep = prepare(spec); check_spec(spec, (), prep)
    out = []
    for rep in range(2):
        for w in (2, 3, 4, 6):
            B._CHUNK_QUADS = w
            b = 1e9
            for _ in range(3):
                t = time.perf_counter(); f = check_spec(spec, (), prep); b = min(b, time.perf_counter() - t)
            out.append("w%d %.1f" % (w, 1e3*b))
    print(name, " ".join(out), len(f))
