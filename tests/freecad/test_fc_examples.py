"""Every example builds a valid solid; where the shape has a closed-form volume, it matches."""

import importlib
import math

import FreeCAD
import pytest
from helpers import EXAMPLES



@pytest.mark.parametrize("name", EXAMPLES)
def test_example_builds_a_valid_solid(doc, name):
    cone = importlib.import_module(name).build(doc)
    assert cone.Status == "OK"
    shape = cone.Shape
    assert shape.ShapeType == "Solid" and shape.isValid()
    shape.check(True)
    if hasattr(cone, "ErrorBound"):  # a junction's bridge has no exact shape to be near
        assert cone.ErrorBound.Value <= cone.Tolerance.Value
        assert 0 < cone.AngleErrorBound <= cone.AngularTolerance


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


def test_duct_transition_ends_are_the_square_and_the_circle_where_the_bend_ends(doc):
    """The path is a 40 mm line then a quarter arc of radius 60 (drawn clockwise, which the
    sketch stores reversed): the square cap sits at the origin facing -Z, the round cap at
    (60, 0, 100) facing +X, and the volume lies between the two constant-section sweeps."""
    cone = importlib.import_module("duct_transition").build(doc)
    planes = [f for f in cone.Shape.Faces if f.Surface.__class__.__name__ == "Plane"]
    by_area = sorted(planes, key=lambda f: f.Area)
    circle, square = by_area
    assert abs(square.Area - 2500) < 1e-6 and square.CenterOfMass.Length < 1e-6
    assert abs(abs(square.normalAt(0, 0).z) - 1) < 1e-9
    assert abs(circle.Area - math.pi * 22 ** 2) < 1e-3 * circle.Area
    assert (circle.CenterOfMass - FreeCAD.Vector(60, 0, 100)).Length < 1e-6
    assert abs(abs(circle.normalAt(0, 0).x) - 1) < 1e-9
    length = 40 + 60 * math.pi / 2
    assert math.pi * 22 ** 2 * length < cone.Shape.Volume < 2500 * length


def test_sketch_helper_joins_a_clockwise_arc_where_it_was_drawn(doc):
    """The sketch stores arcs counter-clockwise: the helper must constrain the vertices that
    touch, or the solver drags the line onto the arc's far end."""
    from _sketch import V, sketch
    import Part
    sk = sketch(doc, "Bend", [Part.LineSegment(V(0, 0, 0), V(0, 40, 0)),
                              Part.Arc(V(0, 40, 0), V(60 - 60 * math.sqrt(0.5), 40 + 60 * math.sqrt(0.5), 0), V(60, 100, 0))])
    doc.recompute()
    ends = sorted((round(v.Point.x, 6), round(v.Point.y, 6)) for v in sk.Shape.Vertexes)
    assert ends == [(0, 0), (0, 40), (60, 100)]
    assert abs(sk.Shape.Length - (40 + 30 * math.pi)) < 1e-9
