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
from GenCone.occ import build_shape, cone_spec, final_guard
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


def test_final_guard_refuses_a_self_intersecting_solid():
    final_guard(Part.makeBox(10, 10, 10))
    final_guard(Part.makeBox(10, 10, 10).fuse(Part.makeBox(10, 10, 10, V(5, 5, 5))))  # a proper fuse is valid
    overlap = Part.Compound([Part.makeBox(10, 10, 10), Part.makeBox(10, 10, 10, V(5, 5, 5))])
    with pytest.raises(ValidityError, match="final-guard"):
        final_guard(overlap)


def test_final_guard_refuses_an_inside_out_solid():
    """BRepCheck and OCC's boolean check both accept a solid whose faces point in: the guard
    measures its volume too."""
    box = Part.makeBox(10, 10, 10)
    shell = box.Shells[0].copy()
    shell.reverse()
    inside_out = box.replaceShape([(box.Shells[0], shell)])
    assert inside_out.isValid() and inside_out.Volume < 0
    with pytest.raises(ValidityError, match="inside out"):
        final_guard(inside_out)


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


def occ_complaint(name, words):
    """A stored solid of tests/freecad/data, and whether OCC's boolean check complains about it
    (with ``words`` in its message; a later OCC may not complain at all)."""
    shape = Part.read(os.path.join(os.path.dirname(__file__), "data", name))
    try:
        shape.check(True)
    except Exception as err:  # noqa: BLE001 - Part raises ValueError/RuntimeError
        assert words in str(err)
        return shape, True
    return shape, False


def test_final_guard_lets_the_grid_decide_when_occ_gives_up():
    """OCC's boolean check gives up ("BOPAlgo OperationAborted") on some faces closing to a
    point, decided by the 16th digit of a pole: this solid (fuzz case 1032, built before the
    end-condition solver changed) is one. That is no finding: the guard lets GenCone's grid of
    the built faces decide and records a warning; were the faces crossing, it would refuse."""
    import fuzz_cases

    shape, aborted = occ_complaint("occ_check_aborts.brep", "OperationAborted")
    geometry = build_shape(cone_spec(**fuzz_cases.case(1032)[1]), check=False, guard=False)[1]
    patches = geometry.patches + geometry.cap_patches
    if not aborted:  # a later OCC may finish on it: then the guard simply passes
        assert final_guard(shape, patches=patches) is None
        return
    with pytest.raises(ValidityError, match="GenCone defect"):
        final_guard(shape)  # without the faces' patches nothing can decide: refused
    assert "gave up" in final_guard(shape, patches=patches)
    folded = build_shape(cone_spec(trajectory=Part.makeHelix(4.0, 12.0, 15.0).Edges[0], section=Part.makeCircle(3.0)),
                         check=False, guard=False)[1]
    with pytest.raises(ValidityError, match="gave up .* crossing facets"):
        final_guard(shape, patches=folded.patches)


def test_falsely_self_intersecting_face_is_handed_out_in_halves():
    """The solid of fuzz case 1661, whose face OCC's boolean check takes for running into itself:
    halved_faces cuts that face in its two halves along u and sews again, and the result passes
    OCC's checks with the same volume (the same surfaces), so FreeCAD's Check geometry is clean
    too. A solid whose faces all pass alone is left alone (None), and so is one with a real
    crossing between two faces."""
    from GenCone.occ.build import _check_ok, halved_faces

    shape, flagged = occ_complaint("occ_false_self_intersection.brep", "Error in Face: BOPAlgo SelfIntersect")
    failing = [f for f in shape.Faces if not _check_ok(f)]
    result = halved_faces(shape)
    if not failing:  # this OCC finds nothing wrong with any face: nothing to cut
        assert result is None
    else:
        assert flagged and result is not None
        assert result.ShapeType == shape.ShapeType and result.isValid() and _check_ok(result)
        assert len(result.Faces) > len(shape.Faces)
        assert result.Volume == pytest.approx(shape.Volume, rel=1e-4)
        assert result.Area == pytest.approx(shape.Area, rel=1e-6)
    assert halved_faces(Part.makeCylinder(2.0, 10.0)) is None
    crossing = Part.Compound([Part.makeBox(10, 10, 10).Faces[0], Part.makeBox(10, 10, 10, V(-5, 5, -5)).Faces[0]])
    assert halved_faces(crossing) is None  # each face passes alone: nothing of this kind to cut


def close_spring():
    """bench_validity's close spring: turns 0.29 mm apart, faces joined G1 at the helix knots."""
    return cone_spec(trajectory=Part.makeHelix(15.0, 45.0, 20.0).Edges[0], section=Part.makeCircle(7.3))


def test_faces_meeting_tangentially_are_handed_out_with_a_relaxed_tolerance():
    """The close spring as built once (stored): OCC's boolean check reports two faces running
    into each other where they only meet tangentially, on their common edge at a helix knot
    (their section is that edge), though each face passes alone. relaxed_tolerance gives it
    1e-5 mm edges, which OCC accepts, and only when GenCone's grid finds no crossing; a
    recompute hands that solid out, so it passes Check geometry as it is."""
    from GenCone.occ.build import RELAXED_TOLERANCE, _check_ok, relaxed_tolerance

    shape, flagged = occ_complaint("occ_false_tangent_join.brep", "Error in Face: BOPAlgo SelfIntersect")
    geometry = build_shape(close_spring(), check=False, guard=False)[1]
    patches = geometry.patches + geometry.cap_patches
    if flagged:
        with pytest.raises(ValidityError, match="final-guard"):
            final_guard(shape, patches=patches)  # the guard alone refuses it
    result = relaxed_tolerance(shape, patches)
    assert result is not None and result.isValid() and _check_ok(result)
    assert max(e.Tolerance for e in result.Edges) <= RELAXED_TOLERANCE * (1 + 1e-9)
    assert result.Volume == pytest.approx(shape.Volume, rel=1e-12)
    folded = build_shape(cone_spec(trajectory=Part.makeHelix(4.0, 12.0, 15.0).Edges[0], section=Part.makeCircle(3.0)),
                         check=False, guard=False)[1]
    assert relaxed_tolerance(shape, folded.patches) is None  # a grid that finds crossings: no
    assert relaxed_tolerance(shape, None) is None  # nothing to decide with
    false_face, face_flagged = occ_complaint("occ_false_self_intersection.brep", "SelfIntersect")
    if face_flagged:  # a face failing alone is the halves' case, not this one
        assert relaxed_tolerance(false_face, patches) is None
    built, geometry = build_shape(close_spring())
    assert built.isValid() and _check_ok(built)
    assert not [f for f in geometry.findings if f.rule == "final-guard"]


def test_final_guard_second_look_at_a_false_face_self_intersection():
    """OCC's boolean check reports a face running into itself on this solid (fuzz case 1661: a
    rectangle along a helix, closing to a point), but the face cut in halves passes, the halves
    meet only on their common line (their intersection is 1.92 mm long, the scaled section's
    side) and the parts away from the cut are 4.8 mm apart: the guard keeps it, with a note.
    Faces that do cross are still refused."""
    from GenCone.occ.build import _faces_meet_only_at_their_edges, _meets_only_on

    shape, flagged = occ_complaint("occ_false_self_intersection.brep", "Error in Face: BOPAlgo SelfIntersect")
    note = final_guard(shape)
    assert (note is not None) == flagged and (not flagged or "meets the others only on its edges" in note)
    if flagged:  # with the faces' patches, GenCone's grid stands for OCC's face-by-face sections
        import fuzz_cases

        geometry = build_shape(cone_spec(**fuzz_cases.case(1661)[1]), check=False, guard=False)[1]
        assert "grid of the built faces finds no crossing" in final_guard(shape, patches=geometry.patches)
        folded = build_shape(cone_spec(trajectory=Part.makeHelix(4.0, 12.0, 15.0).Edges[0],
                                       section=Part.makeCircle(3.0)), check=False, guard=False)[1]
        with pytest.raises(ValidityError, match="final-guard"):
            final_guard(shape, patches=folded.patches)
    def square(*corners):
        return Part.Face(Part.makePolygon([V(*c) for c in corners + corners[:1]]))

    a = square((0, 0, 0), (10, 0, 0), (10, 10, 0), (0, 10, 0))
    b = square((5, 2, -5), (5, 8, -5), (5, 8, 5), (5, 2, 5))  # crosses a along a 6 mm line
    assert a.section(b).Length == pytest.approx(6.0)
    assert not _meets_only_on(a, b, [])
    assert not _meets_only_on(a, b, a.Edges)  # the crossing is not on a's sides
    assert _meets_only_on(a, square((0, 0, 1), (10, 0, 1), (10, 10, 1), (0, 10, 1)), [])  # parallel, apart
    hinge = square((0, 0, 0), (0, 0, 5), (0, 10, 5), (0, 10, 0))  # meets a along its side x = 0
    shared = [e for e in a.Edges if abs(e.BoundBox.XMax) < 1e-9 and abs(e.BoundBox.XMin) < 1e-9]
    assert _meets_only_on(a, hinge, shared)
    assert not _meets_only_on(a, hinge, [e for e in a.Edges if not any(e.isSame(x) for x in shared)])
    crossing = Part.Compound([a, b])
    assert not _faces_meet_only_at_their_edges(crossing)  # each face is fine alone: refused
    with pytest.raises(ValidityError, match="final-guard"):
        final_guard(crossing)
