import sys, os, importlib, time
sys.path.insert(0, os.path.dirname(__file__))
import bench_validity as bv
import FreeCAD, numpy as np
from GenCone.objects.cone import inputs_of
from GenCone.core.cone import prepare, validate
from GenCone.occ import cone_spec
from GenCone.core.validity.rows import place_rows
from GenCone.core.validity.tolerances import TOLERANCES
import GenCone.core.validity.bands as new
src = open('/tmp/sp/old_bands.py').read().replace("from ..", "from GenCone.core.").replace("from .", "from GenCone.core.validity.")
old = type(sys)('old'); exec(compile(src, 'old', 'exec'), old.__dict__)
doc = FreeCAD.newDocument("P")
for name in sys.argv[1:]:
    inputs = inputs_of(importlib.import_module(name).build(doc)) if name in bv.EXAMPLES else bv.tube_cases()[name]
    spec = cone_spec(**inputs); prep = prepare(spec); tol = validate(spec)
    rows = place_rows(spec, prep, tol, TOLERANCES)
    folds = np.zeros((0, 2))
    T = {"old": [], "new": []}; R = {}
    for _ in range(5):
        for k, mod in (("old", old), ("new", new)):
            t = time.perf_counter(); R[k] = mod.band_overlaps(rows, folds, TOLERANCES); T[k].append(time.perf_counter() - t)
    print(name, "old %.1f new %.1f" % (1e3*min(T["old"]), 1e3*min(T["new"])), R["old"] == R["new"], len(R["new"]))
