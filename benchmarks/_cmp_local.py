import sys, os, importlib
sys.path.insert(0, os.path.dirname(__file__))
import bench_validity as bv
import FreeCAD, numpy as np
from GenCone.objects.cone import inputs_of
from GenCone.core.cone import prepare, validate
from GenCone.occ import cone_spec
from GenCone.core.validity.rows import place_rows
from GenCone.core.validity.tolerances import TOLERANCES
import GenCone.core.validity.local as new
src = open('/tmp/sp/old_local.py').read().replace("from ..", "from GenCone.core.").replace("from .", "from GenCone.core.validity.")
old = type(sys)('old'); exec(compile(src, 'old', 'exec'), old.__dict__)
doc = FreeCAD.newDocument("P")
for name in ("vase", "duct_transition", "picture_frame", "horn", "twisted_bar"):
    spec = cone_spec(**inputs_of(importlib.import_module(name).build(doc)))
    prep = prepare(spec); tol = validate(spec)
    rows = place_rows(spec, prep, tol, TOLERANCES)
    res = []
    for mod in (old, new):
        b = mod._Boundary(rows); j = mod._joints(rows)
        ps = np.linspace(0.01, 0.99, 301); seg = np.searchsorted([a for a, _ in rows.segments][1:], ps, side='right')
        res.append(mod._judge(rows, b, j, ps, seg)["g"])
    fin = np.isfinite(res[0])
    print(name, float(np.abs(res[0][fin] - res[1][fin]).max()), bool((np.isfinite(res[1]) == fin).all()), float(res[0][fin].min()))
