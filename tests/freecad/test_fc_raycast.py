"""GenCone.intersect_ray on document objects, judged by OCC: the same line's common part with
the built solid (Part's boolean of a line segment and the solid), whose ends are where the line
crosses GenCone's B-spline faces, within the cone's Tolerance of the exact cone."""

import math

import FreeCAD
import numpy as np
import Part
import pytest

import GenCone
from GenCone.core.errors import InputError
from helpers import wave, wavy_ring

V = FreeCAD.Vector


def occ_hits(shape, origin, direction, reach=400.0):
    """Distances along the ray where it enters or leaves the solid, by OCC's boolean."""
    segment = Part.makeLine(V(*origin), V(*(origin + reach * direction)))
    common = shape.common(segment)
    out = []
    for edge in common.Edges:
        for vertex in edge.Vertexes:
            out.append(float(np.dot(np.array(vertex.Point) - origin, direction)))
    out = sorted(t for t in out if t > 1e-9 and t < reach - 1e-9)  # (the segment's own ends: an origin inside)
    merged = []
    for t in out:  # the end of one piece is the start of the next where a ray only touches
        if merged and abs(t - merged[-1]) < 1e-7:
            merged.pop()
        else:
            merged.append(t)
    return merged


@pytest.mark.parametrize("case", ["round tube", "profiled twisted ellipse", "morph of a circle into a square",
                                  "3D section with a third profile"])
def test_hits_agree_with_occs_intersection_of_the_built_solid(doc, case):
    spine = doc.addObject("Part::Feature", "Spine")
    spine.Shape = wave()
    if case == "round tube":
        cone = GenCone.make_cone(spine, Part.makeCircle(2.5), doc=doc, tolerance=1e-4)
    elif case == "morph of a circle into a square":
        square = Part.makePolygon([V(-2, -2, 0), V(2, -2, 0), V(2, 2, 0), V(-2, 2, 0), V(-2, -2, 0)])
        cone = GenCone.make_cone(spine, Part.makeCircle(2.5), sections=[(1.0, square)], doc=doc, tolerance=1e-4)
    elif case == "3D section with a third profile":
        cone = GenCone.make_cone(spine, wavy_ring(3.0), profile3=[(0, 1.0), (1, 0.4)], doc=doc, tolerance=1e-4)
    else:
        ellipse = Part.Ellipse(V(0, 0, 0), 3.0, 1.8).toShape()
        cone = GenCone.make_cone(spine, ellipse, profile=[(0, 1.0), (0.5, 1.4), (1, 0.8)], twist=90.0, doc=doc,
                                 tolerance=1e-4)
    assert cone.Status == "OK"
    rng = np.random.default_rng(7)
    edge = spine.Shape.Edges[0]
    origins, directions = [], []
    for k in range(24):
        aim = np.array(edge.valueAt(edge.FirstParameter + rng.uniform(0.05, 0.95) * (edge.LastParameter - edge.FirstParameter)))
        aim += rng.normal(size=3) * 1.5
        start = aim + 40.0 * rng.normal(size=3) / 1.7
        d = aim - start
        origins.append(V(*start))
        directions.append(V(*(d / np.linalg.norm(d))))
    found = GenCone.intersect_ray(cone, origins, directions)
    compared, worst, total = 0, 0.0, 0
    for o, d, hits in zip(origins, directions, found):
        o, d = np.array(o), np.array(d)
        occ = occ_hits(cone.Shape, o, d)
        total += len(hits)
        assert len(hits) == len(occ), (case, [h[0] for h in hits], occ)
        for (t, point), s in zip(hits, occ):
            assert abs(np.dot(np.array(point) - o, d) - t) < 1e-9  # the point is at its distance
            worst = max(worst, abs(t - s))
        compared += 1
    # a hit at an angle to the surface moves along the ray by the distance error over its sine
    assert total > 24 and worst < 1e-3, (total, worst)
    print("%s: %d hits of %d rays, largest difference to OCC on the built solid %.2g mm" % (case, total, compared, worst))


def test_one_ray_gives_a_sorted_list_of_distances_and_points(doc):
    spine = doc.addObject("Part::Feature", "Spine")
    spine.Shape = Part.makeLine(V(0, 0, 0), V(0, 0, 10))
    cone = GenCone.make_cone(spine, Part.makeCircle(2.0), doc=doc)
    hits = GenCone.intersect_ray(cone, V(-10, 0, 5), V(1, 0, 0))
    assert [round(t, 12) for t, _ in hits] == [8.0, 12.0]
    assert (hits[0][1] - V(-2, 0, 5)).Length < 1e-12 and (hits[1][1] - V(2, 0, 5)).Length < 1e-12
    assert GenCone.intersect_ray(cone, (-10, 0, 5), (-1, 0, 0)) == []  # it points away
    assert GenCone.intersect_ray(cone, [], []) == []
    batch = GenCone.intersect_ray(cone, [(-10, 0, 5), V(0, -10, 2)], [(1, 0, 0), V(0, 1, 0)])
    assert [[round(t, 12) for t, _ in hits] for hits in batch] == [[8.0, 12.0], [8.0, 12.0]]
    with pytest.raises(InputError, match="takes a GeneralizedCone or a BranchedCone object, not Spine"):
        GenCone.intersect_ray(spine, V(0, 0, 0), V(1, 0, 0))
    with pytest.raises(InputError, match="zero or non-finite direction"):
        GenCone.intersect_ray(cone, V(0, 0, 0), V(0, 0, 0))


def test_the_exact_view_renders_headless_from_a_given_camera_and_asks_for_one_without_a_view(doc, tmp_path):
    from GenCone.core.render import Camera

    spine = doc.addObject("Part::Feature", "Spine")
    spine.Shape = Part.makeLine(V(0, 0, 0), V(0, 0, 10))
    cone = GenCone.make_cone(spine, Part.makeCircle(2.0), doc=doc)
    camera = Camera((0, 30, 5), (0, -1, 0), (0, 0, 1), True, 20.0, (60, 40))
    path = GenCone.render_exact_view([cone], path=str(tmp_path / "view.png"), camera=camera)
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[16:24] == (60).to_bytes(4, "big") + (40).to_bytes(4, "big")
    with pytest.raises(InputError, match="no 3D view to take the camera from"):
        GenCone.render_exact_view([cone], path=str(tmp_path / "other.png"))


@pytest.mark.parametrize("case", ["planar Y", "tripod"])
def test_rays_meet_a_branched_cone_as_occ_meets_its_solid(doc, case):
    """A BranchedCone's exact surface for rays is its branches' exact cones (without the caps
    its junctions replace) and its junctions' patches (bridges, hole fills or planar holes, the
    faces themselves): the hits agree with OCC's boolean of the line and the built solid in
    number and to within the cones' Tolerance (over the slant), and the normals point out of
    the solid (entering hits against the ray, leaving ones along it)."""
    O = V(0, 0, 0)
    if case == "planar Y":
        pieces = [Part.makeLine(V(-40, 0, 0), O)] + [Part.makeLine(O, V(40 * math.cos(a), 40 * math.sin(a), 0))
                                                      for a in (math.pi / 3, -math.pi / 3)]
    else:
        pieces = [Part.makeLine(V(0, 0, 30), O)] + [Part.makeLine(O, V(25 * math.cos(a), 25 * math.sin(a), -12))
                                                    for a in (0.3, 2.4, 4.4)]
    features = []
    for k, shape in enumerate(pieces):
        feature = doc.addObject("Part::Feature", "Branch%d" % k)
        feature.Shape = shape
        features.append(feature)
    tree = GenCone.make_branched_cone(features, Part.makeCircle(2.0), doc=doc, tolerance=1e-4)
    assert tree.Status == "OK"
    rng = np.random.default_rng(3)
    origins, directions = [], []
    while len(origins) < 40:
        aim = rng.normal(size=3) * 3.0
        start = aim + 60 * rng.normal(size=3) / 1.7
        if tree.Shape.isInside(V(*start), 1e-6, True):
            continue  # (the normals' test below starts outside)
        d = (aim - start) / np.linalg.norm(aim - start)
        origins.append(V(*start))
        directions.append(V(*d))
    found = GenCone.intersect_ray(tree, origins, directions)
    from GenCone.make import ray_target

    normals = ray_target(tree).intersect([tuple(o) for o in origins], [tuple(d) for d in directions])
    worst, total, junction = 0.0, 0, int(np.sum(normals.edge <= -3))
    for k, (o, d, hits) in enumerate(zip(origins, directions, found)):
        o, d = np.array(o), np.array(d)
        occ = occ_hits(tree.Shape, o, d)
        assert len(hits) == len(occ), (case, k, [h[0] for h in hits], occ)
        for (t, point), s in zip(hits, occ):
            worst = max(worst, abs(t - s))
        at = np.flatnonzero(normals.ray == k)
        for i, j in enumerate(at):
            assert (normals.normal[j] @ d < 0) == (i % 2 == 0), (case, k, i, normals.edge[j])
        total += len(hits)
    print("%s: %d hits (%d on the junction's patches), largest difference to OCC %.2g mm" % (case, total, junction, worst))
    assert total > 30 and junction > 10 and worst < 1e-3


def test_the_exact_view_draws_a_branched_cone(doc, tmp_path):
    from GenCone.core.render import Camera

    O = V(0, 0, 0)
    features = []
    for k, shape in enumerate([Part.makeLine(V(-30, 0, 0), O), Part.makeLine(O, V(20, 20, 0)),
                               Part.makeLine(O, V(20, -20, 0))]):
        feature = doc.addObject("Part::Feature", "Leg%d" % k)
        feature.Shape = shape
        features.append(feature)
    tree = GenCone.make_branched_cone(features, Part.makeCircle(2.0), doc=doc)
    camera = Camera((0, 0, 100), (0, 0, -1), (0, 1, 0), True, 60.0, (90, 90))
    path = GenCone.render_exact_view([tree], path=str(tmp_path / "tree.png"), camera=camera)
    from GenCone.core.render import render

    image, depth = render([ray_target_of(tree)], camera)
    covered = float(np.mean(np.isfinite(depth)))
    # the tree seen from above: three tubes 4 mm wide, 30 + 2 x 28 mm long, in a 60 mm square
    assert 0.05 < covered < 0.2, covered
    # the node itself (the junction's patches) in the middle, its top 2 mm above the branches' plane
    assert abs(depth[45, 45] - 98.0) < 0.05, depth[45, 45]
    with open(path, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"


def ray_target_of(obj):
    from GenCone.make import ray_target

    return ray_target(obj)
