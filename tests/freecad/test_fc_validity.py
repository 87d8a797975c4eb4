"""The validity check in FreeCAD (issue: validity before every recompute): the bad-input table,
each case a clear error naming the rule, the last good shape kept and FreeCAD alive; the
Checks and Findings properties; GenCone.check; the final guard; corrupted files."""

import json
import math
import os
import subprocess
import sys
import time
import zipfile

import FreeCAD
import Part
import pytest

import GenCone
from GenCone.core.errors import ValidityError
from GenCone.core.validity import surface_crossings
from GenCone.occ import brep_guard, build_shape, cone_spec, occ_guard, occ_problems
from helpers import V, XZ, circle_sketch, line_sketch, sketch
from test_fc_document import addon_home
from test_fc_errors import break_and_check


def arc_sketch(doc, radius, angle=2.0, name="Bend"):
    arc = Part.ArcOfCircle(Part.Circle(V(radius, 0, 0), V(0, 0, 1), radius), math.pi - angle / 2, math.pi + angle / 2)
    return sketch(doc, name, [arc], XZ)


@pytest.fixture
def bend(doc):
    """A circle of radius 5 along an arc of radius 30: valid."""
    cone = GenCone.make_cone(arc_sketch(doc, 30.0), circle_sketch(doc, 5.0), doc=doc)
    assert cone.Status == "OK" and cone.Findings == []
    return cone


def set_arc_radius(doc, radius):
    sk = doc.getObject("Bend")
    arc = Part.ArcOfCircle(Part.Circle(V(radius, 0, 0), V(0, 0, 1), radius), math.pi - 1.0, math.pi + 1.0)
    sk.Geometry = [arc]


# --------------------------------------------------------------------------- the bad-input table


def test_curvature_too_tight_for_the_section(bend):
    doc = bend.Document
    break_and_check(bend, lambda: set_arc_radius(doc, 4.0),
                    ["local-overlap", "reaches the centre of curvature at p=", "radius 4 mm", "reduce the profile"],
                    lambda: set_arc_radius(doc, 30.0))
    assert any(f.startswith("local-overlap") for f in bend.Findings) or bend.Findings == []


def test_findings_list_every_violation_and_stay_until_fixed(bend):
    doc = bend.Document
    set_arc_radius(doc, 4.0)
    doc.recompute()
    assert bend.Findings and all(":" in f for f in bend.Findings)
    assert bend.Findings[0].startswith("local-overlap")
    set_arc_radius(doc, 30.0)
    doc.recompute()
    assert bend.Findings == [] and bend.Status == "OK"


def test_self_intersecting_profile(bend):
    crossing = [V(0, 0.5, 0), V(0.9, 0.7, 0), V(0.6, 0.4, 0), V(0.3, 0.9, 0), V(0.2, 0.0, 0)]
    break_and_check(bend, lambda: setattr(bend, "ProfilePoints", crossing),
                    ["profile-self-intersection", "the profile crosses itself at (x="],
                    lambda: setattr(bend, "ProfilePoints", []))


def test_self_intersecting_trajectory(doc):
    """A closed polyline whose third edge crosses its first."""
    good = GenCone.make_cone(Part.makePolygon([V(0, 0, 0), V(40, 0, 0), V(40, 30, 0), V(0, 30, 0)]),
                             Part.makeCircle(2.0), doc=doc)
    base = good.Trajectory[0]

    def change():
        base.Shape = Part.makePolygon([V(0, 0, 0), V(40, 0, 0), V(40, 30, 0), V(20, -20, 0)])

    break_and_check(good, change, ["trajectory-self-intersection", "passes through itself"],
                    lambda: setattr(base, "Shape", Part.makePolygon([V(0, 0, 0), V(40, 0, 0), V(40, 30, 0)])))


def test_overlapping_distant_sections_an_s_bend_folding_onto_itself(doc):
    """A helix whose pitch (4 mm) is below the tube's diameter (6 mm): each turn runs into the
    next, far along the cone, while every bend is gentle."""
    helix = doc.addObject("Part::Helix", "Coil")
    helix.Pitch, helix.Height, helix.Radius = 12.0, 36.0, 15.0
    doc.recompute()
    cone = GenCone.make_cone(helix, Part.makeCircle(3.0), doc=doc)
    assert cone.Status == "OK"
    break_and_check(cone, lambda: setattr(helix, "Pitch", 4.0), ["overlap", "further along the cone"],
                    lambda: setattr(helix, "Pitch", 12.0))


def test_a_section_slipping_between_two_others(doc):
    """Ribbons (an open section, a shell): the last leg's ribbon passes through the first leg's,
    between its sections. The thesis' section test cannot see it; the band test does."""
    ribbon = Part.makeLine(V(0, -10, 0), V(0, 10, 0))
    legs = [V(0, 0, 0), V(40, 0, 0), V(40, 20, 5), V(20, 20, 5)]
    cone = GenCone.make_cone(Part.makePolygon(legs), ribbon, frame="UpVector", solid=False, doc=doc)
    assert cone.Status == "OK"
    base = cone.Trajectory[0]
    break_and_check(cone, lambda: setattr(base, "Shape", Part.makePolygon(legs + [V(20, -20, 5)])),
                    ["band-overlap", "slips between the sections"],
                    lambda: setattr(base, "Shape", Part.makePolygon(legs)))


def test_corner_too_sharp_for_the_section(doc):
    corner = [V(0, 0, 0), V(0, 0, 40), V(2, 0, 36.5)]
    with pytest.raises(ValidityError) as info:
        GenCone.make_cone(Part.makePolygon(corner), Part.makeCircle(5.0), doc=doc)
    assert "miter plane of the corner at s=40 mm" in str(info.value)
    assert not doc.Objects


@pytest.mark.parametrize("ratio", [0.99, 1.005])
def test_a_tube_just_inside_the_radius_of_its_bend_builds_and_one_just_beyond_is_refused(doc, ratio):
    """A circle of radius r along an arc of radius R = 30 mm over 2 rad (Frenet frame): the
    local fold is judged exactly, so r = 0.99 R (the inner wall 0.3 mm from the centre of
    curvature) builds a valid solid, OCC's full check passes and its volume is Pappus'
    pi r^2 R angle; r = 1.005 R folds through itself and is refused."""
    R, angle = 30.0, 2.0
    r = ratio * R
    if ratio > 1:
        with pytest.raises(ValidityError) as info:
            GenCone.make_cone(arc_sketch(doc, R, angle), circle_sketch(doc, r), doc=doc)
        assert [f.rule for f in info.value.findings] == ["local-overlap"]
        assert "reaches the centre of curvature" in str(info.value)
        return
    cone = GenCone.make_cone(arc_sketch(doc, R, angle), circle_sketch(doc, r), doc=doc)
    assert cone.Status == "OK" and cone.Findings == []
    shape = cone.Shape
    assert shape.isValid()
    shape.check(True)  # raises on any problem OCC's checks find, self-intersection included
    assert shape.Volume == pytest.approx(math.pi * r * r * R * angle, rel=1e-5)


def test_make_cone_raises_every_finding_and_leaves_nothing(doc):
    with pytest.raises(ValidityError) as info:
        GenCone.make_cone(Part.makeHelix(4.0, 12.0, 3.0).Edges[0], Part.makeCircle(3.5), doc=doc)
    rules = {f.rule for f in info.value.findings}
    assert "local-overlap" in rules and len(rules) >= 2
    assert str(info.value).startswith("%d problems" % len(info.value.findings))
    assert not doc.Objects


# --------------------------------------------------------------------------- API and properties


def test_check_returns_structured_findings_without_building(bend):
    doc = bend.Document
    assert GenCone.check(bend) == []
    set_arc_radius(doc, 4.0)
    doc.recompute()
    found = GenCone.check(bend)
    assert found and found[0].rule == "local-overlap" and 0 <= found[0].p <= 1 and found[0].s > 0
    assert set(found[0].as_dict()) == {"rule", "severity", "message", "p", "x", "s"}
    inputs = GenCone.check(trajectory=Part.makeLine(V(0, 0, 0), V(0, 0, 10)), section=Part.makeCircle(2.0),
                           profile=[(0, 1), (1.5, 1)])
    assert [f.rule for f in inputs] == ["input"] and "x must be within 0..1" in inputs[0].message


def test_checks_property_downgrades_a_rule_to_a_warning(doc):
    """The thesis' circumscribed-size idea would refuse a fat section hugging the outside of a
    bend; GenCone's check passes it. Here a rule is downgraded on a cone that OCC finds valid:
    the warning is recorded and the solid built."""
    cone = GenCone.make_cone(Part.makeHelix(12.0, 36.0, 15.0).Edges[0], Part.makeCircle(3.0), doc=doc,
                             warn=("band-overlap",))
    assert "band-overlap: warning" in cone.Checks and cone.Status == "OK"
    cone.Checks = [line.replace("error", "warning") for line in cone.Checks]
    doc.recompute()
    assert cone.Status == "OK"


def test_checks_property_rejects_nonsense(bend):
    break_and_check(bend, lambda: setattr(bend, "Checks", ["local-overlap: maybe"]), ["Checks line 1"],
                    lambda: setattr(bend, "Checks", ["local-overlap: error"]))
    break_and_check(bend, lambda: setattr(bend, "Checks", ["final-guard: warning"]), ["cannot be changed"],
                    lambda: setattr(bend, "Checks", []))
    break_and_check(bend, lambda: setattr(bend, "Checks", ["no-such-rule: warning"]), ["unknown rule"])


def test_a_downgraded_fold_still_meets_the_final_guard(bend):
    """Downgrading local-overlap lets the folded cone through the check, but the final guard
    (OCC's boolean check) refuses the solid: the last good shape is kept."""
    doc = bend.Document
    bend.Checks = ["local-overlap: warning", "global-overlap: warning", "band-overlap: warning"]
    break_and_check(bend, lambda: set_arc_radius(doc, 4.0), ["final-guard", "downgraded rule local-overlap warned", "cannot be downgraded"])


def test_a_downgraded_fold_is_refused_quickly(doc):
    """A fat section round three short polyline edges, every rule downgraded: OCC's boolean
    check needs minutes on this solid (measured: more than 4 minutes), the guard's grid of
    the built faces finds the fold in about a second."""
    polyline = Part.makePolygon([V(0, 0, 0), V(-1.066, 13.851, -3.316), V(-6.267, 4.657, -1.18),
                                 V(-19.53, 8.71, -6.59)])
    rules = ("local-overlap", "global-overlap", "band-overlap")
    start = time.time()
    with pytest.raises(ValidityError, match="faces run through themselves") as err:
        GenCone.make_cone(polyline, Part.makeCircle(13.676), twist=-322.7, frame="RotationMinimizing",
                          doc=doc, warn=rules)
    assert time.time() - start < 60
    assert {f.rule for f in err.value.findings} >= {"local-overlap", "global-overlap"}


def test_surface_crossings_of_built_faces():
    good = build_shape(cone_spec(trajectory=Part.makeHelix(12.0, 36.0, 15.0).Edges[0],
                                 section=Part.makeCircle(3.0)))[1]
    assert surface_crossings(good.patches + good.cap_patches) == 0
    # pitch 4 with a section of radius 3: each turn runs through the next (a spindle torus, a
    # section round a too tight arc, would only pinch at two points, which OCC's check finds)
    folded = build_shape(cone_spec(trajectory=Part.makeHelix(4.0, 12.0, 15.0).Edges[0], section=Part.makeCircle(3.0)),
                         check=False, guard=False)[1]
    assert surface_crossings(folded.patches + folded.cap_patches) > 0


def test_occ_guard_refuses_a_self_intersecting_solid():
    assert occ_problems(Part.makeBox(10, 10, 10)) == []
    assert occ_problems(Part.makeBox(10, 10, 10).fuse(Part.makeBox(10, 10, 10, V(5, 5, 5)))) == []  # a proper fuse
    overlap = Part.Compound([Part.makeBox(10, 10, 10), Part.makeBox(10, 10, 10, V(5, 5, 5))])
    assert overlap.isValid()  # BRepCheck alone does not see it: OCC's boolean check does
    assert any("boolean check fails" in p for p in occ_problems(overlap))
    with pytest.raises(ValidityError, match="final-guard: OCC's boolean check fails .* GenCone defect"):
        occ_guard(overlap)
    with pytest.raises(ValidityError, match="final-guard: .* on the joined solid"):
        occ_guard(overlap, "the joined solid")


def test_occ_guard_refuses_an_inside_out_solid():
    """BRepCheck and OCC's boolean check both accept a solid whose faces point in: the full check
    measures its volume too."""
    box = Part.makeBox(10, 10, 10)
    shell = box.Shells[0].copy()
    shell.reverse()
    inside_out = box.replaceShape([(box.Shells[0], shell)])
    assert inside_out.isValid() and inside_out.Volume < 0
    assert occ_problems(inside_out) == ["a solid is inside out (its volume is negative)"]
    brep_guard(inside_out)  # the recompute's guard is BRepCheck only: the construction orients the solid


def test_brep_guard_refuses_an_invalid_shape():
    box = Part.makeBox(10, 10, 10)
    broken = Part.Shell(box.Faces[:5])  # BRepCheck passes an open shell...
    brep_guard(broken)
    with pytest.raises(ValidityError, match="BRepCheck"):
        brep_guard(Part.Shape())  # ...but not an empty shape


def close_spring():
    """bench_validity's close spring: turns 0.29 mm apart, faces joined G1 at the helix knots."""
    return cone_spec(trajectory=Part.makeHelix(15.0, 45.0, 20.0).Edges[0], section=Part.makeCircle(7.3))


@pytest.mark.parametrize("which", ["close spring", 1032, 1661, 3576, 3664])
def test_solids_that_once_needed_repairs_pass_occs_checks_by_construction(which):
    """Cones on which OCC's boolean check once reported false problems, which the guard then
    repaired after the fact: OCC gave up on a face closing to a point (fuzz case 1032), reported
    an apex face running into itself (1661, 3576, 3664), and two faces meeting tangentially on a
    helix knot as running into each other (the close spring). Built as a recompute builds them,
    they pass BRepCheck and OCC's boolean check as they are."""
    import fuzz_cases

    spec = close_spring() if which == "close spring" else cone_spec(**fuzz_cases.case(which)[1])
    try:
        shape, _ = build_shape(spec)
    except ValidityError as err:  # refused by the check: nothing is built, nothing to repair
        assert err.findings and not any(f.rule == "final-guard" for f in err.findings)
        return
    assert occ_problems(shape) == []


def test_old_objects_gain_checks_and_findings(doc):
    cone = GenCone.make_cone(line_sketch(doc), circle_sketch(doc), doc=doc)
    cone.removeProperty("Checks")
    cone.removeProperty("Findings")
    cone.Proxy.onDocumentRestored(cone)
    assert "local-overlap: error" in cone.Checks and cone.Findings == []
    cone.touch()
    doc.recompute()
    assert cone.Status == "OK"


# --------------------------------------------------------------------------- corrupted files

CORRUPT = r"""
import json, sys
for lib in ("/usr/lib/freecad-python3/lib", "/usr/lib/freecad/lib"):
    sys.path.append(lib)
import FreeCAD
out = {}
try:
    doc = FreeCAD.openDocument(%(edited)r)
    cone = doc.getObject(%(name)r)
    out["opened_volume"] = cone.Shape.Volume
    cone.touch()
    doc.recompute()
    out["status"] = cone.Status
    out["volume_after"] = cone.Shape.Volume
    out["invalid"] = "Invalid" in cone.State
except Exception as err:
    out["edited_error"] = str(err)
try:
    FreeCAD.openDocument(%(truncated)r)
    out["truncated"] = "opened"
except Exception as err:
    out["truncated"] = "refused: %%s" %% err
print("GENCONE-JSON" + json.dumps(out))
"""


def test_a_hand_edited_or_truncated_fcstd_gives_errors_not_a_crash(doc, tmp_path):
    cone = GenCone.make_cone(line_sketch(doc), circle_sketch(doc), profile=[(0, 1), (1, 0.5)], doc=doc)
    volume = cone.Shape.Volume
    path = str(tmp_path / "good.FCStd")
    doc.saveAs(path)
    edited = str(tmp_path / "edited.FCStd")
    with zipfile.ZipFile(path) as src, zipfile.ZipFile(edited, "w") as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            if item.filename == "Document.xml":
                text = data.decode("utf-8")
                start = text.index('<Property name="Tolerance"')
                stop = text.index("</Property>", start)
                text = text[:start] + text[start:stop].replace('value="0.001', 'value="-7') + text[stop:]
                data = text.encode("utf-8")
            dst.writestr(item, data)
    truncated = str(tmp_path / "truncated.FCStd")
    with open(path, "rb") as f:
        blob = f.read()
    with open(truncated, "wb") as f:
        f.write(blob[: len(blob) // 3])
    code = CORRUPT % dict(edited=edited, truncated=truncated, name=cone.Name)
    env = dict(os.environ, HOME=addon_home(tmp_path))
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, env=env)
    assert run.returncode == 0, run.stderr[-2000:]
    line = [x for x in run.stdout.splitlines() if x.startswith("GENCONE-JSON")]
    assert line, run.stdout + run.stderr
    out = json.loads(line[-1][len("GENCONE-JSON"):])
    assert "edited_error" not in out, out
    assert "Tolerance must be a positive length" in out["status"]
    assert out["invalid"] and out["volume_after"] == pytest.approx(volume, rel=1e-12)
    assert out["truncated"]  # opened what it could or refused; either way the process went on


def test_check_with_occ_on_demand(bend):
    """GenCone.check(obj, occ=True) adds what OCC's own checks find on the object's shape (a
    recompute does not pay for OCC's boolean check); keyword inputs are built to be checked."""
    assert GenCone.check(bend, occ=True) == []
    assert GenCone.check(trajectory=Part.makeLine(V(0, 0, 0), V(0, 0, 40)), section=Part.makeCircle(4.0), occ=True) == []
    bend.Shape = Part.Compound([Part.makeBox(10, 10, 10), Part.makeBox(10, 10, 10, V(5, 5, 5))])  # as if it were built so
    findings = GenCone.check(bend, occ=True)
    assert [f.rule for f in findings] == ["occ-check"] and "boolean check fails" in findings[0].message
    assert GenCone.check(bend) == []  # without occ: the validity check alone, which passes
