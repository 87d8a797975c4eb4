"""ProfileUnits: a profile sketched at the part's own size (x in mm along the trajectory) and
the report of a refused recompute (one line, no traceback). Closed forms: frustum volumes."""

import math
import os
import subprocess
import sys

import FreeCAD
import Part
import pytest

import GenCone
from GenCone.core.errors import ProfileError
from helpers import circle_sketch, line_sketch, sketch

V = FreeCAD.Vector


def frustum(r0, r1, h):
    return math.pi * h * (r0 * r0 + r0 * r1 + r1 * r1) / 3.0


def profile_sketch(doc, x0, y0, x1, y1, name="Profile"):
    return sketch(doc, name, [Part.LineSegment(V(x0, y0, 0), V(x1, y1, 0))])


def test_a_profile_sketched_at_the_parts_size_gets_length_units_and_the_exact_frustum(doc):
    """A 60 mm axis, a circle of radius 2, a profile line from (0, 1) to (60, 2) mm: the
    frustum of radii 2 and 4 (scales 1 and 2)."""
    axis = line_sketch(doc, 60.0)
    cone = GenCone.make_cone(axis, circle_sketch(doc, 2.0), profile=profile_sketch(doc, 0, 1, 60, 2), doc=doc)
    assert cone.ProfileUnits == "Length"
    assert cone.Shape.Volume == pytest.approx(frustum(2.0, 4.0, 60.0), rel=1e-6)


def test_length_units_put_the_section_where_the_mm_say():
    """Half the profile in mm: points (0, 1), (30, 1), (60, 2) with a cubic through them is not a
    frustum, but the profile (0, 1) -> (30, 1) on a 60 mm axis in Length units is the Fraction
    profile (0, 1) -> (0.5, 1) exactly, so both cones are the same solid."""
    doc = FreeCAD.newDocument("Units")
    try:
        axis = line_sketch(doc, 60.0)
        circle = circle_sketch(doc, 2.0)
        mm = GenCone.make_cone(axis, circle, profile=[(0, 1), (20, 1.5), (60, 2)], doc=doc, profile_units="Length")
        assert mm.ProfileUnits == "Length"
        frac = GenCone.make_cone(axis, circle, profile=[(0, 1), (1.0 / 3.0, 1.5), (1, 2)], doc=doc)
        assert frac.ProfileUnits == "Fraction"
        assert mm.Shape.Volume == pytest.approx(frac.Shape.Volume, rel=1e-7)
        assert mm.Shape.Volume != pytest.approx(frustum(2.0, 4.0, 60.0), rel=1e-3)
    finally:
        FreeCAD.closeDocument(doc.Name)


def test_switching_units_recomputes_and_a_wrong_choice_says_which_to_pick(doc):
    axis = line_sketch(doc, 60.0)
    cone = GenCone.make_cone(axis, circle_sketch(doc, 2.0), profile=profile_sketch(doc, 0, 1, 60, 2), doc=doc)
    good = cone.Shape.Volume
    cone.ProfileUnits = "Fraction"
    doc.recompute()
    assert "set ProfileUnits to Length" in cone.Status and "x=60" in cone.Status
    assert cone.Shape.Volume == pytest.approx(good)  # the last good shape is kept
    cone.ProfileUnits = "Length"
    doc.recompute()
    assert cone.Status == "OK" and cone.Shape.Volume == pytest.approx(good)


def test_a_length_profile_beyond_the_trajectory_names_the_length(doc):
    axis = line_sketch(doc, 60.0)
    with pytest.raises(ProfileError, match=r"x=70 mm: x must be within 0..60 mm"):
        GenCone.make_cone(axis, circle_sketch(doc, 2.0), profile=[(0, 1), (30, 1.5), (70, 2)], doc=doc,
                          profile_units="Length")
    with pytest.raises(ProfileError, match=r"0 <= x <= 60 mm .*x=75 mm"):
        GenCone.make_cone(axis, circle_sketch(doc, 2.0), profile=profile_sketch(doc, 0, 1, 75, 2, "Long"), doc=doc,
                          profile_units="Length")
    with pytest.raises(GenCone.InputError, match="ProfileUnits must be one of Fraction, Length"):
        GenCone.make_cone(axis, circle_sketch(doc, 2.0, "C2"), profile=2.0, doc=doc, profile_units="Inches")


def test_point_lists_keep_fractions_unless_told_and_a_curve_past_the_trajectory_too(doc):
    """Points are a script's numbers: x = 1.2 is a mistake to report, not millimetres; a curve
    reaching beyond the trajectory's length fits neither, so it stays Fraction and the message
    points at Length."""
    axis = line_sketch(doc, 60.0)
    with pytest.raises(ProfileError, match=r"x=1.2: x must be within 0..1"):
        GenCone.make_cone(axis, circle_sketch(doc, 2.0), profile=[(0, 1), (1.2, 1)], doc=doc)
    with pytest.raises(ProfileError, match=r"x=80 at p=1.*set ProfileUnits to Length"):
        GenCone.make_cone(axis, circle_sketch(doc, 2.0, "C3"), profile=profile_sketch(doc, 0, 1, 80, 2, "Long"), doc=doc)


def test_second_profile_follows_the_units(doc):
    """Profile 2 in mm too: y scaled from 1 to 3 along a 60 mm axis, x kept 1: an elliptic
    frustum, volume pi r^2 h (1 * mean of y2) with y2 linear: pi 4 60 2."""
    axis = line_sketch(doc, 60.0)
    cone = GenCone.make_cone(axis, circle_sketch(doc, 2.0), profile=[(0, 1), (60, 1)],
                             profile2=[(0, 1), (60, 3)], doc=doc, profile_units="Length")
    assert cone.ProfileUnits == "Length"
    assert cone.Shape.Volume == pytest.approx(math.pi * 4 * 60 * 2, rel=1e-6)


SCRIPT = r"""
import sys
sys.path.insert(0, %(root)r)
import FreeCAD, Part
import GenCone
doc = FreeCAD.newDocument()
axis = doc.addObject("Part::Feature", "Axis"); axis.Shape = Part.makeLine(FreeCAD.Vector(), FreeCAD.Vector(0, 0, 60))
circle = doc.addObject("Part::Feature", "Circle"); circle.Shape = Part.Wire(Part.makeCircle(2.0))
cone = GenCone.make_cone(axis, circle, profile=[(0, 1), (0.5, 1.5), (1, 2)], doc=doc)
cone.ProfilePoints = [FreeCAD.Vector(0, 1, 0), FreeCAD.Vector(0.5, -1, 0), FreeCAD.Vector(1, 2, 0)]
doc.recompute()
FreeCAD.Console.PrintError("LIMIT " + str(sys.__dict__.get("tracebacklimit", "unset")) + "\n")
def boom(*a):
    raise RuntimeError("a defect")
import GenCone.occ
original = GenCone.occ.build_shape
GenCone.occ.build_shape = boom
cone.ProfilePoints = [FreeCAD.Vector(0, 1, 0), FreeCAD.Vector(0.5, 1, 0), FreeCAD.Vector(1, 2, 0)]
doc.recompute()
FreeCAD.Console.PrintError("STATUS " + cone.Status + "\n")
# a recompute of the object alone (no document recompute to end): the next GenCone recompute
# puts the report back, and errors show again
import GenCone.objects.properties as props
GenCone.occ.build_shape = original
cone.ProfilePoints = [FreeCAD.Vector(0, 1, 0), FreeCAD.Vector(0.5, -2, 0), FreeCAD.Vector(1, 2, 0)]
try:
    cone.recompute()
except Exception:
    pass
cone.ProfilePoints = [FreeCAD.Vector(0, 1, 0), FreeCAD.Vector(0.5, 1, 0), FreeCAD.Vector(1, 2, 0)]
doc.recompute()
FreeCAD.Console.PrintError("AFTER " + cone.Status + " " + str(props._quieted) + "\n")
FreeCAD.Console.PrintError("VISIBLE ERROR\n")
# a refusal and a defect in one recompute: the defect's traceback still shows
second = GenCone.make_cone(axis, circle, doc=doc, name="Second")
GenCone.occ.build_shape = boom
cone.ProfilePoints = [FreeCAD.Vector(0, 1, 0), FreeCAD.Vector(0.5, -1, 0), FreeCAD.Vector(1, 2, 0)]
second.ProfileScale = 0.5
doc.recompute()
FreeCAD.Console.PrintError("BOTH " + second.Status[:14] + "\n")
"""


def test_a_refused_recompute_is_one_line_in_the_report_and_a_defect_keeps_its_traceback(tmp_path):
    """FreeCAD reports an exception leaving execute with its traceback: GenCone's refusals show
    the message alone ("GenCone error: <label>: ..."), once; a defect (here the builder raising
    a RuntimeError) still prints its traceback; sys.tracebacklimit is put back after each."""
    script = tmp_path / "report.py"
    script.write_text(SCRIPT % {"root": os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))})
    # one stream, so the markers the script prints (FreeCAD's console, like the reports) keep their place
    out = subprocess.run(["freecadcmd", str(script)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                         timeout=240)
    text = out.stdout
    refused, defect = text.split("LIMIT", 1)
    lines = [line for line in refused.splitlines() if "y (the scale) must be >= 0" in line]
    if int(FreeCAD.Version()[0]) >= 1:
        # FreeCAD 1.x: its own "<label>: <message>" (the exception's line for developers is held back)
        assert lines == ["GeneralizedCone: profile point 2 has y=-1: y (the scale) must be >= 0"], text[-3000:]
    else:
        assert lines == ["GenCone error: GeneralizedCone: profile point 2 has y=-1: y (the scale) must be >= 0"], text[-3000:]
    assert "Traceback" not in refused
    assert "LIMIT unset" in text
    assert "Traceback" in defect and "RuntimeError: a defect" in defect
    assert "STATUS GenCone defect: unexpected RuntimeError (a defect)" in defect
    assert "AFTER OK None" in defect and "VISIBLE ERROR" in defect
    both = defect.split("VISIBLE ERROR", 1)[1]
    assert "Traceback" in both and "RuntimeError: a defect" in both and "BOTH GenCone defect" in both, both[-3000:]
