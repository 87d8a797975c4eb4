"""A file saved under FreeCAD 0.20 reopens and recomputes under FreeCAD 1.0 with the same shape.

This is the direction users take when they upgrade. The test saves with the FreeCAD it runs in
(0.20 on the host) and reopens with FreeCAD 1.0 in the Debian 13 chroot of scripts/freecad1.sh.
Inside that chroot (the CI's second pass) it cannot start a chroot of its own, so it is skipped
there; the README says so.
"""

import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
for lib in ("/usr/lib/freecad-python3/lib", "/usr/lib/freecad/lib"):
    if os.path.isdir(lib) and lib not in sys.path:
        sys.path.append(lib)

import FreeCAD  # noqa: E402

if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

import GenCone  # noqa: E402
import Part  # noqa: E402

IN_CHROOT = os.path.realpath(ROOT) == "/src"
pytestmark = pytest.mark.skipif(
    FreeCAD.Version()[0] != "0" or IN_CHROOT,
    reason="saves under FreeCAD 0.20 and reopens under 1.0: runs on the 0.20 host only",
)

REOPEN = r"""
set -e
export HOME=/tmp/gencone-compat-home
mkdir -p $HOME/.local/share/FreeCAD/Mod
ln -sfn /src $HOME/.local/share/FreeCAD/Mod/GenCone
/usr/bin/python3 - <<'PY'
import json, sys
sys.path.append("/usr/lib/freecad-python3/lib")
import FreeCAD
doc = FreeCAD.openDocument("/src/%(rel)s")
out = {"version": FreeCAD.Version()[:3]}
for name in %(names)r:
    o = doc.getObject(name)
    opened = dict(volume=o.Shape.Volume, area=o.Shape.Area, valid=o.Shape.isValid(), proxy=o.Proxy.Type)
    o.touch()
    doc.recompute()
    out[name] = dict(opened=opened, rebuilt=dict(volume=o.Shape.Volume, valid=o.Shape.isValid(), status=o.Status))
print("GENCONE-JSON" + json.dumps(out))
PY
"""


def test_file_saved_under_020_reopens_and_recomputes_under_10():
    V = FreeCAD.Vector
    folder = os.path.join(ROOT, "build", "compat")
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, "saved_with_%s.FCStd" % ".".join(FreeCAD.Version()[:2]))
    doc = FreeCAD.newDocument("Compat")
    try:
        cones = [
            GenCone.make_cone(Part.makeLine(V(0, 0, 0), V(0, 0, 100)), Part.makeCircle(10.0),
                              profile=[(0, 1), (0.5, 0.6), (1, 0.9)], twist=30, doc=doc, name="Profiled"),
            GenCone.make_cone(Part.makeCircle(40.0), Part.makeCircle(6.0), doc=doc, name="Ring"),
            GenCone.make_branched_cone([Part.makeLine(V(-40, 0, 0), V(0, 0, 0)), Part.makeLine(V(0, 0, 0), V(20, 34, 0)),
                                        Part.makeLine(V(0, 0, 0), V(20, -34, 0))], Part.makeCircle(3.0), doc=doc,
                                       name="Branched"),
            # the general junction, a section, a profile and a twist per branch
            GenCone.make_branched_cone([Part.makeLine(V(-40, 0, 0), V(0, 0, 0)), Part.makeLine(V(0, 0, 0), V(25, 20, 10)),
                                        Part.makeLine(V(0, 0, 0), V(20, -25, -12))],
                                       [Part.makeCircle(3.0), Part.makeCircle(2.5), Part.Ellipse(V(0, 0, 0), 2.0, 1.5).toShape()],
                                       profiles=[[(0, 1.2), (1, 1.0)], 1.0, 0.9], twists=[0, 0, 30], doc=doc,
                                       name="Branched3D"),
        ]
        doc.saveAs(path)
        here = {c.Name: (c.Shape.Volume, c.Shape.Area, c.Tolerance.Value) for c in cones}
        kinds = {c.Name: c.Proxy.Type for c in cones}
    finally:
        FreeCAD.closeDocument(doc.Name)
    script = REOPEN % dict(rel=os.path.relpath(path, ROOT), names=sorted(here))
    proc = subprocess.run(["bash", os.path.join(ROOT, "scripts", "freecad1.sh"), "--", "bash", "-c", script],
                          cwd=ROOT, capture_output=True, text=True, timeout=1800)
    line = [x for x in proc.stdout.splitlines() if x.startswith("GENCONE-JSON")]
    assert line, proc.stdout[-3000:] + proc.stderr[-3000:]
    there = json.loads(line[-1][len("GENCONE-JSON"):])
    assert there["version"][:2] == ["1", "0"]
    for name, (volume, area, tol) in here.items():
        got = there[name]
        assert got["opened"]["proxy"] == kinds[name] and got["opened"]["valid"]
        assert got["opened"]["volume"] == pytest.approx(volume, rel=1e-9)
        assert got["rebuilt"]["status"] == "OK" and got["rebuilt"]["valid"]
        assert abs(got["rebuilt"]["volume"] - volume) <= 2 * tol * area
