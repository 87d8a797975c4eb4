"""The fuzz's judge (fuzz_judge.py) judged: solids built without GenCone's check and guard that
are known to be invalid must be found invalid, known valid ones valid; its triangulation must be
closed and within its deflection; its double-precision test must tell crossing from touching."""

import dataclasses
import importlib
import math

import numpy as np
import pytest

import Part

import fuzz_cases
import fuzz_judge
from GenCone.occ import build_shape, cone_spec
from helpers import EXAMPLES, V, square_wire

R = 10.0  # radius of the arc trajectory of the tube cases


def built(**inputs):
    spec = cone_spec(**inputs)
    shape, _ = build_shape(spec, check=False, guard=False)
    return shape, spec.tolerance


def arc(radius=R, angle=3.0):
    return Part.Edge(Part.ArcOfCircle(Part.Circle(V(0, 0, 0), V(0, 0, 1), radius), 0.0, angle))


def circle(radius):
    return Part.Wire(Part.makeCircle(radius))


def verdict(shape, tolerance=1e-3, settings=fuzz_judge.SETTINGS):
    return fuzz_judge.judge(shape, tolerance, settings)


# -- invalid solids ---------------------------------------------------------------------------

@pytest.mark.parametrize("share", [1.1, 1.005, 1.001])
def test_a_section_past_the_centre_of_curvature_is_invalid(share):
    """A circle of radius r > R swept along an arc of radius R folds through itself near the
    axis (the inner side of the section goes past the centre of curvature, by 10 um at 1.001 R):
    a fold inside one face, which OCC's boolean check does not look for."""
    v = verdict(*built(trajectory=arc(), section=circle(share * R)))
    assert v.outcome == "invalid" and v.test == "mesh", v


def test_a_helix_whose_turns_are_closer_than_the_section_is_invalid():
    """Turns 4 mm apart, a section 6 mm across: each turn runs into the next. The mesh finds
    it first; OCC's boolean check would too."""
    helix = Part.makeHelix(4.0, 12.0, 10.0).Edges[0]
    v = verdict(*built(trajectory=helix, section=circle(3.0)))
    assert v.outcome == "invalid" and v.test == "mesh", v


def test_a_profile_crossing_itself_is_invalid():
    """The profile's fourth segment, going back down at x = 0.4, crosses its first at y = 1."""
    line = Part.makeLine(V(0, 0, 0), V(0, 0, 60))
    v = verdict(*built(trajectory=line, section=circle(5.0),
                       profile=[(0, 1.0), (0.6, 1.0), (0.6, 1.5), (0.4, 1.5), (0.4, 0.8), (1.0, 0.8)]))
    assert v.outcome == "invalid" and v.test == "mesh", v


def test_an_inside_out_solid_is_invalid():
    """BRepCheck accepts a reversed solid; its volume is negative."""
    shape, tolerance = built(trajectory=arc(), section=circle(0.5 * R))
    v = verdict(shape.reversed(), tolerance)
    assert shape.reversed().isValid() and v.outcome == "invalid" and v.test == "inside-out", v


def test_the_volume_test_can_fail():
    """With no slack at all the chords' volume cannot match the solid's: the comparison runs."""
    shape, tolerance = built(trajectory=arc(), section=circle(0.5 * R))
    strict = dataclasses.replace(fuzz_judge.SETTINGS, volume_slack=0.0)
    v = verdict(shape, tolerance, strict)
    assert v.outcome == "invalid" and v.test == "mesh-volume", v


# -- valid solids -----------------------------------------------------------------------------

@pytest.mark.parametrize("share", [0.9, 0.99, 0.999])
def test_a_section_short_of_the_centre_of_curvature_is_valid(share):
    """Down to a neck 10 um wide (0.999 R), where FreeCAD's kernel sees crossings its float
    triangles do not have in double precision."""
    v = verdict(*built(trajectory=arc(), section=circle(share * R)))
    assert v.outcome == "valid", v


def test_a_mitred_polygon_along_a_polyline_is_valid():
    """Twelve lateral faces meeting on mitred and convex edges, none crossing its neighbours."""
    polyline = Part.makePolygon([V(0, 0, 0), V(40, 0, 0), V(40, 30, 10), V(0, 50, 30)])
    shape, tolerance = built(trajectory=polyline, section=square_wire(3.0))
    assert len(shape.Faces) >= 12
    v = verdict(shape, tolerance)
    assert v.outcome == "valid", v


@pytest.mark.parametrize("section", ["circle", "square"])
def test_a_cone_closing_to_a_point_is_valid(section):
    wire = circle(4.0) if section == "circle" else square_wire(3.0)
    v = verdict(*built(trajectory=arc(20.0, 2.0), section=wire, profile=[(0, 1.0), (1.0, 0.0)], twist=90))
    assert v.outcome == "valid", v


@pytest.mark.parametrize("name", EXAMPLES)
def test_the_examples_are_valid(doc, name):
    cone = importlib.import_module(name).build(doc)
    tolerance = cone.Tolerance.Value if cone.Tolerance.Value > 0 else 1e-3
    v = verdict(cone.Shape, tolerance)
    assert v.outcome == "valid", v


def test_occ_s_false_face_self_intersection_at_an_apex_is_left_to_the_mesh():
    """Fuzz case 73, a star closing to a point along a helix: OCC's boolean check found two ruled
    faces running into themselves where they reach the apex (on the code of this judge's first
    runs); the mesh, at the deflection and half of it, finds no crossing (nor at a sixteenth)."""
    v = fuzz_cases.classify(fuzz_cases.case(73)[1])[2]
    assert v.outcome in ("valid", "valid-by-mesh"), v
    if v.outcome == "valid-by-mesh":
        assert v.test == "occ-self-intersection", v


def test_a_face_occ_finds_running_into_itself_is_left_to_the_mesh(monkeypatch):
    shape, tolerance = built(trajectory=arc(), section=circle(0.5 * R))
    first = shape.Faces[0]
    monkeypatch.setattr(fuzz_judge, "_occ_problems", lambda s: ["Error in Face: BOPAlgo SelfIntersect"]
                        if s.ShapeType == "Solid" or s.isSame(first) else [])
    v = verdict(shape, tolerance)
    assert v.outcome == "valid-by-mesh" and v.test == "occ-self-intersection" and "face 1 " in v.reason, v


def test_occ_giving_up_is_left_to_the_mesh(monkeypatch):
    shape, tolerance = built(trajectory=arc(), section=circle(0.5 * R))
    monkeypatch.setattr(fuzz_judge, "_occ_problems", lambda s: ["gave up"])
    v = verdict(shape, tolerance)
    assert v.outcome == "valid-by-mesh" and v.test == "occ-gave-up", v


def _occ_failing(solid_and):
    """A stand-in for OCC's boolean check: the solid and the shapes ``solid_and`` accepts fail it
    with faces running into themselves."""
    def problems(s):
        return ["Error in Face: BOPAlgo SelfIntersect"] if s.ShapeType == "Solid" or solid_and(s) else []
    return problems


def test_occ_finding_faces_running_into_each_other_is_invalid(monkeypatch):
    """Every face and every pair passes: OCC's word against the mesh's, and OCC's counts."""
    shape, tolerance = built(trajectory=arc(), section=circle(0.5 * R))
    monkeypatch.setattr(fuzz_judge, "_occ_problems", _occ_failing(lambda s: False))
    v = verdict(shape, tolerance)
    assert v.outcome == "invalid" and v.test == "occ", v


def test_two_faces_occ_finds_running_into_each_other_on_their_edge_are_left_to_the_mesh(monkeypatch):
    """The lateral face and a cap fail together (and so every compound holding both); OCC's
    section of the two is their common edge."""
    shape, tolerance = built(trajectory=arc(), section=circle(0.5 * R))
    lateral, cap = shape.Faces[0], shape.Faces[1]
    together = lambda s: s.ShapeType == "Compound" and {lateral.hashCode(), cap.hashCode()} <= {f.hashCode()
                                                                                                for f in s.Faces}
    monkeypatch.setattr(fuzz_judge, "_occ_problems", _occ_failing(together))
    v = verdict(shape, tolerance)
    assert v.outcome == "valid-by-mesh" and v.test == "occ-self-intersection" and "faces 1 and 2" in v.reason, v
    monkeypatch.setattr(fuzz_judge, "_meet_only_on_what_they_share", lambda a, b: False)
    v = verdict(shape, tolerance)
    assert v.outcome == "invalid" and v.test == "occ", v


def test_occ_s_false_pair_self_intersection_on_a_common_edge_is_explained():
    """Fuzz case 217, a star along a polyline: OCC's boolean check finds faces 1 and 19 running
    into each other (each passes alone) where OCC's section of the two is their common edge to
    5e-16 mm. The judge's whole verdict on it (valid-by-mesh) takes 20-40 s, most of it OCC's
    pair checks: the fuzz runs that; the test takes the pair the scan finds. Whether OCC reports
    the pair depends on its version (7.8, FreeCAD 1.0, does not) and on the faces' exact
    sampling; that they meet only on their common edge does not."""
    shape, _ = built(**fuzz_cases.case(217)[1], angular_tolerance=1.0)  # sampled as when the case was found
    a, b = shape.Faces[0], shape.Faces[18]
    assert fuzz_judge._occ_problems(a) == [] and fuzz_judge._occ_problems(b) == []
    assert fuzz_judge._occ_problems(Part.Compound([a, b])) in ([], ["Error in Face: BOPAlgo SelfIntersect"])
    assert fuzz_judge._meet_only_on_what_they_share(a, b)


# -- the triangulation and the crossing test --------------------------------------------------

def _shapes():
    yield "tube", built(trajectory=arc(), section=circle(0.5 * R))[0]
    yield "mitred", built(trajectory=Part.makePolygon([V(0, 0, 0), V(40, 0, 0), V(40, 30, 10)]),
                          section=square_wire(3.0))[0]
    yield "apex", built(trajectory=arc(20.0, 2.0), section=circle(4.0), profile=[(0, 1.0), (1.0, 0.0)])[0]
    yield "box", Part.makeBox(10, 20, 30)
    yield "sphere", Part.makeSphere(5.0)


def _distance_to_faces(shape, point):
    """The distance from ``point`` to the nearest face, by projection on each face's surface
    where the foot is inside the face's parameter range (BRepExtrema's distToShape of the whole
    shape missed by 2e-4 mm 0.1 mm from an apex, where the faces' parameters degenerate), a
    planar face (trimmed by its wire) by distToShape on the face; else distToShape."""
    best = math.inf
    for face in shape.Faces:
        if isinstance(face.Surface, Part.Plane):  # trimmed by its wire: BRepExtrema on the face
            best = min(best, face.distToShape(Part.Vertex(point))[0])
            continue
        u, v = face.Surface.parameter(point)
        u0, u1, v0, v1 = face.ParameterRange
        slack_u, slack_v = 1e-9 * max(1.0, u1 - u0), 1e-9 * max(1.0, v1 - v0)
        if u0 - slack_u <= u <= u1 + slack_u and v0 - slack_v <= v <= v1 + slack_v:
            best = min(best, face.Surface.value(u, v).distanceToPoint(point))
    return best if best < math.inf else shape.distToShape(Part.Vertex(point))[0]


@pytest.mark.parametrize("name,shape", list(_shapes()), ids=[n for n, _ in _shapes()])
def test_the_triangulation_is_closed_and_within_its_deflection(name, shape):
    d = fuzz_judge.deflection(shape, 1e-3)
    tri = fuzz_judge.triangulate(shape, d)
    mesh = fuzz_judge.kernel_mesh(tri)
    assert mesh.isSolid() and not mesh.hasNonManifolds() and mesh.countNonUniformOrientedFacets() == 0
    assert not tri.open_edges and tri.mismatch <= 1e-9
    assert tri.deviation <= fuzz_judge.SETTINGS.refine_above * d
    # the vertices lie on the faces and the volume is the solid's, within what the chords explain
    sample = tri.points[:: max(1, len(tri.points) // 200)]
    assert max(_distance_to_faces(shape, V(*p)) for p in sample) <= 1e-6
    assert abs(fuzz_judge.signed_volume(tri) - shape.Volume) <= tri.deviation * shape.Area


def test_the_tube_s_mesh_volume_is_pappus():
    """A circle of radius r swept 3 rad along radius R: pi r^2 * 3 R."""
    r = 0.5 * R
    shape, _ = built(trajectory=arc(), section=circle(r))
    tri = fuzz_judge.triangulate(shape, fuzz_judge.deflection(shape, 1e-3))
    exact = math.pi * r * r * 3.0 * R
    assert abs(fuzz_judge.signed_volume(tri) - exact) <= tri.deviation * shape.Area


def test_crossing_pairs_in_double_precision():
    points = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0],  # a triangle in z = 0
                       [0.5, 0.5, -1], [0.5, 0.5, 1], [1.5, 1.5, 1],  # through it
                       [0.5, 0.5, 0], [0.5, 0.5, 1], [1.5, 1.5, 1],  # touching it at a vertex
                       [0.2, 0.2, 0], [1.0, 0.2, 0], [0.2, 1.0, 0],  # inside it, coplanar
                       [5, 5, -1], [5, 5, 1], [6, 6, 1]], dtype=float)  # beside it
    tris = np.arange(15).reshape(5, 3)
    first, second = np.zeros(4, dtype=int), np.arange(1, 5)
    assert list(fuzz_judge._crossing_pairs(points, tris, first, second)) == [True, False, False, False]


# -- independence ------------------------------------------------------------------------------

def test_the_judge_imports_nothing_of_gencone():
    """A judge shares no code with what it judges: no import of GenCone anywhere in its source
    (functions included), and a fresh interpreter that imports it and judges a box has loaded
    no GenCone module, GenCone.core.validity and GenCone.occ.guard among them."""
    import ast
    import os
    import subprocess
    import sys

    source = open(fuzz_judge.__file__).read()
    imported = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            imported.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            imported.add("." * node.level + (node.module or ""))
    assert imported and not any(name.startswith(("GenCone", ".")) for name in imported), imported
    assert "__import__" not in source and "importlib" not in source

    here = os.path.dirname(os.path.abspath(__file__))
    script = "\n".join([
        "import sys",
        "sys.path.append('/usr/lib/freecad-python3/lib'); sys.path.append('/usr/lib/freecad/lib')",
        "import FreeCAD, Part",
        "sys.path.insert(0, %r)" % here,
        "import fuzz_judge",
        "v = fuzz_judge.judge(Part.makeBox(10, 20, 30))",
        "print(v.outcome, sorted(m for m in sys.modules if m.split('.')[0] == 'GenCone'))",
    ])
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "valid []", out.stdout
