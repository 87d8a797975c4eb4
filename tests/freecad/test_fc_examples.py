"""Every example builds a valid solid; where the shape has a closed-form volume, it matches."""

import importlib
import math

import FreeCAD
import pytest

EXAMPLES = ["vase", "twisted_bar", "ring", "tapered_spring", "horn", "picture_frame", "handrail"]


@pytest.mark.parametrize("name", EXAMPLES)
def test_example_builds_a_valid_solid(doc, name):
    cone = importlib.import_module(name).build(doc)
    assert cone.Status == "OK"
    shape = cone.Shape
    assert shape.ShapeType == "Solid" and shape.isValid()
    shape.check(True)
    assert cone.ErrorBound.Value <= cone.Tolerance.Value


def test_twisted_bar_volume_is_section_area_times_length(doc):
    cone = importlib.import_module("twisted_bar").build(doc)
    area = sum(f.Area for f in cone.Shape.Faces if f.Surface.__class__.__name__ == "BSplineSurface")
    assert abs(cone.Shape.Volume - 400 * 120) <= area * cone.ErrorBound.Value


def test_ring_volume_is_pappus(doc):
    cone = importlib.import_module("ring").build(doc)
    expected = math.pi * 10 * 6 * 2 * math.pi * 50
    assert abs(cone.Shape.Volume - expected) <= cone.Shape.Area * cone.ErrorBound.Value


def test_example_recomputes_after_its_sketch_changes(doc):
    cone = importlib.import_module("twisted_bar").build(doc)
    cone.Twist = 45
    doc.recompute()
    assert cone.Status == "OK" and cone.Shape.isValid()
    assert FreeCAD.ActiveDocument is not None
