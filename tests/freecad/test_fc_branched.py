"""Branched cones (thesis VII; GenCone.occ.branched, GenCone.make_branched_cone), judged by OCC
and FreeCAD's mesh kernel: one valid closed solid, every seam off the caps G1 (OCC's normals,
100 points a seam), shared edges without gaps, OCC's boolean check clean, the volume against the
mesh's, STEP and FCStd round trips; every bad tree refused with the node named."""

import math
import os
import sys

import pytest

import FreeCAD
import Mesh  # noqa: F401  (MeshPart needs it loaded)
import MeshPart
import Part

import numpy as np

import GenCone
from GenCone.occ.build import knots_and_mults
from GenCone.core.errors import GenConeError, TrajectoryError, ValidityError
from GenCone.occ.branched import branched_shape
from GenCone.occ.guard import occ_problems

import seams
from helpers import flux_volume, well_shaped_crossings

V = FreeCAD.Vector
O = V(0, 0, 0)


def d(angle):
    a = math.radians(angle)
    return V(math.cos(a), math.sin(a), 0)


def star(angles, length=40.0):
    """A trunk arriving at the origin along +x from angle 180, and branches leaving it."""
    return [Part.makeLine(d(angles[0]) * length, O)] + [Part.makeLine(O, d(a) * length) for a in angles[1:]]


def binary_tree(radius_scale=1.0):
    pieces, tips = [Part.makeLine(V(0, -40, 0), O)], [(O, 90.0, 40.0)]
    for _ in range(2):
        new = []
        for p, heading, length in tips:
            for turn in (-35, 35):
                q = p + d(heading + turn) * (0.7 * length)
                pieces.append(Part.makeLine(p, q))
                new.append((q, heading + turn, 0.7 * length))
        tips = new
    return pieces


TREES = {
    "symmetric Y": (lambda: star([180, 60, -60]), 3.0),
    "asymmetric Y": (lambda: [Part.makeLine(d(180) * 40, O), Part.makeLine(O, d(30) * 50),
                              Part.makeLine(O, d(-100) * 30)], 3.0),
    "sharp branch (25 degrees)": (lambda: star([180, 12.5, -12.5], 60.0), 3.0),
    "curved branch": (lambda: [Part.makeLine(d(180) * 40, O), Part.ArcOfCircle(O, V(20, 8, 0), V(40, 0, 0)).toShape(),
                               Part.makeLine(O, d(-70) * 40)], 3.0),
    "binary tree of 7": (binary_tree, 2.0),
    # the thesis' own junction: two arcs leave the trunk's end along it and curve apart
    "tangent Y (the thesis' junction)": (lambda: [
        Part.makeLine(V(-40, 0, 0), O),
        Part.ArcOfCircle(Part.Circle(V(0, 30, 0), V(0, 0, 1), 30), -math.pi / 2, -math.pi / 6).toShape(),
        Part.ArcOfCircle(Part.Circle(V(0, -30, 0), V(0, 0, 1), 30), math.pi / 6, math.pi / 2).toShape()], 3.0),
    # the general junction (GenCone.core.branching.y_junction): holes filled by exactly G1 quads
    "planar Y, three radii": (lambda: star([180, 60, -60]), [3.0, 2.5, 2.0]),
    "non-coplanar Y, three radii": (lambda: [Part.makeLine(V(-50, 0, 0), O),
                                             Part.Arc(O, V(15, 20, 10), V(20, 40, 30)).toShape(),
                                             Part.makeLine(O, V(25, -30, -15))], [5.0, 3.5, 2.5]),
    "T in 3D, two radii": (lambda: [Part.makeLine(V(-40, 0, 0), O), Part.makeLine(O, V(40, 0, 0)),
                                    Part.makeLine(O, V(0, 0, 40))], [3.0, 3.0, 2.0]),
    # 25 degrees between the branches: the first tilt's bridges run into each other, the second's do not
    "sharp non-coplanar branch": (lambda: [
        Part.makeLine(V(-40, 0, 0), O),
        Part.makeLine(O, V(60 * math.cos(0.218), 60 * math.sin(0.218), 3)),
        Part.makeLine(O, V(60 * math.cos(0.218), -60 * math.sin(0.218), -3))], [3.0, 2.5, 2.5]),
    # junctions of more branches (issue 20): the holes are the faces of the hull of the directions
    "planar 4-way cross": (lambda: star([180, 90, 0, -90]), 3.0),
    "planar 4-way cross, four radii": (lambda: star([180, 90, 0, -90]), [3.0, 2.5, 2.0, 2.5]),
    "trifurcation": (lambda: [Part.makeLine(V(-40, 0, 0), O)] + [
        Part.makeLine(O, V(24, 40 * math.cos(a), 40 * math.sin(a))) for a in (0.3, 0.3 + 2 * math.pi / 3,
                                                                            0.3 + 4 * math.pi / 3)],
        [4.0, 2.5, 2.5, 2.5]),
    "6-valent cube node": (lambda: [Part.makeLine(V(-40, 0, 0), O)] + [
        Part.makeLine(O, V(*p)) for p in ((40, 0, 0), (0, 40, 0), (0, -40, 0), (0, 0, 40), (0, 0, -40))], 3.0),
    "non-coplanar 5-valent, five radii": (lambda: [Part.makeLine(V(-45, 0, 0), O)] + [
        Part.makeLine(O, V(*p)) for p in ((12, 36, 8), (20, -20, 28), (8, -24, -32), (35, 5, -25))],
        [4.0, 3.0, 2.5, 2.0, 2.2]),
}


def sections_of(radius):
    if isinstance(radius, list):
        return [Part.makeCircle(r) for r in radius]
    return Part.makeCircle(radius)


def leaf_caps(branches, shape):
    """The seams on the leaves' caps: edges whose points lie at the section radius from a leaf."""
    ends = [v.Point for b in branches for v in b.Vertexes]
    leaves = [p for p in ends if sum((p - q).Length < 1e-6 for q in ends) == 1]
    return leaves


@pytest.mark.parametrize("name", list(TREES))
def test_a_branched_cone_is_one_valid_g1_solid(name):
    make, radius = TREES[name]
    branches = make()
    solid, report = branched_shape(branches, sections_of(radius), tolerance=1e-4)
    radii = radius if isinstance(radius, list) else [radius] * len(branches)
    assert solid.ShapeType == "Solid" and solid.isValid() and solid.isClosed()
    assert not occ_problems(solid)
    found = seams.seam_angles(solid, samples=100)
    leaves = leaf_caps(branches, solid)
    creases, smooth = [], []
    for s in found:
        edge = solid.Edges[s.edge]
        # (the sections are B-splines within the Tolerance, 1e-4 mm, of the circle)
        on_cap = any(abs((edge.valueAt(edge.FirstParameter) - leaf).Length - r) < 1e-4
                     and abs((edge.valueAt(0.5 * (edge.FirstParameter + edge.LastParameter)) - leaf).Length - r) < 1e-4
                     for leaf in leaves for r in set(radii))
        (creases if on_cap else smooth).append(s)
    worst = max(s.angle for s in smooth)
    gap = seams.gap_of(solid, found)
    mesh = MeshPart.meshFromShape(Shape=solid, LinearDeflection=0.005)
    coarse = MeshPart.meshFromShape(Shape=solid, LinearDeflection=0.02)
    fills = [f for j in report["junctions"].values() for f in (j.fills or [])]
    print("%s: %d junctions, %d faces, %d seams: smooth max %.3g rad, %d cap creases (%.3g..%.3g rad); max gap %.3g mm; "
          "valid, OCC check clean; volume %.6f (mesh %.6f)%s" % (
              name, len(report["junctions"]), len(solid.Faces), len(found), worst, len(creases),
              min(s.angle for s in creases), max(s.angle for s in creases), gap, solid.Volume, mesh.Volume,
              "; %d hole fills, certificate %.2g, tilts %s deg" % (
                  len(fills), max(max(f.seams) for f in fills),
                  sorted({round(math.degrees(j.tilt), 3) for j in report["junctions"].values()})) if fills else ""))
    assert worst < 1e-9  # the issue asks < 1e-6 rad
    assert all(abs(s.angle - math.pi / 2) < 1e-6 for s in creases)
    # a crease on every leaf's cap, and nowhere else
    assert {min(range(len(leaves)), key=lambda k: (solid.Edges[s.edge].valueAt(solid.Edges[s.edge].FirstParameter)
                                                    - leaves[k]).Length) for s in creases} == set(range(len(leaves)))
    assert gap < 1e-7
    assert not mesh.hasSelfIntersections()
    # the mesh's volume comes closer as it gets finer, and is close: the solid's volume is the solid's
    assert abs(mesh.Volume - solid.Volume) < abs(coarse.Volume - solid.Volume)
    assert abs(mesh.Volume - solid.Volume) < 2e-3 * solid.Volume
    # more than the tubes it is made of, less than their full lengths' (the junction trims their overlap)
    tubes = sum(math.pi * radii[tb.pieces[0]] ** 2 * (b.Length - sum(report["limits"][n] for n in tb.nodes
                                                                    if n in report["limits"]))
                for b, tb in zip(branches, report["tree"].branches) if len(tb.pieces) == 1 and tb.pieces[0] < len(branches))
    assert solid.Volume > tubes


def test_a_branched_cone_fuses_fillets_and_round_trips_through_step(tmp_path):
    branches = star([180, 60, -60])
    solid, _ = branched_shape(branches, Part.makeCircle(3.0), tolerance=1e-4)
    fused = solid.fuse(Part.makeBox(10, 10, 10, V(-30, -5, -5)))
    assert fused.isValid() and fused.Volume > solid.Volume
    cut = solid.cut(Part.makeCylinder(1.0, 20, V(0, 0, -10)))  # a hole through the junction
    assert cut.isValid() and solid.Volume - cut.Volume > 0.9 * math.pi * 1.0 * 6.0  # at least 6 mm of the r = 1 hole
    caps = [e for e in solid.Edges if abs((e.valueAt(e.FirstParameter) - d(180) * 40).Length - 3.0) < 1e-4]
    assert caps
    filleted = solid.makeFillet(0.5, caps)
    assert filleted.isValid() and filleted.Volume < solid.Volume
    path = os.path.join(str(tmp_path), "y.step")
    solid.exportStep(path)
    back = Part.read(path)
    assert back.isValid() and abs(back.Volume - solid.Volume) < 1e-6 * solid.Volume


def test_a_non_coplanar_branched_cone_fuses_fillets_and_round_trips_through_step(tmp_path):
    make, radii = TREES["non-coplanar Y, three radii"]
    solid, _ = branched_shape(make(), sections_of(radii), tolerance=1e-4)
    fused = solid.fuse(Part.makeBox(10, 10, 10, V(-40, -5, -5)))
    assert fused.isValid() and fused.Volume > solid.Volume
    cut = solid.cut(Part.makeCylinder(1.0, 30, V(0, 0, -15)))  # a hole through the junction
    assert cut.isValid() and solid.Volume - cut.Volume > 0.9 * math.pi * 1.0 * 6.0
    caps = [e for e in solid.Edges if abs((e.valueAt(e.FirstParameter) - V(-50, 0, 0)).Length - radii[0]) < 1e-4]
    assert caps
    filleted = solid.makeFillet(0.5, caps)
    assert filleted.isValid() and filleted.Volume < solid.Volume
    path = os.path.join(str(tmp_path), "y3d.step")
    solid.exportStep(path)
    back = Part.read(path)
    assert back.isValid() and abs(back.Volume - solid.Volume) < 1e-6 * solid.Volume


@pytest.mark.parametrize("name, branches, radius, error, message", [
    # (r = 6 fits with A = 0.1: d = 2 r 1.1 / sqrt(3) = 7.6 mm of 10; r = 8 needs 10.2)
    ("section too large", lambda: star([180, 60, -60], 10.0), 8.0, ValidityError,
     "the junction of 3 branches at \\(0, 0, 0\\) is too crowded for its sections.*even with its limit sections only "
     "0.1 of the smaller section's diameter apart.*the shortest, branch 1 \\(.*\\), is 10 mm long"),
    ("four ends, two 10 degrees apart", lambda: star([180, 90, 5, -5]), 2.0, TrajectoryError,
     "only 10.0 degrees apart"),
    ("branches 10 degrees apart", lambda: star([180, 5, -5]), 2.0, TrajectoryError, "only 10.0 degrees apart"),
    ("no branching", lambda: [Part.makeLine(V(-40, 0, 0), O), Part.makeLine(O, V(40, 10, 0))], 2.0, TrajectoryError,
     "does not branch"),
    ("branches crossing", lambda: [Part.makeLine(V(-40, 0, 0), O), Part.makeLine(O, V(30, 30, 0)),
                                   Part.makePolygon([O, V(30, -30, 0), V(35, 10, 0), V(10, 40, 0)])],
     2.0, ValidityError, "branches 2 \\(input 2\\) and 3 \\(input 3 edge 1\\) run into each other near \\(23.6"),
    ("a loop", lambda: [Part.makeLine(O, V(40, 0, 0)), Part.makeLine(V(40, 0, 0), V(20, 30, 0)),
                        Part.makeLine(V(20, 30, 0), O), Part.makeLine(O, V(-30, 0, 0))], 2.0, TrajectoryError, "loop"),
])
def test_bad_trees_are_refused_with_the_node_named(name, branches, radius, error, message):
    with pytest.raises(error, match=message):
        branched_shape(branches(), Part.makeCircle(radius), tolerance=1e-4)


def test_a_junction_whose_patches_run_into_each_other_is_refused_naming_the_node(monkeypatch):
    """The junction check (GenCone.core.branching.junction_crossings) at work: at 25 degrees
    between the branches the first tilt's trunk bridges run into each other (OCC's boolean check
    agrees); with only that tilt to try, the junction is refused, its node named."""
    import GenCone.core.branching as branching

    branches = TREES["sharp non-coplanar branch"][0]
    sections = sections_of(TREES["sharp non-coplanar branch"][1])
    solid, report = branched_shape(branches(), sections, tolerance=1e-4)
    assert [j.tilt for j in report["junctions"].values()] == [branching.TILTS[1]]
    monkeypatch.setattr(branching, "TILTS", branching.TILTS[:1])
    with pytest.raises(ValidityError, match="the junction at \\(0, 0, 0\\) cannot be closed: its patches run into "
                                            "each other or into a branch \\(\\d+ crossing facets\\)"):
        branched_shape(branches(), sections, tolerance=1e-4)
    # what the check saw, OCC's boolean check sees: the junction built anyway crosses itself
    monkeypatch.setattr(branching, "junction_crossings", lambda *a, **k: 0)
    solid, _ = branched_shape(branches(), sections, tolerance=1e-4)
    assert any("SelfIntersect" in p for p in occ_problems(solid))


def test_the_junction_check_leaves_out_one_band_along_the_seams(monkeypatch):
    """BAND = 1: without it the grids of two patches that meet G1 along a seam, whose vertices
    are not shared, cross by their chord error alone: the sharp junction at its second tilt,
    sound by OCC's boolean check, would be refused."""
    import GenCone.core.branching as branching
    import GenCone.core.validity.junction as check

    branches = TREES["sharp non-coplanar branch"][0]
    sections = sections_of(TREES["sharp non-coplanar branch"][1])
    monkeypatch.setattr(branching, "TILTS", branching.TILTS[1:2])
    solid, _ = branched_shape(branches(), sections, tolerance=1e-4)
    assert not occ_problems(solid)
    monkeypatch.setattr(check, "BAND", 0)
    with pytest.raises(ValidityError, match="crossing facets"):
        branched_shape(branches(), sections, tolerance=1e-4)


@pytest.fixture
def doc():
    document = FreeCAD.newDocument("BranchedTest")
    yield document
    if document.Name in FreeCAD.listDocuments():
        FreeCAD.closeDocument(document.Name)


def test_the_document_object_recomputes_keeps_its_last_good_shape_and_reopens(tmp_path):
    doc = FreeCAD.newDocument("BranchedReopen")
    tree = doc.addObject("Part::Feature", "Tree")
    tree.Shape = Part.Compound(star([180, 60, -60]))
    circle = doc.addObject("Part::Circle", "Circle")
    circle.Radius = 3.0
    doc.recompute()
    obj = GenCone.make_branched_cone([tree], circle, tolerance=1e-4)
    assert obj.Status == "OK" and obj.Junctions == 1 and len(obj.LimitDistances) == 1
    volume = obj.Shape.Volume
    circle.Radius = 4.0
    doc.recompute()
    assert obj.Status == "OK" and obj.Shape.Volume > 1.5 * volume
    good = obj.Shape.Volume
    circle.Radius = 40.0  # far too large: the last good shape stays, the status says why
    doc.recompute()
    assert "too crowded for its sections" in obj.Status and abs(obj.Shape.Volume - good) < 1e-9
    circle.Radius = 3.0
    doc.recompute()
    path = os.path.join(str(tmp_path), "branched.FCStd")
    doc.saveAs(path)
    FreeCAD.closeDocument(doc.Name)
    reopened = FreeCAD.openDocument(path)
    try:
        again = reopened.getObject("BranchedCone")
        assert abs(again.Shape.Volume - volume) < 1e-9 * volume  # the shape as saved
        again.touch()
        reopened.recompute()
        assert again.Status == "OK" and abs(again.Shape.Volume - volume) < 1e-9 * volume
    finally:
        FreeCAD.closeDocument(reopened.Name)


def test_sections_and_profiles_per_branch_in_a_document(tmp_path):
    """A non-coplanar Y of three Part::Line branches, three circles and three profiles (points, a
    scale, a curve): the trunk's stretch far from the node is the frustum its linear profile
    makes (closed form, cut out by OCC); changing a branch's circle recomputes it; the file
    reopens with its shape."""
    doc = FreeCAD.newDocument("BranchedProfiles")
    try:
        lines = []
        for name, (a, b) in (("Trunk", (V(-50, 0, 0), O)), ("Up", (O, V(30, 25, 12))), ("Down", (O, V(25, -30, -15)))):
            line = doc.addObject("Part::Line", name)
            line.X1, line.Y1, line.Z1, line.X2, line.Y2, line.Z2 = a.x, a.y, a.z, b.x, b.y, b.z
            lines.append(line)
        circles = []
        for name, r in (("C0", 4.0), ("C1", 3.0), ("C2", 2.5)):
            c = doc.addObject("Part::Circle", name)
            c.Radius = r
            circles.append(c)
        curve = doc.addObject("Part::Feature", "DownProfile")
        spline = Part.BSplineCurve()
        spline.interpolate([V(0, 1, 0), V(0.5, 0.88, 0), V(1, 0.7, 0)])
        curve.Shape = spline.toShape()
        doc.recompute()
        obj = GenCone.make_branched_cone(lines, circles, profiles=[[(0, 1.0), (1, 0.6)], 0.9, curve], tolerance=1e-4)
        assert obj.Status == "OK" and list(obj.ProfilePointCounts) == [2, 0, 0] and list(obj.ProfileCurveBranches) == [3]
        solid = obj.Shape
        assert solid.isValid() and not occ_problems(solid)
        piece = solid.common(Part.makeBox(20, 20, 20, V(-50, -10, -10)))  # x from -50 to -30: the trunk's t 0..0.4
        big, small = 4.0, 4.0 * (1 - 0.4 * 0.4)
        frustum = math.pi * 20 / 3 * (big ** 2 + big * small + small ** 2)
        assert abs(piece.Volume - frustum) < 1e-4 * frustum, (piece.Volume, frustum)
        found = seams.seam_angles(solid, samples=100)
        assert max(s.angle for s in found if s.angle < 1.0) < 1e-9
        volume = solid.Volume
        circles[1].Radius = 3.5
        doc.recompute()
        assert obj.Status == "OK" and obj.Shape.Volume > volume + 100
        volume = obj.Shape.Volume
        path = os.path.join(str(tmp_path), "profiles.FCStd")
        doc.saveAs(path)
    finally:
        FreeCAD.closeDocument(doc.Name)
    reopened = FreeCAD.openDocument(path)
    try:
        again = reopened.getObject("BranchedCone")
        again.touch()
        reopened.recompute()
        assert again.Status == "OK" and abs(again.Shape.Volume - volume) < 1e-9 * volume
    finally:
        FreeCAD.closeDocument(reopened.Name)


def leaf_axis(solid, leaf, along):
    """The unit major axis (up to sign) of the elliptic cap at ``leaf``: the farthest point of the
    cap's edge from the leaf, in the plane across ``along``."""
    best = None
    for e in solid.Edges:
        points = [e.valueAt(e.FirstParameter + k * (e.LastParameter - e.FirstParameter) / 720) for k in range(720)]
        if max(abs((p - leaf).dot(along)) for p in points) > 1e-6 or min((p - leaf).Length for p in points) > 10:
            continue
        far = max(points, key=lambda p: (p - leaf).Length)
        best = (far - leaf).normalize()
    return best


def test_twists_per_branch_turn_an_elliptic_section(doc):
    """An ellipse swept along a non-coplanar Y with a twist of 45 degrees on the branch drawn
    from the node to its leaf: its leaf cap's major axis is turned by 45 degrees from the
    untwisted cone's there; the trunk, drawn from its leaf to the node, twisted too, keeps its
    leaf cap where it was (the twist is 0 at the start as drawn); the solid stays exactly G1."""
    trunk_leaf, up_leaf = V(-50, 0, 0), V(30, 25, 12)
    branches = [Part.makeLine(trunk_leaf, O), Part.makeLine(O, up_leaf), Part.makeLine(O, V(25, -30, -15))]
    ellipse = Part.Ellipse(O, 3.0, 2.0).toShape()
    plain, _ = branched_shape(branches, ellipse, tolerance=1e-4, twists=[0, 0, 0])
    solid, _ = branched_shape(branches, ellipse, tolerance=1e-4, twists=[45, 45, 0])
    assert solid.isValid() and not occ_problems(solid)
    assert max(s.angle for s in seams.seam_angles(solid, samples=100) if s.angle < 1.0) < 1e-9
    up = (up_leaf - O).normalize()
    a, b = leaf_axis(plain, up_leaf, up), leaf_axis(solid, up_leaf, up)
    turn = math.degrees(math.atan2(abs(a.cross(b).dot(up)), a.dot(b)))
    assert abs(min(turn, 180 - turn) - 45) < 1e-3, turn
    along = (O - trunk_leaf).normalize()
    a, b = leaf_axis(plain, trunk_leaf, along), leaf_axis(solid, trunk_leaf, along)
    assert abs(a.dot(b)) > 1 - 1e-9
    # the frames are set from the junction (VII.2.2): every section's y axis (the ellipse's minor
    # axis) as close as it can be to the normal of the plane of the tangents, its major axis across it
    dirs = [(O - trunk_leaf).normalize(), up, (V(25, -30, -15) - O).normalize()]
    import numpy as np

    normal = np.linalg.svd(np.array([[v.x, v.y, v.z] for v in dirs]))[2][-1]
    for leaf, along in ((trunk_leaf, dirs[0]), (up_leaf, up), (V(25, -30, -15), dirs[2])):
        major = leaf_axis(plain, leaf, along)
        assert abs(major.dot(V(*normal))) < 1e-2  # (the axis found from 720 points of the cap)
    obj = GenCone.make_branched_cone(branches, ellipse, doc=doc, tolerance=1e-4, twists=[45, [(0, 0), (1, 30)], 0])
    assert obj.Status == "OK" and list(obj.TwistPointCounts) == [0, 2, 0] and list(obj.TwistAngles) == [45, 0, 0]


def test_user_set_limit_distances_are_used_and_checked(doc):
    """LimitDistance (VII.3.2.1.1's first way): the limit sections at the user's distance from
    the node, farther than the automatic rule's; a distance at which two limit sections' spheres
    overlap (closed form for the symmetric Y: d = 2 r / (2 sin 60 deg) = 1.1547 r) is refused,
    naming the node, and the feature keeps its last good shape."""
    auto, _ = branched_shape(star([180, 60, -60]), Part.makeCircle(3.0), tolerance=1e-4)
    obj = GenCone.make_branched_cone(star([180, 60, -60]), Part.makeCircle(3.0), doc=doc, tolerance=1e-4,
                                     limit_distance=12.0)
    assert obj.Status == "OK" and list(obj.LimitDistances) == [12.0]
    assert obj.Shape.isValid() and not occ_problems(obj.Shape)
    assert abs(obj.Shape.Volume - auto.Volume) > 1.0  # another junction
    good = obj.Shape.Volume
    touching = 2 * 3.0 / (2 * math.sin(math.radians(60)))
    obj.LimitDistance = 0.99 * touching
    doc.recompute()
    assert "puts the limit sections of the junction at (0, 0, 0) into each other" in obj.Status
    assert abs(obj.Shape.Volume - good) < 1e-9
    obj.LimitDistance = 1.01 * touching  # the spheres apart: accepted (closer than the automatic rule)
    doc.recompute()
    assert obj.Status == "OK" or "cannot be closed" in obj.Status
    obj.LimitDistance = 100.0
    doc.recompute()
    assert "too long for the junction" in obj.Status


def test_make_branched_cone_leaves_nothing_on_bad_input(doc):
    before = len(doc.Objects)
    with pytest.raises(GenConeError, match="only 10.0 degrees apart"):
        GenCone.make_branched_cone(star([180, 90, 5, -5]), Part.makeCircle(2.0), doc=doc)
    with pytest.raises(GenConeError, match="one section for all branches or one per branch: 3 branches, 2 sections"):
        GenCone.make_branched_cone(star([180, 60, -60]), [Part.makeCircle(2.0), Part.makeCircle(3.0)], doc=doc)
    with pytest.raises(GenConeError, match="one profile for all branches or one per branch: 3 branches, 2 profiles"):
        GenCone.make_branched_cone(star([180, 60, -60]), Part.makeCircle(2.0), profiles=[1.0, 0.5], doc=doc)
    with pytest.raises(GenConeError, match="the twist of branch 2 must be None, a number of degrees or"):
        GenCone.make_branched_cone(star([180, 60, -60]), Part.makeCircle(2.0),
                                   twists=[None, Part.makeLine(O, V(1, 1, 0)), None], doc=doc)
    with pytest.raises(GenConeError, match="the profile of branch 2 must go forward along its branch"):
        GenCone.make_branched_cone(star([180, 60, -60]), Part.makeCircle(2.0),
                                   profiles=[None, [(0, 1), (0.7, 1), (0.5, 0.8), (1, 0.5)], None], doc=doc)
    assert len(doc.Objects) == before


@pytest.mark.parametrize("name", ["y_fitting", "small_tree", "vessel_fork", "y_3d", "plant", "truss_node"])
def test_the_branched_examples(name):
    """The README's branched examples (examples/): built from one sketch each, valid, OCC's check
    clean, smooth off their caps."""
    import importlib

    document = FreeCAD.newDocument(name)
    try:
        obj = importlib.import_module(name).build(document)
        assert obj.Status == "OK" and obj.Shape.isValid() and not occ_problems(obj.Shape)
        found = seams.seam_angles(obj.Shape, samples=100)
        smooth = [s.angle for s in found if s.angle < 1.0]
        creases = [s.angle for s in found if s.angle >= 1.0]
        print("%s: %d junctions, %d faces, smooth seams max %.3g rad, %d creases, volume %.6g" % (
            name, obj.Junctions, len(obj.Shape.Faces), max(smooth), len(creases), obj.Shape.Volume))
        # (a cap meets its cone at a right angle to the cone's normal error, within AngularTolerance,
        # 1e-4; the plant's branches taper, radius slope up to 0.6 / 26 at a twig's end: their caps
        # meet them at pi/2 less the cone's half angle, atan(0.6 / 26) = 0.023)
        slack = {"plant": math.atan(0.6 / 26) + 1e-4}.get(name, 1e-4)
        assert max(smooth) < 1e-9 and all(abs(a - math.pi / 2) < slack for a in creases)
        assert len(creases) == {"plant": 5}.get(name, len(creases))
    finally:
        FreeCAD.closeDocument(document.Name)


def test_the_tangent_junction_is_closed_by_shortening_its_bridges(monkeypatch):
    """Without shortening (BRIDGE_STEPS = 0) the thesis' junction is refused: at full chord length
    the trunk's two bridges cross each other, which the hole's boundary test finds; with it,
    the same tree is the valid solid above."""
    from GenCone.core import branching

    make, radius = TREES["tangent Y (the thesis' junction)"]
    monkeypatch.setattr(branching, "BRIDGE_STEPS", 0)
    with pytest.raises(ValidityError, match="runs into itself.*leave the node tangent"):
        branched_shape(make(), Part.makeCircle(radius), tolerance=1e-4)
    monkeypatch.setattr(branching, "BRIDGE_STEPS", 1)  # 0.8: still crossing
    with pytest.raises(ValidityError, match="runs into itself"):
        branched_shape(make(), Part.makeCircle(radius), tolerance=1e-4)


@pytest.mark.parametrize("kind, count, least", [("planar", 12, 9), ("3d", 8, 6)])
def test_random_trees_are_built_sound_or_refused_clearly(kind, count, least):
    """Cases of benchmarks/fuzz_branching.py: planar (random forks, angles, arcs, radii) and 3D
    (forks about random axes, arcs in random planes, a radius per branch); each is refused with
    a GenConeError or built and found sound by a judge that is not GenCone's (OCC's checks,
    FreeCAD's mesh kernel, OCC's normals); most are built."""
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                                     "benchmarks"))
    import fuzz_branching

    built = 0
    for seed in range(count):
        branches, sections, radius = fuzz_branching.case(kind, seed)
        try:
            solid, _ = branched_shape(branches, sections, tolerance=1e-3)
        except GenConeError:
            continue
        assert fuzz_branching.judge(solid, radius) is None, seed
        built += 1
    assert built >= least


def test_a_3d_tree_with_a_section_per_branch_is_certified_at_every_junction(monkeypatch):
    """bench_branching's 3D binary tree of 31 branches (15 general junctions, sections from
    r = 1 down to 0.3): every hole fill certified to 1e-10 (the identities' coefficients) with its
    corners' curvatures agreeing to 1e-10. SNAP (the cuts moved onto a knot near them) is what
    keeps them there: cut exactly at the extremes, a cut that falls next to a knot leaves a tiny
    span whose collocation costs precision, and one junction's corners disagree by 6e-9."""
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                                    "benchmarks"))
    import bench_branching
    import GenCone.core.branching as branching

    branches, radii = bench_branching.random_3d_tree(4)

    def worst():
        solid, report = branched_shape(branches, [Part.makeCircle(r) for r in radii], tolerance=1e-3)
        assert solid.isValid() and len(report["junctions"]) == 15
        fills = [f for j in report["junctions"].values() for f in j.fills]
        return max(max(f.seams) for f in fills), max(max(f.corner_mismatch) for f in fills)

    certificate, mismatch = worst()
    print("3D tree of 31 branches: fills certified to %.2g, corners agree to %.2g" % (certificate, mismatch))
    assert certificate < 1e-10 and mismatch < 1e-10
    monkeypatch.setattr(branching, "SNAP", 0.0)
    assert worst()[1] > 1e-9


@pytest.mark.parametrize("length, share", [(40.0, 0.5), (3.4, 0.25), (3.0, 0.1), (2.7, 0.1)])
def test_a_crowded_junction_brings_its_limit_sections_closer_within_the_thesis_bounds(length, share):
    """Three sections r = 2 on branches 120 degrees apart: the limit sections' spheres are
    sqrt(3) d apart between centres, so the rule "A times the smaller diameter between them"
    puts them at d = 2 r (1 + A) / sqrt(3). On long branches A = 0.5; on branches too short for
    it (d = 3.46 leaves under 5 % of 3.4 mm) A shrinks to 0.25, then 0.1, and the solid is as
    sound as any."""
    solid, report = branched_shape(star([180, 60, -60], length), Part.makeCircle(2.0), tolerance=1e-4)
    (node, d), = report["limits"].items()
    assert report["limit_shares"][node] == share
    assert abs(d - 2 * 2.0 * (1 + share) / math.sqrt(3)) < 1e-5 * length
    found = seams.seam_angles(solid, samples=100)
    smooth = [s.angle for s in found if s.angle < 1.0]
    print("branches %g mm: A = %g, limit distance %.6g mm, smooth seams max %.3g rad, volume %.6g" % (
        length, share, d, max(smooth), solid.Volume))
    assert solid.isValid() and not occ_problems(solid) and max(smooth) < 1e-9 and solid.Volume > 0


def test_a_junction_too_crowded_at_every_bound_is_refused_naming_it_and_what_to_change():
    with pytest.raises(ValidityError, match=r"the junction of 3 branches at \(0, 0, 0\) is too crowded for its sections: "
                                            r"its limit sections would run into each other on branches this short, even "
                                            r"with its limit sections only 0.1 of the smaller section's diameter apart "
                                            r"\(the thesis' bound A, 0.5 by default\); use smaller sections there \(the "
                                            r"largest reaches 2 mm from its branch\), longer branches \(the shortest, "
                                            r"branch \d \(.*\), is 2.4 mm long\) or wider angles between them"):
        branched_shape(star([180, 60, -60], 2.4), Part.makeCircle(2.0), tolerance=1e-4)


def closed_spline(f, count=24, interpolated=False):
    """A closed B-spline drawn as one periodic curve near the polar curve (x, y) = f(a): the
    sketcher's periodic B-spline by ``count`` control points (cubic, simple uniform knots), or
    with ``interpolated`` FreeCAD's periodic interpolation through ``count`` points of it (which
    leaves a double knot where it closes: C1 there)."""
    import numpy as np

    points = [V(*f(a), 0) for a in np.linspace(0, 2 * math.pi, count, endpoint=False)]
    curve = Part.BSplineCurve()
    if interpolated:
        curve.interpolate(points, PeriodicFlag=True)
    else:
        curve.buildFromPolesMultsKnots(points, [1] * (count + 1), list(range(count + 1)), True, 3)
    return curve.toShape()


def shapes():
    import numpy as np

    def root(x):
        return math.copysign(abs(x) ** 0.5, x)

    squircle = closed_spline(lambda a: (3 * root(math.cos(a)), 3 * root(math.sin(a))))
    bean = closed_spline(lambda a: ((2.5 + 0.6 * np.cos(2 * a)) * np.cos(a), (1.8 - 0.5 * np.cos(a) ** 2) * np.sin(a)))
    trefoil = closed_spline(lambda a: ((2.2 + 0.5 * np.cos(3 * a)) * np.cos(a), (2.2 + 0.5 * np.cos(3 * a)) * np.sin(a)))
    return squircle, bean, trefoil


SHAPED = {
    "planar Y, one bean": (lambda: star([180, 60, -60]), lambda s: s[1]),
    "Y of three shapes": (lambda: star([180, 60, -60]), lambda s: list(s)),
    "4-way cross of four shapes": (lambda: star([180, 90, 0, -90]), lambda s: list(s) + [Part.makeCircle(2.0)]),
    "cube node of six shapes": (lambda: [Part.makeLine(V(-40, 0, 0), O)] + [
        Part.makeLine(O, V(*p)) for p in ((40, 0, 0), (0, 40, 0), (0, -40, 0), (0, 0, 40), (0, 0, -40))],
        lambda s: list(s) + [Part.makeCircle(2.0), s[1], s[2]]),
    # (FreeCAD's interpolated closed spline is approximated at the angular tolerance: 47 faces,
    # and OCC's boolean check takes 20-30 s on them, the reason for an ellipse through 8 points)
    "Y, one interpolated ellipse": (lambda: star([180, 60, -60]), lambda s: closed_spline(
        lambda a: (3 * math.cos(a), 2 * math.sin(a)), count=8, interpolated=True)),
    "Y of two ellipses and a circle": (lambda: star([180, 60, -60]), lambda s: [
        Part.Ellipse(V(0, 0, 0), 3.0, 1.5).toShape(), Part.Ellipse(V(0, 0, 0), 2.5, 2.0).toShape(),
        Part.makeCircle(2.2)]),
}


@pytest.mark.parametrize("name", list(SHAPED))
def test_junctions_of_sections_of_different_shapes(name):
    """Sections drawn as closed splines (periodic B-splines: a squircle, a bean, a trefoil-like
    blob) beside circles: each limit section is cut at its own extremes along the holes' normals,
    whatever its shape, and the junction is as sound as with circles. FreeCAD's interpolated
    closed spline (C1 where it closes) is first interpolated within the tolerance. The bridges
    between arcs of different shapes join them at equal shares of length (VII.3.2.2, the next
    test): their faces are of degree 9 along the section, one face a span (for the volume).
    FreeCAD's mesh kernel judges the meshes at 0.01, 0.004 and 0.0025 mm. OCC 7.6's mesher
    (FreeCAD 0.20) folds none of them; 7.8's (FreeCAD 1.0) folds 1 to 4 pairs of sliver
    triangles at these deflections, each within one of those thin faces (the face meshed alone
    folds too), none at 0.1 and 0.03 mm. A crossing of the surface crosses in a mesh of
    well-shaped triangles too (benchmarks/fuzz_branching.py's judge): the faces of a crossing
    are meshed again with triangles at most 0.2 mm long, and those must not cross."""
    make, sections = SHAPED[name]
    solid, report = branched_shape(make(), sections(shapes()), tolerance=1e-4)
    assert solid.isValid() and not occ_problems(solid)
    # no sliver: a paced arc ending a rounding before a face's end made a face of no width there,
    # which FreeCAD 0.20's BRepCheck passed and 1.0's refuses
    assert min(f.Area for f in solid.Faces) > 1e-6 * solid.Area
    found = seams.seam_angles(solid, samples=100)
    smooth = [s.angle for s in found if s.angle < 1.0]
    gap = seams.gap_of(solid, found)
    meshes = [MeshPart.meshFromShape(Shape=solid, LinearDeflection=d) for d in (0.01, 0.004, 0.0025)]
    exact = flux_volume(solid)
    print("%s: %d faces, smooth seams max %.3g rad, gap %.3g mm, volume %.7f (flux %.7f, mesh %.6f)" % (
        name, len(solid.Faces), max(smooth), gap, solid.Volume, exact, meshes[-1].Volume))
    assert max(smooth) < 1e-9 and gap < 1e-7
    for mesh in meshes:
        faces, crossings = well_shaped_crossings(solid, mesh, near=1e-3, length=0.2)
        assert not crossings and (faces or not mesh.hasSelfIntersections())
    assert abs(meshes[-1].Volume - solid.Volume) < 2e-3 * solid.Volume
    assert abs(solid.Volume - exact) < 1e-6 * exact


def _edge_share(edge, point):
    """The share of ``edge``'s length from its start to its point nearest ``point`` (OCC alone)."""
    curve = edge.Curve
    t = curve.parameter(point)
    t = min(max(t, edge.FirstParameter), edge.LastParameter)
    return curve.length(edge.FirstParameter, t) / curve.length(edge.FirstParameter, edge.LastParameter)


@pytest.mark.parametrize("name, paced", [("Y of three shapes", 3), ("4-way cross of four shapes", 4),
                                         ("cube node of six shapes", 0), ("Y of two ellipses and a circle", 0)])
def test_bridges_join_arcs_of_different_shapes_at_equal_shares_of_length(name, paced):
    """The junction without parametric correspondence (VII.3.2.2): a bridge whose two arcs are
    more than 2 % of their lengths apart at equal parameters (MATCH) walks one of them at the
    other's pace, so that the bridge's curves across (its armature) join points at equal shares
    of the arcs' lengths. Measured with OCC on the built bridge faces: each curve across, at 41
    places along the bridge, from its end on one arc to its end on the other, the share of each
    arc's length (Curve.parameter, Curve.length) at those ends. The crowded cube node cannot
    be closed with paced bridges (they run into each other): it keeps the parametric
    correspondence. Sections GenCone approximates (ellipses, circles) are quintics by arc
    length: their bridges correspond by length without a pace."""
    make, sections = SHAPED[name]
    solid, report = branched_shape(make(), sections(shapes()), tolerance=1e-4)
    (junction,) = report["junctions"].values()
    paces = [p for p in junction.paces if p is not None]
    assert len(paces) == paced
    worst_before = max((p.before for p in paces), default=0.0)
    worst_after = worst_plain = 0.0
    for (degree, knots, poles), pace in zip(junction.bridges, junction.paces):
        order = np.asarray(poles).shape[1]
        k, m = knots_and_mults(knots)
        surface = Part.BSplineSurface()
        surface.buildFromPolesMultsKnots(np.asarray(poles).tolist(), m, [order, order], k, [0.0, 1.0], False, False,
                                         degree, order - 1)
        arcs = [surface.vIso(0.0).toShape(), surface.vIso(1.0).toShape()]  # the bridge's sides on the arcs
        for s in np.linspace(0.0, 1.0, 41):
            ends = [surface.value(float(s), 0.0), surface.value(float(s), 1.0)]
            shares = [_edge_share(arc, p) for arc, p in zip(arcs, ends)]
            if pace is None:
                worst_plain = max(worst_plain, abs(shares[0] - shares[1]))
            else:
                worst_after = max(worst_after, abs(shares[0] - shares[1]))
    print("\n[armature] %s: %d bridges paced, shares of length apart by up to %.3g at equal parameters, %.3g "
          "across the paced bridges as built, %.3g across the others" % (name, len(paces), worst_before, worst_after,
                                                                       worst_plain))
    if paced:
        assert worst_before > 0.04 and worst_after < 0.01
    if "ellipses" in name:
        assert worst_plain < 1e-5


def test_a_face_paced_at_both_its_ends():
    """An H of five shapes: the bar between its two nodes is one straight face from junction to
    junction, whose bridges are walked at a pace at both its ends, so the face holds a paced
    pcurve edge at each (as one end only, the other edge left to the sewing, OCC's check refused
    the solid: BOPAlgo_InvalidCurveOnSurface). Its Shape.Volume is exact to 1e-6 (a flux
    integral on every knot span): each paced bridge as one face put it 2.2e-3 high."""
    edges = [Part.makeLine(O, V(30, 0, 0))] + [Part.makeLine(O, V(-15, y, 0)) for y in (20, -20)] + \
        [Part.makeLine(V(30, 0, 0), V(45, y, 0)) for y in (20, -20)]
    squircle, bean, trefoil = shapes()
    solid, report = branched_shape(edges, [squircle, bean, trefoil, bean, trefoil], tolerance=1e-4)
    bar = [[p for p in j.paces if p is not None] for j in report["junctions"].values()]
    assert all(bar) and solid.isValid() and not occ_problems(solid)
    assert min(f.Area for f in solid.Faces) > 1e-6 * solid.Area
    found = seams.seam_angles(solid, samples=100)
    smooth = [s.angle for s in found if s.angle < 1.0]
    gap = seams.gap_of(solid, found)
    exact = flux_volume(solid)
    print("\n[paced both ends] H: %d faces, smooth seams max %.3g rad, gap %.3g mm, volume %.7f (flux %.7f)"
          % (len(solid.Faces), max(smooth), gap, solid.Volume, exact))
    assert max(smooth) < 1e-9 and gap < 1e-7
    assert abs(solid.Volume - exact) < 1e-6 * exact


def test_the_flux_volume_judge_reads_analytic_solids():
    """The judge of the volumes above (tests/freecad/helpers.py's flux_volume) on solids of known
    volume: a cylinder (planar caps, a periodic face) and a B-spline box-like solid from a
    swept square (a torus of square section, by Pappus)."""
    assert abs(flux_volume(Part.makeCylinder(2.0, 5.0)) - math.pi * 20.0) < 1e-9
    square = Part.makePolygon([V(8, 0, -1), V(10, 0, -1), V(10, 0, 1), V(8, 0, 1), V(8, 0, -1)])
    ring = Part.Face(Part.Wire(square)).revolve(O, V(0, 0, 1), 360)
    assert abs(flux_volume(ring) - 2 * math.pi * 9.0 * 4.0) < 1e-9 * ring.Volume


@pytest.mark.parametrize("name", ["Y of three shapes", "cube node of six shapes"])
def test_bridges_need_their_faces_cut_where_they_are_only_c1(monkeypatch, name):
    """The rule that keeps Shape.Volume exact: bridges cut at every knot where they are only C1
    (occ/branched.py's _bridge_faces), the Y's paced bridges and the cube node's unpaced ones
    between arcs of different knots: within 1e-9. Cut by the face-size rule alone (2 spans a
    face, as for C2 joins), OCC's Gauss rule over their C1 joins is off by more than 1e-8
    (1.7e-7 on the cube node)."""
    import GenCone.occ.branched as branched

    make, sections = SHAPED[name]
    solid, _ = branched_shape(make(), sections(shapes()), tolerance=1e-4)
    exact = flux_volume(solid)
    assert abs(solid.Volume - exact) < 1e-9 * exact
    plain = branched.face_ranges
    monkeypatch.setattr(branched, "face_ranges", lambda surface, along=1, u_joins=False: plain(surface, along))
    loose, _ = branched_shape(make(), sections(shapes()), tolerance=1e-4)
    off = abs(loose.Volume - flux_volume(loose)) / exact
    print("\n[C1 cuts] %s: Shape.Volume %.2g off as cut, %.2g without the cuts" % (
        name, abs(solid.Volume - exact) / exact, off))
    assert off > 1e-8
