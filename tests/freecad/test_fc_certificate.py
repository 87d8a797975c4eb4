"""The tube certificate against OCC: every cone it proves valid builds a solid that OCC's own
checks accept (BRepCheck and the boolean check, ``check(True)``: code GenCone does not share),
whose volume is the exact one where Pappus gives it; and the recompute of a proved cone no
longer pays the check's rules."""

import math
import time

import FreeCAD
import Part
import pytest

import GenCone
from GenCone.core.cone import prepare
from GenCone.core.validity import TOLERANCES, check_spec
from GenCone.core.validity.certificate import certify
from GenCone.occ import build_shape, cone_spec

V = FreeCAD.Vector


def bspline(points, periodic=False):
    curve = Part.BSplineCurve()
    curve.interpolate([V(*p) for p in points], PeriodicFlag=periodic)
    return curve.toShape()


def wave(n=8):
    return bspline([(12 * i, 6 * math.sin(0.9 * i), 4 * math.cos(0.7 * i)) for i in range(n)])


def ring():
    return bspline([(30 * math.cos(t), 20 * math.sin(t), 5 * math.sin(2 * t))
                    for t in [2 * math.pi * k / 10 for k in range(10)]], periodic=True)


CASES = {
    "helix tube": lambda: cone_spec(Part.makeHelix(15.0, 30.0, 15.0), Part.makeCircle(2.5), frame="Frenet"),
    "wave, profiled and twisted square": lambda: cone_spec(
        wave(), Part.makePolygon([V(2, 0, 0), V(0, 2, 0), V(-2, 0, 0), V(0, -2, 0), V(2, 0, 0)]),
        frame="RotationMinimizing", profile=[(0, 1.0), (0.3, 1.4), (0.7, 0.8), (1, 1.1)], twist=90.0),
    "ring of an off-centre circle": lambda: cone_spec(
        ring(), Part.makeCircle(2.0, V(0.8, 0.5, 0)), frame="RotationMinimizing"),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_proved_cone_passes_occ_checks(name):
    spec = CASES[name]()
    found = certify(spec, prepare(spec), float(spec.tolerance), TOLERANCES)
    assert found.valid, found.reason
    shape, _ = build_shape(spec)
    assert shape.isValid()
    shape.check(True)  # raises on any problem OCC finds
    assert shape.Volume > 0


def test_a_proved_tube_has_the_pappus_volume():
    """The helix tube at Tolerance 1e-5 mm: pi r^2 L to 1e-6, L the helix's own length
    (FreeCAD's edge)."""
    helix = Part.makeHelix(15.0, 30.0, 15.0)
    spec = cone_spec(helix, Part.makeCircle(2.5), frame="Frenet", tolerance=1e-5)
    assert certify(spec, prepare(spec), float(spec.tolerance), TOLERANCES).valid
    shape, _ = build_shape(spec)
    exact = math.pi * 2.5 ** 2 * helix.Length
    assert abs(shape.Volume - exact) / exact < 1e-6


def test_a_valid_cone_the_certificate_cannot_prove_is_left_to_the_rules():
    """A circle of 0.9 R on an arc of radius R is valid (the check's rules pass it, OCC agrees)
    but too fat for the certificate's near test."""
    arc = Part.ArcOfCircle(Part.Circle(V(0, 0, 0), V(0, 0, 1), 20.0), 0.0, 2.0).toShape()
    spec = cone_spec(arc, Part.makeCircle(18.0))
    assert not certify(spec, prepare(spec), float(spec.tolerance), TOLERANCES).valid
    assert check_spec(spec) == []
    shape, _ = build_shape(spec)
    shape.check(True)


def test_the_recompute_of_a_proved_cone_skips_the_rules(doc):
    """The document recompute of the helix tube: the check (certificate) takes less than a
    third of what the rules take on the same cone, measured in one run."""
    spine = doc.addObject("Part::Feature", "Spine")
    spine.Shape = Part.makeHelix(15.0, 30.0, 15.0)
    circle = doc.addObject("Part::Feature", "Circle")
    circle.Shape = Part.Wire(Part.makeCircle(2.5))
    cone = GenCone.make_cone(spine, circle, frame="Frenet", doc=doc)
    assert cone.Status == "OK"
    spec = CASES["helix tube"]()

    def best(fn, reps=5):
        times = []
        for _ in range(reps):
            t = time.perf_counter()
            fn()
            times.append(time.perf_counter() - t)
        return min(times)

    proved = best(lambda: check_spec(spec, prepared=prepare(spec)))
    rules = best(lambda: check_spec(spec, prepared=prepare(spec), certificate=False))
    assert proved < rules / 3, (proved, rules)
