"""A bridge patch (GenCone.core.g1.bridge) between two real GenCone tubes, judged by OCC alone:
the seams' normal angles (tests/freecad/seams.py: Face.normalAt on both sides, 100 points a
seam) and the sewn shell."""

import math

import numpy as np
import pytest

import FreeCAD
import Part

from GenCone.core.cone import build_cone
from GenCone.core.g1 import bridge, splines
from GenCone.occ import cone_shape, cone_spec
from GenCone.occ.branched import _bridge_surface

import seams

V = FreeCAD.Vector


def tube(start, direction, length=30.0, radius=3.0):
    d = V(*direction).normalize()
    spec = cone_spec(Part.makeLine(V(*start), V(*start) + d * length), Part.makeCircle(radius), tolerance=1e-6,
                     solid=False)
    return build_cone(spec)


def elbow(tilt=None, wrong=False):
    """Tube A along +x ending at the origin, tube B starting at (20, 15, 0) at 60 degrees, and
    the bridge between A's last section and B's first, in two halves (the section cut at its
    start and middle, as a junction cuts its limit sections into half-sections)."""
    a_cone = tube((-30, 0, 0), (1, 0, 0))
    b_cone = tube((20, 15, 0), (math.cos(math.pi / 3), math.sin(math.pi / 3), 0))
    a, ax = bridge.patch_end(a_cone.patches[-1], 1)
    b, bx = bridge.patch_end(b_cone.patches[0], 0)
    if wrong:  # B's cross derivative given a radial part: out of B's tangent plane
        radial = (b.poles - np.array([20.0, 15.0, 0.0])) / 3.0
        bx = type(bx)(bx.degree, bx.knots, bx.poles + 0.3 * np.linalg.norm(bx.poles, axis=1, keepdims=True) * radial)
    la, lb = bridge.default_scale(a, b, ax), bridge.default_scale(a, b, bx)
    lo, hi = a.domain
    faces = []
    for s0, s1 in ((lo, 0.5 * (lo + hi)), (0.5 * (lo + hi), hi)):
        pieces = [splines.piece(x, s0, s1) for x in (a, ax, b, bx)]
        faces.append(_bridge_surface(*bridge.bridge(*pieces, la=la, lb=lb, ma=tilt, mb=tilt)).toShape())
    shell = Part.Shell(cone_shape(a_cone, solid=False).Faces + faces + cone_shape(b_cone, solid=False).Faces)
    shell.sewShape()
    return shell, faces


def bridge_seams(shell, faces):
    """The seams between a bridge face and a tube face, and between the two bridge halves."""
    ids = {i for i, f in enumerate(shell.Faces) if any(f.isSame(b) or abs(f.Area - b.Area) < 1e-9 for b in faces)}
    found = seams.seam_angles(shell, samples=100)
    to_tubes = [s for s in found if (s.faces[0] in ids) != (s.faces[1] in ids)]
    between = [s for s in found if s.faces[0] in ids and s.faces[1] in ids and s.faces[0] != s.faces[1]]
    return to_tubes, between, found


def test_a_bridge_between_two_tubes_is_exactly_g1_and_sewn():
    shell, faces = elbow()
    # the two bridge halves, and each tube in 2 faces along, each round its whole section (the
    # circle's spans fit one face: GenCone.occ.build's face-size rule)
    assert shell.isValid() and len(shell.Faces) == 6
    to_tubes, between, found = bridge_seams(shell, faces)
    assert len(to_tubes) == 4 and len(between) == 2  # two sections in halves, the halves' two side curves
    worst = max(s.angle for s in found)
    print("elbow: %d seams, max normal angle %.3g rad" % (len(found), worst))
    assert worst < 1e-12
    free = [e for e in shell.Edges if len(shell.ancestorsOfType(e, Part.Face)) == 1 and not e.isSeam(
        shell.ancestorsOfType(e, Part.Face)[0])]
    far = [V(-30, 0, 0), V(20, 15, 0) + V(math.cos(math.pi / 3), math.sin(math.pi / 3), 0) * 30]
    # only the tubes' far sections are free (one closed edge each): every other edge is shared
    assert len(free) == 2 and all(min(abs((e.valueAt(e.FirstParameter + k * (e.LastParameter - e.FirstParameter) / 4)
                                          - c).Length - 3.0) for c in far) < 1e-6 for e in free for k in range(5))
    # the gap: every seam's points (100 a seam) projected on both faces' surfaces
    gap = 0.0
    for seam in to_tubes + between:
        edge = shell.Edges[seam.edge]
        for k in range(1, 101):
            point = edge.valueAt(edge.FirstParameter + k * (edge.LastParameter - edge.FirstParameter) / 101)
            for i in seam.faces:
                surface = shell.Faces[i].Surface
                gap = max(gap, (surface.value(*surface.parameter(point)) - point).Length)
    print("elbow: largest gap %.3g mm" % gap)
    assert gap < 1e-7


def test_a_tilted_bridge_stays_g1_with_the_tubes():
    """A tilt (the boundaries' own derivative added to the cross derivative) keeps the joins to
    the tubes G1 (it stays in their tangent planes); between the two halves it does not have to."""
    shell, faces = elbow(tilt=[0.0, 0.6, -0.4])
    to_tubes, _, _ = bridge_seams(shell, faces)
    assert len(to_tubes) == 4
    assert max(s.angle for s in to_tubes) < 1e-12


def test_a_cross_derivative_out_of_the_tangent_plane_is_seen_as_a_crease():
    """The judge is not blind: B's cross derivative turned out of B's tangent plane gives a
    seam of a visible angle at B, and the seams at A stay smooth."""
    shell, faces = elbow(wrong=True)
    to_tubes, _, _ = bridge_seams(shell, faces)
    angles = sorted(s.angle for s in to_tubes)
    assert angles[1] < 1e-12 and angles[2] > 1e-2
