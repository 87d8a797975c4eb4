"""Rings on FreeCAD's periodic B-splines, which are only C1 where they close (issue 16, item 6).

``Part.BSplineCurve().interpolate(points, PeriodicFlag=True)`` leaves a double knot at the
closing point of its cubic: the curvature jumps there and with it the Frenet normal (by 31.5 and
79.5 degrees on the two wavy rings below). Truths: a Frenet cone on such a ring is a valid
ring (no caps, ``check(True)`` passes) of Pappus volume A L; its section is placed alike at
p = 0 and p = 1; its frame is the exact Frenet frame of OCC's curve rolled by the closing ramps
(the whole jump spread over a single edge; nothing on an edge away from the closing vertex);
the rotation-minimizing frame kept raw is refused naming that frame and the fix.
"""

import math

import numpy as np
import pytest

import FreeCAD
import Part

import GenCone
from GenCone.core.cone import ConeSampler, prepare_section
from GenCone.core.frames import rotate_about, signed_angle
from GenCone.occ import cone_spec
from helpers import V


def wavy_ring(phase=0.3, n=8, radius=30.0, height=8.0):
    """FreeCAD's periodic interpolation of n points round a circle, three waves of +-height."""
    pts = [V(radius * math.cos(2 * math.pi * k / n), radius * math.sin(2 * math.pi * k / n),
             height * math.sin(6 * math.pi * k / n + phase)) for k in range(n)]
    curve = Part.BSplineCurve()
    curve.interpolate(pts, PeriodicFlag=True)
    return curve


def rectangle(w, h):
    pts = [V(-w / 2, -h / 2, 0), V(w / 2, -h / 2, 0), V(w / 2, h / 2, 0), V(-w / 2, h / 2, 0)]
    return Part.makePolygon(pts + pts[:1])


def frenet(curve, u):
    """OCC's Frenet normal and unit tangent of ``curve`` at parameter u."""
    _, d1, d2 = curve.getD2(u)
    t = np.array(tuple(d1))
    t /= np.linalg.norm(t)
    a = np.array(tuple(d2))
    n = a - (a @ t) * t
    return n / np.linalg.norm(n), t


def closing_jump(curve):
    """Angle of the Frenet normal at the start from the one at the end (the same tangent)."""
    n_end, _ = frenet(curve, curve.LastParameter)
    n_start, t_start = frenet(curve, curve.FirstParameter)
    return float(signed_angle(n_end, n_start, t_start))


@pytest.mark.parametrize("phase, degrees", [(0.3, -31.5), (1.0, 79.5)])
def test_freecad_periodic_interpolation_is_c1_where_it_closes(phase, degrees):
    curve = wavy_ring(phase)
    assert curve.isPeriodic() and curve.Degree == 3
    multiplicities = curve.getMultiplicities()
    assert multiplicities[0] == multiplicities[-1] == 2 and set(multiplicities[1:-1]) == {1}
    assert math.degrees(closing_jump(curve)) == pytest.approx(degrees, abs=0.05)


@pytest.mark.parametrize("phase, section", [(0.3, "circle"), (1.0, "rectangle")])
def test_frenet_ring_is_a_valid_ring_of_pappus_volume(doc, phase, section):
    """Circle r = 2, and rectangle 2 x 6 (its roll matters). At tolerance 1e-5 the volume's
    error bound (area x ErrorBound) is ~1e-5 of A L; measured: -3.4e-9 (circle; 1.2e-8 by a
    Gauss quadrature of the faces) and -4.2e-9 (rectangle; the same by quadrature), so OCC's
    Volume does not limit the check. (At the default 1e-3: 2e-7 to 5e-6, within ~1e-3.)"""
    edge = wavy_ring(phase).toShape()
    sec, area = (Part.makeCircle(2.0), math.pi * 4.0) if section == "circle" else (rectangle(2, 6), 12.0)
    cone = GenCone.make_cone(edge, sec, frame="Frenet", tolerance=1e-5, doc=doc)
    shape = cone.Shape
    assert cone.Status == "OK" and shape.ShapeType == "Solid" and shape.isValid()
    shape.check(True)
    assert not [f for f in shape.Faces if f.Surface.__class__.__name__ == "Plane"]  # a ring: no caps
    assert abs(shape.Volume / (area * edge.Length) - 1) < 1e-6


@pytest.mark.parametrize("edges", [1, 3])
def test_ring_frame_is_frenet_but_for_the_closing_ramps_and_closes(edges):
    """One edge: the frame is OCC's Frenet frame rolled by jump (s / L - 1/2). Three edges (the
    ring cut inside knot spans, where it is smooth): the middle one is Frenet itself, the others
    take half the jump each. The section's placement at p = 1 is the one at p = 0."""
    curve = wavy_ring(1.0)
    jump = closing_jump(curve)
    a, b = curve.FirstParameter, curve.LastParameter
    if edges == 1:
        trajectory = curve.toShape()
    else:
        cuts = [a, a + 0.3 * (b - a) + 1.7, a + 0.65 * (b - a) + 2.9, b]
        trajectory = Part.Wire([curve.toShape(u0, u1) for u0, u1 in zip(cuts[:-1], cuts[1:])])
    spec = cone_spec(trajectory, rectangle(2, 6), frame="Frenet")
    path = spec.trajectory
    assert path.closed and len(path.curves) == edges
    sampler = ConeSampler(spec, prepare_section(spec.section, 1e-3))
    origins, maps = sampler.placement(np.array([0.0, 1.0]))
    assert np.linalg.norm(origins[1] - origins[0]) < 1e-9
    np.testing.assert_allclose(maps[1], maps[0], atol=1e-12)
    s = np.linspace(0.0, path.length, 121)[:-1]
    frames = sampler.frames.at(s)
    expected = []
    for si, point, tangent in zip(s, path.point(s), frames[:, :, 2]):
        n, t = frenet(curve, curve.parameter(V(*point)))
        # the path may run either way round a closed edge (the normal is the same both ways,
        # and so is the jump seen along the path)
        assert abs(t @ tangent) == pytest.approx(1.0, abs=1e-9)
        t = tangent
        k = np.searchsorted(path.offsets, si, side="right") - 1
        lo, hi = path.offsets[k], path.offsets[k + 1]
        if edges == 1:
            roll = jump * (si / path.length - 0.5)
        else:
            roll = [-0.5 * jump * (hi - si) / (hi - lo), 0.0, 0.5 * jump * (si - lo) / (hi - lo)][k]
        expected.append(rotate_about(n, t, roll))
    np.testing.assert_allclose(frames[:, :, 0], np.array(expected), atol=1e-7)


def test_raw_rotation_minimizing_ring_is_refused_naming_the_frame_and_the_fix(doc):
    edge = wavy_ring(0.3).toShape()
    with pytest.raises(GenCone.ValidityError, match="RotationMinimizing frame comes back turned by .* degrees"
                                                    ".*turn SpreadClosingTwist on"):
        GenCone.make_cone(edge, rectangle(2, 6), frame="RotationMinimizing", spread_closing_twist=False, doc=doc)
    assert not [o for o in doc.Objects if o.TypeId == "Part::FeaturePython"]
