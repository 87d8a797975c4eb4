"""The tree of a branched trajectory (GenCone.core.tree): nodes, branches, kinds and errors."""

import math

import numpy as np
import pytest

from GenCone.core.bspline import Nurbs
from GenCone.core.errors import TrajectoryError
from GenCone.core.path import nurbs_line
from GenCone.core.tree import branch_tree


def arc(center, e1, e2, radius, angle):
    """The exact circular arc (rational quadratic, angle < pi) from center + radius e1 turning
    towards e2 (unit, perpendicular)."""
    c, e1, e2 = (np.asarray(v, float) for v in (center, e1, e2))
    half = angle / 2
    poles = [c + radius * e1, c + radius / math.cos(half) * (math.cos(half) * e1 + math.sin(half) * e2),
             c + radius * (math.cos(angle) * e1 + math.sin(angle) * e2)]
    return Nurbs(2, [0, 0, 0, 1, 1, 1], np.array(poles), np.array([1.0, math.cos(half), 1.0]))


def direction(degrees):
    a = math.radians(degrees)
    return np.array([math.cos(a), math.sin(a), 0.0])


def star(angles, length=50.0, centre=(0.0, 0.0, 0.0)):
    """Straight pieces from centre out along the directions at these angles (degrees, in XY)."""
    c = np.asarray(centre, float)
    return [nurbs_line(c, c + length * direction(a)) for a in angles]


def start_and_end(curve, backwards):
    lo, hi = curve.domain
    p = curve.evaluate(np.array([lo, hi]))[0]
    return (p[1], p[0]) if backwards else (p[0], p[1])


def branch_points(tree, pieces, b):
    """The branch's start and end points, walking its pieces in its direction; asserts that
    consecutive pieces meet."""
    br = tree.branches[b]
    points = [start_and_end(pieces[p], r) for p, r in zip(br.pieces, br.reversed)]
    for (_, end), (start, _) in zip(points[:-1], points[1:]):
        assert np.linalg.norm(end - start) < 1e-9
    return points[0][0], points[-1][1]


def check_oriented(tree, pieces):
    """Every branch runs from its start node to its end node, away from the root (parents first)."""
    reached = {tree.root}
    for b in tree.order:
        start, end = branch_points(tree, pieces, b)
        u, v = tree.branches[b].nodes
        assert np.linalg.norm(start - tree.nodes[u].point) < 1e-9
        assert np.linalg.norm(end - tree.nodes[v].point) < 1e-9
        assert u in reached and v not in reached
        reached.add(v)
    assert tree.nodes[tree.root].kind == "leaf"


def test_a_symmetric_planar_y_of_straight_lines():
    pieces = star([0, 120, 240])
    tree = branch_tree(pieces)
    assert len(tree.branches) == 3 and len(tree.nodes) == 4
    (junction,) = tree.junctions
    assert junction.kind == "sharp" and junction.valence == 3
    assert np.linalg.norm(junction.point) < 1e-12
    check_oriented(tree, pieces)
    # the leaf of piece 1's far end is the root: piece 1 arrives at the junction, the others leave it
    assert tree.branches[0].pieces == (0,) and tree.branches[0].reversed == (True,)
    trunk = junction.ends[junction.trunk]
    assert trunk.branch == 0 and trunk.at == 1
    assert tree.children(0) == [1, 2] and tree.parent(1) == tree.parent(2) == 0 and tree.parent(0) is None
    # each end's direction leaves the node along its branch
    for e in junction.ends:
        piece = tree.branches[e.branch].pieces[0 if e.at == 0 else -1]
        assert abs(np.dot(e.direction, unit_of(pieces[piece].poles[-1]))) > 1 - 1e-12


def unit_of(v):
    return v / np.linalg.norm(v)


def y_with_tangent_continuations():
    """The thesis' junction: a trunk along +x to the origin, continued by two arcs of radius 30
    that leave along +x and curve apart (up and down)."""
    trunk = nurbs_line([-40.0, 0, 0], [0.0, 0, 0])
    up = arc([0, 30.0, 0], [0, -1.0, 0], [1.0, 0, 0], 30.0, math.radians(60))
    down = arc([0, -30.0, 0], [0, 1.0, 0], [1.0, 0, 0], 30.0, math.radians(60))
    return trunk, up, down


@pytest.mark.parametrize("first", ["trunk", "child"])
def test_a_y_whose_continuations_leave_tangent_to_the_trunk(first):
    """The tangent kind whichever leaf the root is: the trunk is the branch the other two
    continue, found from the directions, not from the order of the input."""
    trunk, up, down = y_with_tangent_continuations()
    pieces = [trunk, up, down] if first == "trunk" else [up, trunk, down]
    tree = branch_tree(pieces)
    (junction,) = tree.junctions
    assert junction.kind == "tangent"
    trunk_end = junction.ends[junction.trunk]
    assert tree.branches[trunk_end.branch].pieces == (pieces.index(trunk),)
    np.testing.assert_allclose(trunk_end.direction, [-1.0, 0, 0], atol=1e-12)
    for k, e in enumerate(junction.ends):
        if k != junction.trunk:
            np.testing.assert_allclose(e.direction, [1.0, 0, 0], atol=1e-12)
    check_oriented(tree, pieces)


def test_pieces_joined_end_to_end_are_one_branch_whatever_their_order_and_direction():
    """A sketch's line and its tangent arc, drawn in any order and either way round, with a
    Y at the arc's end: the line and the arc are one branch, walked in one direction."""
    line = nurbs_line([0.0, 0, 0], [40.0, 0, 0])
    bend = arc([40.0, 20.0, 0], [0, -1.0, 0], [1.0, 0, 0], 20.0, math.radians(90))  # ends at (60, 20), heading +y
    end = bend.evaluate(np.array([1.0]))[0][0]
    left = nurbs_line(end, end + 30 * direction(150))
    right = nurbs_line(end, end + 30 * direction(30))
    pieces = [left, bend.reversed(), right, line]
    tree = branch_tree(pieces)
    assert len(tree.branches) == 3
    (junction,) = tree.junctions
    assert junction.kind == "sharp"
    long = next(b for b in tree.branches if len(b.pieces) == 2)
    assert set(long.pieces) == {1, 3}
    check_oriented(tree, pieces)


def test_a_binary_tree_of_seven_branches():
    """A trunk, two branches, four twigs: 3 junctions, 5 leaves, parents before children."""
    pieces, tips = [nurbs_line([0.0, -40, 0], [0.0, 0, 0])], [(np.zeros(3), 90.0, 40.0)]
    for level in range(2):
        new = []
        for p, heading, length in tips:
            for turn in (-35, 35):
                q = p + 0.7 * length * direction(heading + turn)
                pieces.append(nurbs_line(p, q))
                new.append((q, heading + turn, 0.7 * length))
        tips = new
    tree = branch_tree(pieces)
    assert len(tree.branches) == 7 and len(tree.junctions) == 3
    assert sum(n.kind == "leaf" for n in tree.nodes) == 5  # the trunk's foot (the root) and 4 tips
    check_oriented(tree, pieces)
    for b in range(7):
        assert len(tree.children(b)) in (0, 2)


def test_ends_within_the_node_tolerance_meet_and_farther_ones_are_named():
    """NODE_TOL (1e-6 mm): ends 0.95e-6 apart are one node; 1.05e-6 apart, a clear error naming
    both ends and the place."""
    for gap, meets in ((0.95e-6, True), (1.05e-6, False)):
        pieces = star([0, 120])
        pieces.append(nurbs_line([0.0, gap, 0], 50 * direction(240)))
        if meets:
            assert len(branch_tree(pieces).junctions) == 1
        else:
            with pytest.raises(TrajectoryError, match=r"the start of piece \d and the start of piece \d nearly meet"):
                branch_tree(pieces)


def test_ends_that_nearly_meet_are_an_error_and_ends_farther_apart_are_separate():
    """NEAR_MISS (1e-4 of the tree's size): a gap of 0.95 of it is a sketch that failed to
    close (named as such); 1.05 of it, two separate ends (here the tree falls in two parts)."""
    size = 100.0  # the star's extent
    for factor, message in ((0.95, "nearly meet"), (1.05, "several parts")):
        gap = factor * 1e-4 * size  # the constant written out: the test fails when it moves
        pieces = star([0, 180], length=50.0) + [nurbs_line([0.0, gap, 0], [0.0, 50.0, 0])]
        with pytest.raises(TrajectoryError, match=message):
            branch_tree(pieces)


@pytest.mark.parametrize("degrees, ok", [(19.0, False), (21.0, True)])
def test_branches_of_a_sharp_junction_are_at_least_twenty_degrees_apart(degrees, ok):
    pieces = star([0, 180, 180 - degrees])
    if ok:
        assert branch_tree(pieces).junctions[0].kind == "sharp"
    else:
        with pytest.raises(TrajectoryError, match=r"only 19.0 degrees apart.*at least 20 degrees"):
            branch_tree(pieces)


@pytest.mark.parametrize("off, ok", [(0.95e-6, True), (1.05e-6, False)])
def test_tangent_continuations_are_tangent_within_the_tangent_tolerance(off, ok):
    """TANGENT_TOL (1e-6 rad): a child 0.95e-6 rad off the trunk's direction continues it; 1.05e-6
    rad off, the two children are two branches leaving almost together: refused."""
    trunk, up, down = y_with_tangent_continuations()
    c, s = math.cos(off), math.sin(off)
    turn = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    down = Nurbs(2, down.knots, down.poles @ turn.T, down.weights)
    if ok:
        assert branch_tree([trunk, up, down]).junctions[0].kind == "tangent"
    else:
        with pytest.raises(TrajectoryError, match="apart"):
            branch_tree([trunk, up, down])


def test_two_branches_leaving_together_off_the_third_are_refused():
    trunk, up, down = y_with_tangent_continuations()
    bent = nurbs_line([-40.0, -10.0, 0], [0.0, 0, 0])  # arrives at 14 degrees to the children's direction
    with pytest.raises(TrajectoryError, match=r"in the same direction, but branch \d \(piece 1\) does not arrive along it"):
        branch_tree([bent, up, down])


def test_nodes_of_any_valence_are_junctions_with_their_closest_branches_checked():
    tree = branch_tree(star([0, 90, 180, 270]))
    (node,) = tree.junctions
    assert node.valence == 4 and node.kind == "sharp" and node.ends[node.trunk].at == 1
    (node,) = branch_tree(star([0, 60, 120, 180, 240, 300])).junctions
    assert node.valence == 6
    with pytest.raises(TrajectoryError, match=r"branch \d \(piece \d\) and branch \d \(piece \d\) leave the node at "
                                              r"\(0, 0, 0\) only 15.0 degrees apart"):
        branch_tree(star([0, 90, 180, 270, 285]))


def test_a_loop_is_refused():
    a, b, c = np.array([0.0, 0, 0]), np.array([50.0, 0, 0]), np.array([25.0, 40, 0])
    tail = nurbs_line(a, [-30.0, 0, 0])
    with pytest.raises(TrajectoryError, match="loop"):
        branch_tree([nurbs_line(a, b), nurbs_line(b, c), nurbs_line(c, a), tail,
                     nurbs_line(b, [80.0, 0, 0]), nurbs_line(c, [25.0, 70, 0])])
    with pytest.raises(TrajectoryError, match="loop"):  # only joins: a closed polygon
        branch_tree([nurbs_line(a, b), nurbs_line(b, c), nurbs_line(c, a)])


def test_a_closed_piece_is_refused():
    ring = arc([0, 0, 0], [1.0, 0, 0], [0, 1.0, 0], 10.0, math.radians(170))
    closed = Nurbs(1, [0, 0, 1, 2, 2], np.array([[0.0, 0, 0], [10.0, 0, 0], [0.0, 0, 0]]))
    with pytest.raises(TrajectoryError, match="piece 2 is closed"):
        branch_tree([ring, closed])


def test_pieces_apart_from_the_tree_are_named():
    pieces = star([0, 120, 240]) + [nurbs_line([200.0, 0, 0], [260.0, 0, 0])]
    with pytest.raises(TrajectoryError, match="piece 4 is not connected"):
        branch_tree(pieces, names=["piece %d" % (i + 1) for i in range(4)])


def test_a_branch_folding_back_at_a_join_is_refused():
    with pytest.raises(TrajectoryError, match="turning back by 170.0 degrees"):
        branch_tree([nurbs_line([0.0, 0, 0], [50.0, 0, 0]),
                     nurbs_line([50.0, 0, 0], np.array([50.0, 0, 0]) + 30 * direction(170))])


def random_tree(count, seed=1):
    """A random tree of ``count`` straight branches (count odd): each junction splits a tip in
    two, 40-80 degrees apart, in 3D."""
    rng = np.random.default_rng(seed)
    pieces = [nurbs_line([0.0, 0, -10], [0.0, 0, 0])]
    tips = [(np.zeros(3), np.array([0.0, 0, 1]))]
    while len(pieces) < count:
        p, d = tips.pop(int(rng.integers(len(tips))))
        side = np.cross(d, rng.normal(size=3))
        side /= np.linalg.norm(side)
        half = math.radians(rng.uniform(20, 40))
        for sign in (-1, 1):
            e = math.cos(half) * d + sign * math.sin(half) * side
            q = p + rng.uniform(5, 10) * e
            pieces.append(nurbs_line(p, q))
            tips.append((q, e))
    return pieces


def test_a_thousand_branches_make_their_tree_in_well_under_a_second():
    import time

    pieces = random_tree(1001)
    start = time.perf_counter()
    tree = branch_tree(pieces)
    took = time.perf_counter() - start
    assert len(tree.branches) == 1001 and len(tree.junctions) == 500
    check_oriented(tree, pieces)
    assert took < 1.0, took
