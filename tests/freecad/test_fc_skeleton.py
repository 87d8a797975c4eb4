"""Skeleton graph files as branched cones (GenCone.import_skeleton, and FreeCAD's importer): a
57-node tree written by the test, its junctions and leaves, judged with OCC alone (seams,
gaps, validity, the boolean check) and FreeCAD's Mesh kernel (volume)."""

import math
import os

import FreeCAD
import MeshPart
import Part
import pytest

import GenCone
import seams
from GenCone.core.skeleton import SkeletonError

V = FreeCAD.Vector


def tree_file(path):
    """A tree of 7 branches, 9 nodes each (57 nodes, 3 junctions), bending gently in 3D, the
    radius shrinking from 3 at the root to 1 at the leaves."""
    nodes, edges, radii = [], [], []

    def branch(start, direction, length, r0, r1, bend, parent=None, last_zero=False):
        first = len(nodes)
        d = [c / math.sqrt(sum(x * x for x in direction)) for c in direction]
        for k in range(9):
            t = k / 8.0
            if parent is not None and k == 0:
                continue
            wobble = bend * math.sin(math.pi * t)
            nodes.append((start[0] + d[0] * length * t + wobble * 0.3, start[1] + d[1] * length * t + wobble,
                          start[2] + d[2] * length * t))
            radii.append(0.0 if last_zero and k == 8 else r0 + (r1 - r0) * t)
            index = len(nodes) - 1
            edges.append((parent if k == 1 and parent is not None else index - 1, index) if k > 0 else None)
        edges[:] = [e for e in edges if e is not None]
        return len(nodes) - 1, nodes[-1]

    top, at = branch((0, 0, 0), (0, 0, 1), 60.0, 3.0, 2.0, 2.0)
    ends = []
    for sx in (1, -1):
        tip, where = branch(at, (sx * 0.6, 0.1 * sx, 1.0), 45.0, 2.0, 1.5, 1.5, parent=top)
        ends.append((tip, where, sx))
    for tip, where, sx in ends:
        for k, sy in enumerate((1, -1)):
            branch(where, (sx * 0.5, sy * 0.55, 1.0), 35.0, 1.5, 1.0, 1.0, parent=tip)
    with open(path, "w") as f:
        f.write("# a tree for GenCone's tests: %d nodes\nnodes\n" % len(nodes))
        for x, y, z in nodes:
            f.write("%.9f %.9f %.9f\n" % (x, y, z))
        f.write("edges\n")
        for i, j in edges:
            f.write("%d %d\n" % (i, j))
        f.write("radii\n")
        for r in radii:
            f.write("%.9f\n" % r)
    return len(nodes), len(edges)


def test_a_57_node_skeleton_is_one_valid_g1_solid(tmp_path, doc):
    path = str(tmp_path / "tree.skel")
    count, edge_count = tree_file(path)
    assert count == 57 and edge_count == count - 1
    import time

    start = time.perf_counter()
    tree = GenCone.import_skeleton(path, doc=doc)
    seconds = time.perf_counter() - start
    shape = tree.Shape
    assert tree.Status == "OK" and tree.Junctions == 3
    assert shape.ShapeType == "Solid" and shape.isValid() and shape.isClosed()
    shape.check(True)  # OCC's boolean check raises on a defect
    found = seams.seam_angles(shape, samples=100)
    smooth = [s for s in found if s.angle < 0.5]
    creases = [s for s in found if s.angle >= 0.5]
    gap = seams.gap_of(shape, found)
    mesh = MeshPart.meshFromShape(Shape=shape, LinearDeflection=0.005)
    print("\n[skeleton] %.2f s: %d nodes, %d branches, %d junctions: %d seams, smooth max %.3g rad, %d cap creases; max gap "
          "%.3g mm; valid, OCC check clean; volume %.4f (mesh %.4f)" % (
              seconds, count, len(tree.Branches), tree.Junctions, len(found), max(s.angle for s in smooth), len(creases),
              gap, shape.Volume, mesh.Volume))
    assert max(s.angle for s in smooth) < 1e-6
    assert len(creases) == 5  # the root's cap and the four leaves'
    assert gap < 1e-6
    assert shape.Volume == pytest.approx(mesh.Volume, rel=2e-3)
    assert not mesh.hasSelfIntersections()
    # a node's radius is the section's there: the root's cap is a circle of radius 3
    root_cap = [f for f in shape.Faces if f.Surface.TypeId == "Part::GeomPlane" and abs(f.CenterOfMass.z) < 1e-6]
    assert len(root_cap) == 1 and root_cap[0].Area == pytest.approx(math.pi * 9, rel=1e-5)


def test_freecads_importer_opens_and_inserts_a_skeleton(tmp_path):
    path = str(tmp_path / "y.skel")
    with open(path, "w") as f:
        # a Y whose left leaf ends in a point (radius 0)
        f.write("nodes\n0 0 0\n0 0 20\n0 0 40\n12 0 56\n-12 0 56\nedges\n0 1\n1 2\n2 3\n2 4\nradii\n3\n2.6\n2.2\n1.5\n0\n")
    import GenCone.importer as importer

    opened = importer.open(path)
    try:
        trees = [o for o in opened.Objects if getattr(getattr(o, "Proxy", None), "Type", "") == "BranchedCone"]
        assert len(trees) == 1 and trees[0].Status == "OK" and trees[0].Shape.isValid()
        assert trees[0].Junctions == 1 and trees[0].Shape.ShapeType == "Solid"
        trees[0].Shape.check(True)
        caps = [f for f in trees[0].Shape.Faces if f.Surface.TypeId == "Part::GeomPlane"]
        assert len(caps) == 2  # the root and the right leaf; the left one is a point
        assert min((v.Point - V(-12, 0, 56)).Length for v in trees[0].Shape.Vertexes) < 1e-6
    finally:
        FreeCAD.closeDocument(opened.Name)
    target = FreeCAD.newDocument("SkeletonTarget")
    try:
        importer.insert(path, target.Name)
        assert len([o for o in target.Objects if getattr(getattr(o, "Proxy", None), "Type", "") == "BranchedCone"]) == 1
    finally:
        FreeCAD.closeDocument(target.Name)


def test_a_bad_skeleton_names_its_line_and_adds_nothing(tmp_path, doc):
    path = str(tmp_path / "bad.skel")
    with open(path, "w") as f:
        f.write("nodes\n0 0 0\n0 0 20\n0 5 30\nedges\n0 1\n1 2\n2 0\nradii\n1\n1\n1\n")
    before = len(doc.Objects)
    with pytest.raises(SkeletonError, match="line 8: edge 2 0 closes a cycle"):
        GenCone.import_skeleton(path, doc=doc)
    assert len(doc.Objects) == before


def test_freecad_registers_the_skeleton_file_type_from_the_installed_addon(tmp_path):
    """Installed as users install it (a Mod folder linking this checkout), FreeCAD's start-up
    runs Init.py and offers GenCone's importer for .skel files (File > Open, File > Import)."""
    import subprocess

    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    mod = tmp_path / "home" / ".local" / "share" / "FreeCAD" / "Mod"
    mod.mkdir(parents=True)
    (mod / "GenCone").symlink_to(root)
    code = "import FreeCAD; print('TYPES', FreeCAD.getImportType('skel'), FreeCAD.getImportType('skeleton'))"
    env = dict(os.environ, HOME=str(tmp_path / "home"))
    out = subprocess.run(["freecadcmd", "-c", code], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                         env=env, timeout=240).stdout
    line = [l for l in out.splitlines() if "TYPES" in l]
    assert line and line[0].count("GenCone.importer") == 2, out[-2000:]


def test_a_node_of_four_branches_is_one_junction(tmp_path, doc):
    """A trunk that splits into three at one node (valence 4): one junction whose four holes are
    the faces of the hull of the four directions, every seam off the caps G1."""
    path = str(tmp_path / "cross.skel")
    with open(path, "w") as f:
        f.write("nodes\n0 0 0\n0 0 20\n15 0 30\n-15 0 30\n0 15 30\nedges\n0 1\n1 2\n1 3\n1 4\nradii\n2\n2\n1.5\n1.5\n1.5\n")
    tree = GenCone.import_skeleton(path, doc=doc)
    assert tree.Status == "OK" and tree.Junctions == 1 and tree.Shape.isValid()
    found = seams.seam_angles(tree.Shape, samples=100)
    smooth = [s.angle for s in found if s.angle < 1.0]
    print("4-valent skeleton node: %d faces, smooth seams max %.3g rad, gap %.3g mm, volume %.6g" % (
        len(tree.Shape.Faces), max(smooth), seams.gap_of(tree.Shape, found), tree.Shape.Volume))
    assert max(smooth) < 1e-9 and seams.gap_of(tree.Shape, found) < 1e-7
    assert sum(s.angle >= 1.0 for s in found) == 4  # the leaves' caps


def test_radii_changing_linearly_along_a_branch_make_one_straight_law(tmp_path, doc):
    """Evenly spaced nodes on a line with radii 3, 2.5, 2: the trunk's profile is the two-point
    law (0, 3) -> (1, 2), not a cubic through three points; the other branches keep one radius
    (a scale)."""
    path = str(tmp_path / "taper.skel")
    with open(path, "w") as f:
        f.write("nodes\n0 0 0\n0 0 20\n0 0 40\n12 0 56\n-12 0 56\nedges\n0 1\n1 2\n2 3\n2 4\nradii\n3\n2.5\n2\n2\n2\n")
    tree = GenCone.import_skeleton(path, doc=doc)
    assert tree.Status == "OK"
    counts = list(tree.ProfilePointCounts)
    points = [(v.x, v.y) for v in tree.ProfilePoints]
    trunk = [k for k, (base, _) in enumerate(tree.Branches) if "nodes 0-2" in base.Label or "nodes 2-0" in base.Label]
    assert len(trunk) == 1 and counts[trunk[0]] == 2
    start = sum(counts[:trunk[0]])
    assert sorted(points[start:start + 2]) == [(0.0, 3.0), (1.0, 2.0)]
