"""Bad input: a clear error naming the rule and the input, the last good shape kept, FreeCAD alive.

Each case breaks a working cone in a document, recomputes, and checks the object's Status, its
shape (still the last good one), its error state, and that fixing the input brings it back.
"""

import math

import FreeCAD
import Part
import pytest

import GenCone
from GenCone.core.errors import (GenConeError, InputError, NonPlanarSectionError, OpenSectionError, ProfileError,
                                 ZeroLengthError)
from helpers import V, circle_sketch, line_sketch


@pytest.fixture
def cone(doc):
    obj = GenCone.make_cone(line_sketch(doc), circle_sketch(doc), profile=[(0, 1), (1, 0.5)], doc=doc)
    assert obj.Status == "OK"
    return obj


def feature(doc, shape, name):
    f = doc.addObject("Part::Feature", name)
    f.Shape = shape
    return f


def break_and_check(cone, change, expected_words, repair=None):
    """Apply ``change``; the recompute must fail with a message holding ``expected_words`` while
    the shape stays the last good one; then ``repair`` must bring the cone back."""
    doc = cone.Document
    good_volume = cone.Shape.Volume
    good_box = cone.Shape.BoundBox
    change()
    doc.recompute()
    assert "Invalid" in cone.State
    for word in expected_words:
        assert word in cone.Status, cone.Status
    assert cone.Shape.Volume == pytest.approx(good_volume, rel=1e-12)
    assert cone.Shape.BoundBox.isInside(good_box) or cone.Shape.BoundBox == good_box
    if repair is not None:
        repair()
        doc.recompute()
        assert cone.Status == "OK" and "Invalid" not in cone.State
        assert cone.Shape.isValid()


def test_open_section_with_solid_true(cone):
    doc = cone.Document
    arc = feature(doc, Part.ArcOfCircle(Part.Circle(V(0, 0, 0), V(0, 0, 1), 10), 0, math.pi).toShape(), "Arc")
    section = cone.Section
    break_and_check(cone, lambda: setattr(cone, "Section", arc), ["open wire", "Solid"],
                    lambda: setattr(cone, "Section", section))


def test_open_section_with_solid_false_is_a_shell(cone):
    doc = cone.Document
    cone.Section = feature(doc, Part.ArcOfCircle(Part.Circle(V(0, 0, 0), V(0, 0, 1), 10), 0, math.pi).toShape(), "Arc")
    cone.Solid = False
    doc.recompute()
    assert cone.Status == "OK" and cone.Shape.ShapeType in ("Face", "Shell")


def test_profile_x_outside_0_1(cone):
    old = cone.ProfilePoints
    break_and_check(cone, lambda: setattr(cone, "ProfilePoints", [V(0, 1, 0), V(1.5, 0.5, 0)]),
                    ["x=1.5", "0..1", "point 2"], lambda: setattr(cone, "ProfilePoints", old))


def test_profile_y_negative(cone):
    old = cone.ProfilePoints
    break_and_check(cone, lambda: setattr(cone, "ProfilePoints", [V(0, 1, 0), V(1, -0.2, 0)]),
                    ["y=-0.2", ">= 0"], lambda: setattr(cone, "ProfilePoints", old))


def test_profile_with_nan(cone):
    break_and_check(cone, lambda: setattr(cone, "ProfilePoints", [V(0, 1, 0), V(float("nan"), 0.5, 0)]),
                    ["not a finite number"])


def test_zero_length_trajectory(cone):
    doc = cone.Document
    tiny = feature(doc, Part.LineSegment(V(0, 0, 0), V(1e-9, 0, 0)).toShape(), "Tiny")
    break_and_check(cone, lambda: setattr(cone, "Trajectory", (tiny, [])), ["zero length"])


def test_non_planar_section(cone):
    doc = cone.Document
    pts = [V(0, 0, 0), V(10, 0, 0), V(10, 10, 5), V(0, 10, 0), V(0, 0, 0)]
    skew = feature(doc, Part.makePolygon(pts), "Skew")
    break_and_check(cone, lambda: setattr(cone, "Section", skew), ["not planar"])


def test_deleted_section_sketch(cone):
    doc = cone.Document
    name = cone.Section.Name
    break_and_check(cone, lambda: doc.removeObject(name), ["no section"])


def test_emptied_trajectory_sketch(cone):
    traj = cone.Trajectory[0]
    break_and_check(cone, lambda: traj.deleteAllGeometry(), ["trajectory", "empty"])


def test_negative_tolerance_from_a_macro(cone):
    # FreeCAD stores a negative length as 0, which GenCone refuses by name
    break_and_check(cone, lambda: setattr(cone, "Tolerance", -1.0), ["Tolerance", "positive"],
                    lambda: setattr(cone, "Tolerance", 0.001))


def test_unknown_frame_mode_is_refused_by_the_property(cone):
    with pytest.raises(ValueError):
        cone.FrameMode = "Sideways"
    assert cone.FrameMode == "Frenet"


def test_twist_points_not_increasing(cone):
    break_and_check(cone, lambda: setattr(cone, "TwistPoints", [V(0, 0, 0), V(0.6, 30, 0), V(0.4, 60, 0)]),
                    ["increasing x", "point 3"], lambda: setattr(cone, "TwistPoints", []))


def test_closed_trajectory_with_different_end_sections(doc):
    cone = GenCone.make_cone(Part.makeCircle(30.0), Part.makeCircle(5.0), doc=doc)
    break_and_check(cone, lambda: setattr(cone, "ProfilePoints", [V(0, 1, 0), V(1, 0.5, 0)]), ["overlap"],
                    lambda: setattr(cone, "ProfilePoints", []))


def test_trajectory_turning_back_on_itself(doc):
    reversal = Part.makePolygon([V(0, 0, 0), V(0, 0, 50), V(0, 0, 20)])
    with pytest.raises(GenConeError, match="turns back on itself"):
        GenCone.make_cone(reversal, Part.makeCircle(5.0), doc=doc)
    assert len(doc.Objects) == 0


def test_up_vector_along_the_trajectory(cone):
    def change():
        cone.FrameMode = "UpVector"
        cone.UpVector = V(0, 0, 1)  # the axis runs along Z
    break_and_check(cone, change, ["UpVector", "along the up vector", "s=0 mm"],
                    lambda: setattr(cone, "UpVector", V(1, 0, 0)))


def test_orientation_key_tilting_90_degrees(cone):
    break_and_check(cone, lambda: setattr(cone, "OrientationKeys", ["0, 0, 0, 0", "1, 95, 0, 0"]),
                    ["key 2", "90 degrees"], lambda: setattr(cone, "OrientationKeys", []))


def test_orientation_keys_that_are_not_numbers(cone):
    break_and_check(cone, lambda: setattr(cone, "OrientationKeys", ["0, 0, 0", "half, 10, 0, 0"]),
                    ["OrientationKeys line 2"], lambda: setattr(cone, "OrientationKeys", []))


@pytest.mark.parametrize("kwargs, error, words", [
    (dict(profile=[(0, 1), (1.2, 1)]), ProfileError, "x must be within 0..1"),
    (dict(profile=[(0, 1), (1, -1)]), ProfileError, "y (the scale) must be >= 0"),
    (dict(profile=[(0, 1)]), ProfileError, "at least 2 points"),
    (dict(profile="big"), InputError, ""),
    (dict(twist="a lot"), InputError, "twist"),
    (dict(frame="Sideways"), InputError, "FrameMode"),
    (dict(tolerance=-0.1), InputError, "Tolerance"),
    (dict(tolerance=float("nan")), InputError, "Tolerance"),
    (dict(twist_along="Both"), InputError, "TwistAlong"),
])
def test_make_cone_rejects_bad_input_before_creating_anything(doc, kwargs, error, words):
    axis, section = line_sketch(doc), circle_sketch(doc)
    before = len(doc.Objects)
    with pytest.raises(error) as info:
        GenCone.make_cone(axis, section, doc=doc, **kwargs)
    assert words in str(info.value)
    assert len(doc.Objects) == before


def test_make_cone_errors_by_kind(doc):
    arc = Part.ArcOfCircle(Part.Circle(V(0, 0, 0), V(0, 0, 1), 10), 0, math.pi).toShape()
    with pytest.raises(OpenSectionError):
        GenCone.make_cone(Part.makeLine(V(0, 0, 0), V(0, 0, 10)), arc, doc=doc)
    with pytest.raises(ZeroLengthError):
        GenCone.make_cone(Part.LineSegment(V(0, 0, 0), V(1e-9, 0, 0)).toShape(), Part.makeCircle(1.0), doc=doc)
    with pytest.raises(NonPlanarSectionError):
        GenCone.make_cone(Part.makeLine(V(0, 0, 0), V(0, 0, 10)),
                          Part.makePolygon([V(0, 0, 0), V(10, 0, 0), V(10, 10, 5), V(0, 10, 0), V(0, 0, 0)]), doc=doc)
    with pytest.raises(InputError, match="no trajectory"):
        GenCone.make_cone(None, Part.makeCircle(1.0), doc=doc)
    assert len(doc.Objects) == 0


def test_freecad_is_alive_after_errors(doc):
    """After a series of failures the same session still builds cones."""
    for _ in range(3):
        with pytest.raises(GenConeError):
            GenCone.make_cone(Part.makeLine(V(0, 0, 0), V(0, 0, 10)), Part.makeCircle(1.0), profile=[(0, 1), (2, 1)],
                              doc=doc)
    cone = GenCone.make_cone(Part.makeLine(V(0, 0, 0), V(0, 0, 10)), Part.makeCircle(1.0), doc=doc)
    assert cone.Shape.isValid() and FreeCAD.ActiveDocument is not None


def test_a_failed_make_cone_raises_the_recompute_error_without_building_again(doc, monkeypatch):
    """make_cone raises the very error the recompute reported (a ValidityError with its
    findings) and leaves nothing in the document; the validity check ran once, in the recompute."""
    import GenCone.core.validity as validity
    from GenCone.core.errors import ValidityError

    calls = []
    real = validity.require_valid
    monkeypatch.setattr(validity, "require_valid", lambda *a, **k: calls.append(1) or real(*a, **k))
    arc = Part.ArcOfCircle(Part.Circle(V(10, 0, 0), V(0, 0, 1), 10.0), 2.0, 4.0).toShape()
    before = len(doc.Objects)
    with pytest.raises(ValidityError, match="local-overlap") as err:
        GenCone.make_cone(arc, Part.makeCircle(12.0), doc=doc)
    assert err.value.findings and {f.rule for f in err.value.findings} >= {"local-overlap"}
    assert calls == [1] and len(doc.Objects) == before
