"""OCC's mesher (BRepMesh: FreeCAD's 3D view, STL export, the Mesh workbench) triangulates every
GenCone face whole: a closed face of a curved tube is cut along the cone into pieces at most
MESH_GIRTHS girths long, which it meshes; a longer one lost most of its middle."""

import math

import pytest

import FreeCAD
import Mesh  # noqa: F401  (MeshPart needs it loaded)
import MeshPart
import Part

from GenCone.occ import build_shape, cone_spec
from GenCone.occ import build as build_module

V = FreeCAD.Vector

#: (length, sag of the arc, radius): tubes whose single lateral face OCC meshed with 19-68 % of
#: its area missing before the rule
CURVED = [(30, 0.5, 0.5), (30, 3, 0.5), (60, 6, 0.5), (40, 5, 1.0), (90, 20, 1.0), (300, 30, 0.5)]


def tube(length, sag, radius):
    edge = Part.makeLine(V(0, 0, 0), V(length, 0, 0)) if sag == 0 else \
        Part.Arc(V(0, 0, 0), V(length / 2, sag, 0), V(length, 0, 0)).toShape()
    shape, _ = build_shape(cone_spec(edge, Part.makeCircle(radius), tolerance=1e-3, solid=True))
    return edge, shape


def worst_face_deficit(shape):
    worst = 0.0
    for face in shape.Faces:
        if not isinstance(face.Surface, Part.BSplineSurface):
            continue
        for deflection in (0.1, 0.05, 0.02, 0.01):
            mesh = MeshPart.meshFromShape(Shape=face, LinearDeflection=deflection, AngularDeflection=0.5)
            worst = max(worst, abs(mesh.Area - face.Area) / face.Area)
    return worst


@pytest.mark.parametrize("length, sag, radius", CURVED)
def test_every_face_of_a_curved_tube_meshes_whole(length, sag, radius):
    edge, shape = tube(length, sag, radius)
    deficit = worst_face_deficit(shape)
    print("arc %g mm (sag %g), r %g: %d faces, largest mesh area deficit %.4f" % (length, sag, radius,
                                                                                 len(shape.Faces), deficit))
    assert deficit < 0.02  # a chord's own deficit at these deflections; 0.19-0.68 before the rule
    lateral = [f for f in shape.Faces if isinstance(f.Surface, Part.BSplineSurface)]
    girth = 2 * math.pi * radius
    # about length / (MESH_GIRTHS girths) faces (the rule reads both from the control net, which
    # is a little longer than the surface each way)
    assert len(lateral) >= edge.Length / (build_module.MESH_GIRTHS * girth * 1.3)
    mesh = MeshPart.meshFromShape(Shape=shape, LinearDeflection=0.01 * radius)
    # a polygon of chords 1 % of the radius deep holds (4/3) 1 % less than its circle
    assert abs(mesh.Volume - shape.Volume) < 0.025 * shape.Volume


def test_a_straight_tube_stays_one_face_however_long():
    _, shape = tube(60, 0, 0.5)  # 19 girths
    assert len([f for f in shape.Faces if isinstance(f.Surface, Part.BSplineSurface)]) == 1
    assert worst_face_deficit(shape) < 0.02


OCC_76 = tuple(int(x) for x in Part.OCC_VERSION.split(".")[:2]) < (7, 7)


def test_the_rule_is_what_keeps_the_faces_whole(monkeypatch):
    """With the faces allowed 2.5 times longer (10 girths) the 30 mm arc's face is one again,
    and the mesher of OCC 7.6 (FreeCAD 0.20, 0.21) loses a fifth of it or more: the rule, not
    luck, makes its meshes whole. OCC 7.8 (FreeCAD 1.0) meshes the long face whole."""
    monkeypatch.setattr(build_module, "MESH_GIRTHS", 10.0)
    _, shape = tube(30, 3, 0.5)
    assert len([f for f in shape.Faces if isinstance(f.Surface, Part.BSplineSurface)]) == 1
    if OCC_76:
        assert worst_face_deficit(shape) > 0.15
    else:
        assert worst_face_deficit(shape) < 0.02
