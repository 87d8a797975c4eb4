"""The cone as a FreeCAD feature: recompute on input change, save/reopen, STEP, properties."""

import json
import math
import os
import subprocess
import sys

import FreeCAD
import Import
import Part
import pytest

import GenCone
from GenCone.objects.cone import GeneralizedCone
from helpers import V, circle_sketch, frustum_volume, line_sketch

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

REOPEN = r"""
import json, sys
for lib in ("/usr/lib/freecad-python3/lib", "/usr/lib/freecad/lib"):
    sys.path.append(lib)
import FreeCAD
doc = FreeCAD.openDocument(%(path)r)
cone = doc.getObject(%(name)r)
def describe(o):
    s = o.Shape
    b = s.BoundBox
    return dict(volume=s.Volume, area=s.Area, box=[b.XMin, b.YMin, b.ZMin, b.XMax, b.YMax, b.ZMax],
                valid=s.isValid(), faces=len(s.Faces), status=o.Status, type=o.Proxy.Type, samples=o.Samples,
                props=sorted(o.PropertiesList))
opened = describe(cone)
cone.touch()
doc.recompute()
rebuilt = describe(cone)
print("GENCONE-JSON" + json.dumps(dict(opened=opened, rebuilt=rebuilt, version=FreeCAD.Version()[:2])))
"""


def addon_home(tmp_path):
    """A HOME where GenCone is installed as users install it: a link in FreeCAD's Mod folder.

    FreeCAD only imports a file's proxy modules from FreeCAD itself or installed addons, so a
    fresh process reopens GenCone objects only with the addon installed.
    """
    home = tmp_path / "home"
    mod = home / ".local" / "share" / "FreeCAD" / "Mod"
    mod.mkdir(parents=True)
    (mod / "GenCone").symlink_to(ROOT)
    return str(home)


def reopen_in_new_process(path, name, home):
    code = REOPEN % dict(path=path, name=name)
    env = dict(os.environ, HOME=home)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, env=env)
    line = [x for x in out.stdout.splitlines() if x.startswith("GENCONE-JSON")]
    assert line, out.stdout + out.stderr
    return json.loads(line[-1][len("GENCONE-JSON"):])


def describe(obj):
    b = obj.Shape.BoundBox
    return dict(volume=obj.Shape.Volume, area=obj.Shape.Area, box=[b.XMin, b.YMin, b.ZMin, b.XMax, b.YMax, b.ZMax])


def test_recomputes_when_a_sketch_changes(doc):
    axis, section = line_sketch(doc, 100.0), circle_sketch(doc, 10.0)
    cone = GenCone.make_cone(axis, section, profile=[(0, 1), (1, 0.5)], tolerance=1e-6, doc=doc)
    circle = section.Geometry[0]
    circle.Radius = 4.0
    section.Geometry = [circle]
    doc.recompute()
    assert cone.Status == "OK"
    assert abs(cone.Shape.Volume / frustum_volume(100.0, 4.0, 2.0) - 1) < 1e-6
    line = axis.Geometry[0]
    line.EndPoint = V(0, 50, 0)
    axis.Geometry = [line]
    doc.recompute()
    assert abs(cone.Shape.Volume / frustum_volume(50.0, 4.0, 2.0) - 1) < 1e-6


def test_fcstd_round_trip_in_a_new_process(doc, tmp_path):
    cone = GenCone.make_cone(line_sketch(doc), circle_sketch(doc), profile=[(0, 0.5), (0.5, 1), (1, 0.7)],
                             twist=45, doc=doc)
    path = str(tmp_path / "cone.FCStd")
    doc.saveAs(path)
    here = describe(cone)
    there = reopen_in_new_process(path, cone.Name, addon_home(tmp_path))
    opened, rebuilt = there["opened"], there["rebuilt"]
    for got in (opened, rebuilt):
        assert got["valid"] and got["status"] == "OK" and got["type"] == "GeneralizedCone"
    # the stored shape comes back exactly
    assert opened["volume"] == pytest.approx(here["volume"], rel=1e-12)
    assert opened["area"] == pytest.approx(here["area"], rel=1e-12)
    assert opened["box"] == pytest.approx(here["box"], abs=1e-12)
    # a recompute in the new process rebuilds the same cone; sampling is adaptive, so the
    # B-spline may differ within Tolerance (a sketch restored to the last bit can move a check
    # point across the threshold), never more
    tol = cone.Tolerance.Value
    assert abs(rebuilt["volume"] - here["volume"]) <= 2 * tol * here["area"]
    assert rebuilt["faces"] == opened["faces"]


def test_step_export_and_reimport_keep_the_volume(doc, tmp_path):
    cone = GenCone.make_cone(line_sketch(doc), circle_sketch(doc), profile=[(0, 1), (0.6, 0.8), (1, 0.3)],
                             twist=30, doc=doc)
    path = str(tmp_path / "cone.step")
    Import.export([cone], path)
    imported = Part.read(path)
    solids = imported.Solids
    assert len(solids) == 1 and solids[0].isValid()
    assert solids[0].Volume == pytest.approx(cone.Shape.Volume, rel=1e-7)
    assert len(solids[0].Faces) == len(cone.Shape.Faces)


def test_properties_have_groups_and_tooltips(doc):
    cone = GenCone.make_cone(line_sketch(doc), circle_sketch(doc), doc=doc)
    expected = {
        "Trajectory": "Cone", "Section": "Cone", "Profile": "Sweep rules", "ProfilePoints": "Sweep rules",
        "ProfileScale": "Sweep rules", "Twist": "Sweep rules", "TwistPoints": "Sweep rules",
        "TwistAlong": "Sweep rules", "FrameMode": "Construction", "Solid": "Construction",
        "Tolerance": "Construction", "Status": "Result", "Samples": "Result", "ErrorBound": "Result",
    }
    for name, group in expected.items():
        assert cone.getGroupOfProperty(name) == group
        assert len(cone.getDocumentationOfProperty(name)) > 20
    for name in ("Status", "Samples", "ErrorBound"):
        assert cone.getEditorMode(name) == ["ReadOnly"]
    assert cone.Tolerance.Value == pytest.approx(0.001) and cone.FrameMode == "Frenet" and cone.Solid
    assert cone.Proxy.Type == "GeneralizedCone"
    assert cone.Proxy.dumps() is None


def test_restore_adds_missing_properties(doc):
    """onDocumentRestored re-runs property creation: an object saved before a property existed gains it."""
    cone = GenCone.make_cone(line_sketch(doc), circle_sketch(doc), doc=doc)
    cone.removeProperty("ErrorBound")
    cone.Schema = 0
    cone.Proxy.onDocumentRestored(cone)
    assert "ErrorBound" in cone.PropertiesList and cone.Schema >= 1


def test_part_shapes_become_document_features(doc):
    cone = GenCone.make_cone(Part.makeLine(V(0, 0, 0), V(0, 0, 30)), Part.makeCircle(3.0), doc=doc)
    assert cone.Trajectory[0].TypeId == "Part::Feature" and cone.Section.TypeId == "Part::Feature"
    assert cone.Shape.Volume == pytest.approx(math.pi * 9 * 30, rel=1e-5)


def test_trajectory_sub_edges(doc):
    """A link to some edges of an object: only those edges are the trajectory."""
    box = doc.addObject("Part::Box", "Box")
    box.Length, box.Width, box.Height = 40, 30, 20
    doc.recompute()
    edge = next(n for n, e in ((f"Edge{i + 1}", e) for i, e in enumerate(box.Shape.Edges)) if abs(e.Length - 20) < 1e-9)
    cone = GenCone.make_cone((box, [edge]), Part.makeCircle(2.0), doc=doc)
    assert list(cone.Trajectory[1]) == [edge]
    assert cone.Shape.Volume == pytest.approx(math.pi * 4 * 20, rel=1e-5)


def test_proxy_class_and_module_path_are_frozen():
    assert GeneralizedCone.__module__ == "GenCone.objects.cone"
    assert GeneralizedCone.__name__ == "GeneralizedCone"


def test_gencone_is_imported_from_this_checkout():
    """FreeCAD's start-up puts the user's Mod folders first on sys.path; the tests must still
    run the checkout's GenCone, not one installed there (conftest puts the checkout first)."""
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    assert os.path.realpath(GenCone.__file__).startswith(os.path.realpath(root) + os.sep)
