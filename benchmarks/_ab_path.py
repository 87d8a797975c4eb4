import sys, os, time
sys.path.insert(0, os.path.dirname(__file__))
import _paths
import bench_tube as bt
from GenCone.occ.convert import trajectory_curves
from GenCone.core.path import Path, ArcLength
import GenCone.core.path as P
import numpy as np
for name, spine in (("helix", bt.helix_spine()), ("bspline", bt.bspline_spine())):
    curves = trajectory_curves(spine) if True else None
    curves = curves[0] if isinstance(curves, tuple) else curves
    T = {}
    for rep in range(5):
        for acc in (1e-11, 1e-9, 1e-7):
            t = time.perf_counter(); p = Path(curves, accuracy=acc); T.setdefault(acc, []).append(time.perf_counter() - t)
    print(name, {k: "%.2f ms" % (1e3*min(v)) for k, v in T.items()}, [len(tb.a) if hasattr(tb, 'a') else None for tb in p.tables][:3])
