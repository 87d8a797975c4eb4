"""The tree of a branched cone's trajectory (thesis VII.2): pieces of trajectory whose ends meet
at nodes, grouped into branches between the nodes where the tree branches.

The input is a list of *pieces* (:class:`~GenCone.core.bspline.Nurbs` curves: edges of sketches,
wires, whole trajectories). Their end points that lie within ``NODE_TOL`` of each other are one
node. A node where two piece ends meet only continues the trajectory (a sketch's line and its
tangent arc): its pieces are joined into one branch, as :class:`~GenCone.core.path.Path` joins
the edges of one trajectory. The branches run between the other nodes: leaves (one end: a cap)
and junctions (three ends: a Y; or more: any valence). Every branch is oriented away from the root, a leaf, so that a
junction has one branch arriving (its parent, thesis T_j) and two leaving it from their start
(T_i(0) = T_j(u_i)); ``reversed`` says which pieces run against the user's direction, so that
laws given along a piece can be read the right way round.

A Y junction is of one of two kinds, which the junction construction treats differently:

* ``"tangent"``: the thesis' own case (VII.2): two of the branches leave in the same direction,
  opposite the third one's (the two continuations leave tangent to the parent, and part by
  their curvature); the third is the *trunk*;
* ``"sharp"``: the node sketches and skeleton tools give: the three directions are at least
  ``MIN_ANGLE`` apart two by two; the trunk is the branch toward the root.

A node of four or more ends is ``"sharp"``, its directions at least ``MIN_ANGLE`` apart two by
two (the tangent case is the thesis' three-branch one only).

Anything else at a node is an error that names the node and its position: directions closer
than ``MIN_ANGLE`` (not the tangent case),
two ends that nearly meet (closer than ``NEAR_MISS`` of the tree's size but farther than
``NODE_TOL``), a cycle, pieces that are not connected to the others.
"""

from dataclasses import dataclass
from typing import Tuple

import numpy as np

from .errors import TrajectoryError
from .linalg import unit
from .path import unit_tangent
from .validity.broadphase import aabb_pairs

#: mm: piece ends closer than this are one node (issue 18: "within 1e-6 mm")
NODE_TOL = 1e-6
#: piece ends farther apart than NODE_TOL but closer than this fraction of the tree's size are
#: an error ("nearly meet"), not two separate leaves: a sketch whose constraints left a gap
NEAR_MISS = 1e-4
#: rad: the smallest angle between two branches leaving a sharp node (issue 18: "at least about
#: 20 degrees apart"); closer branches would make the junction's limit sections run into each
#: other before they leave the node's neighbourhood
MIN_ANGLE = np.radians(20.0)
#: rad: two directions this close are the same (a continuation drawn tangent in a sketch, a
#: trunk continued by two branches): the tolerance FreeCAD's sketcher holds its tangency to is
#: far below it, a direction that differs by more is a corner
TANGENT_TOL = 1e-6


@dataclass(frozen=True)
class End:
    """One branch end at a node: ``branch`` index, ``at`` 0 (its start) or 1 (its end), and the
    unit ``direction`` in which the branch leaves the node."""

    branch: int
    at: int
    direction: np.ndarray


@dataclass(frozen=True)
class Node:
    """A node of the tree: its ``point``, the branch ``ends`` there and its ``kind``: "leaf",
    "tangent" or "sharp" (the Y junctions, see the module). ``trunk`` is the index in ``ends``
    of the trunk of a junction (None at a leaf)."""

    index: int
    point: np.ndarray
    ends: Tuple[End, ...]
    kind: str
    trunk: object = None

    @property
    def valence(self):
        return len(self.ends)


@dataclass(frozen=True)
class Branch:
    """A branch: the pieces (indices into the input) it runs along, in order from its start node
    to its end node, each with ``reversed`` when the branch runs it backwards."""

    index: int
    pieces: Tuple[int, ...]
    reversed: Tuple[bool, ...]
    nodes: Tuple[int, int]


@dataclass(frozen=True)
class BranchTree:
    """The tree: its nodes and branches; ``root`` is the leaf node every branch leads away from
    and ``order`` the branches parents first (each branch's start node is the root or the end
    node of a branch before it)."""

    nodes: Tuple[Node, ...]
    branches: Tuple[Branch, ...]
    root: int
    order: Tuple[int, ...]

    @property
    def junctions(self):
        return [n for n in self.nodes if n.kind != "leaf"]

    def parent(self, branch):
        """The branch that arrives at ``branch``'s start node (None for the root's branch)."""
        for e in self.nodes[self.branches[branch].nodes[0]].ends:
            if e.at == 1:
                return e.branch
        return None

    def children(self, branch):
        """The branches that leave ``branch``'s end node."""
        return [e.branch for e in self.nodes[self.branches[branch].nodes[1]].ends if e.at == 0]


def _where(point):
    return "(%.6g, %.6g, %.6g)" % tuple(float(c) for c in point)


def _piece_ends(curve):
    """(points (2, d), unit directions (2, d) leaving each end into the piece)."""
    lo, hi = curve.domain
    d = curve.evaluate(np.array([lo, hi]), nd=min(3, curve.degree))
    tangent = unit_tangent(d, left=np.array([False, True]))
    return d[0], np.array([tangent[0], -tangent[1]])


def _angle(a, b):
    """The angle between unit vectors, accurate near 0 and pi (atan2 of |a x b| and a . b)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.shape[-1] == 2:
        a, b = np.append(a, 0.0), np.append(b, 0.0)
    return float(np.arctan2(np.linalg.norm(np.cross(a, b)), np.dot(a, b)))


def _nodes_of(points, tol, near):
    """Node index of every end point (union of the ends within ``tol``), and one pair of ends
    that nearly meet (within ``near`` but not ``tol``) or None."""
    n = len(points)
    parent = np.arange(n)

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    a, b = aabb_pairs(points - near, points + near)
    gaps = np.linalg.norm(points[a] - points[b], axis=1)
    for i, j in zip(a[gaps <= tol].tolist(), b[gaps <= tol].tolist()):
        parent[find(i)] = find(j)
    roots = [find(i) for i in range(n)]
    for k in np.argsort(gaps).tolist():
        if gaps[k] <= near and roots[a[k]] != roots[b[k]]:
            return roots, (int(a[k]), int(b[k]), float(gaps[k]))
    return roots, None


def _ends_name(e, names):
    return "the %s of %s" % ("start" if e % 2 == 0 else "end", names[e // 2])


def branch_tree(pieces, names=None, tolerance=NODE_TOL):
    """The :class:`BranchTree` of ``pieces`` (Nurbs curves); ``names`` name them in errors
    (default "piece 1", "piece 2", ...). Raises :class:`TrajectoryError` naming the node and
    its position when the pieces do not make a tree GenCone can branch (see the module)."""
    pieces = list(pieces)
    if not pieces:
        raise TrajectoryError("the branched trajectory has no branch: give at least three")
    names = list(names) if names is not None else ["piece %d" % (i + 1) for i in range(len(pieces))]
    ends = [_piece_ends(c) for c in pieces]
    points = np.concatenate([p for p, _ in ends])  # end e = 2 * piece + (0 start, 1 end)
    directions = np.concatenate([d for _, d in ends])
    size = float(np.max(np.ptp(points, axis=0))) if len(points) > 1 else 0.0
    for c, name in zip(pieces, names):
        size = max(size, float(np.max(np.ptp(c.poles, axis=0))))
    near = max(NEAR_MISS * size, 10 * tolerance)
    roots, miss = _nodes_of(points, tolerance, near)
    if miss is not None:
        e, f, gap = miss
        raise TrajectoryError(
            "%s and %s nearly meet at %s: they are %.3g mm apart, and ends meet at a node only within "
            "%g mm; join them (a coincident constraint in a sketch) or move them apart"
            % (_ends_name(e, names), _ends_name(f, names), _where(points[e]), gap, tolerance))
    labels = {}
    node_of = np.array([labels.setdefault(r, len(labels)) for r in roots])
    at_node = [[] for _ in labels]
    for e, k in enumerate(node_of.tolist()):
        at_node[k].append(e)
    for k, es in enumerate(at_node):
        where = _where(points[es[0]])
        if any(node_of[2 * i] == node_of[2 * i + 1] for i in {e // 2 for e in es}):
            i = next(i for i in {e // 2 for e in es} if node_of[2 * i] == node_of[2 * i + 1])
            raise TrajectoryError(
                "%s is closed (it starts and ends at %s): a branched trajectory is a tree, without "
                "loops; open it or sweep it as a single cone" % (names[i], where))
    # chains: pieces joined through the nodes where two ends meet
    joins = {k for k, es in enumerate(at_node) if len(es) == 2}
    for k in joins:
        e, f = at_node[k]
        turn = _angle(directions[e], -directions[f])
        if turn > TANGENT_TOL and np.pi - turn < MIN_ANGLE:
            raise TrajectoryError(
                "%s and %s meet at %s turning back by %.1f degrees: a branch can turn a corner, but "
                "not fold back on itself (at most %.0f degrees)" % (
                    _ends_name(e, names), _ends_name(f, names), _where(points[e]), np.degrees(turn),
                    180 - np.degrees(MIN_ANGLE)))
    seen = np.zeros(len(pieces), dtype=bool)
    chains = []  # (pieces, reversed, first end, last end)
    for start in range(len(pieces)):
        if seen[start]:
            continue
        # walk back to a node that is not a join (or around a loop of joins)
        e = 2 * start
        visited = {start}
        while node_of[e] in joins:
            other = next(f for f in at_node[node_of[e]] if f != e)
            if other // 2 in visited:
                raise TrajectoryError(
                    "the trajectory closes into a loop through %s: a branched trajectory is a tree; "
                    "open the loop" % _where(points[e]))
            visited.add(other // 2)
            e = other ^ 1  # the far end of the piece before
        first = e
        chain, backwards = [], []
        while True:
            piece = e // 2
            seen[piece] = True
            chain.append(piece)
            backwards.append(e % 2 == 1)
            far = e ^ 1
            if node_of[far] not in joins:
                break
            e = next(f for f in at_node[node_of[far]] if f != far)
        chains.append((tuple(chain), tuple(backwards), first, far))
    # the tree: nodes other than joins, the chains between them
    keep = [k for k in range(len(at_node)) if k not in joins]
    renumber = {k: i for i, k in enumerate(keep)}
    node_ends = [[] for _ in keep]
    for b, (_, _, first, last) in enumerate(chains):
        node_ends[renumber[node_of[first]]].append((b, 0, first))
        node_ends[renumber[node_of[last]]].append((b, 1, last))
    # connected and without cycles: a tree has one node more than it has branches
    adjacency = [[] for _ in keep]
    for b, (_, _, first, last) in enumerate(chains):
        u, v = renumber[node_of[first]], renumber[node_of[last]]
        adjacency[u].append((b, v))
        adjacency[v].append((b, u))
    leaves = [i for i, es in enumerate(node_ends) if len(es) == 1]
    if not leaves:
        raise TrajectoryError(
            "the branched trajectory has no free end: it closes into a loop (through %s); a branched "
            "trajectory is a tree" % _where(points[at_node[keep[0]][0]]))
    first_leaf = renumber[node_of[0]] if renumber.get(node_of[0]) in leaves else leaves[0]
    root = first_leaf
    order, came_by, stack = [], {root: None}, [root]
    flip = {}
    while stack:
        u = stack.pop(0)
        for b, v in adjacency[u]:
            if b == came_by[u]:
                continue
            if v in came_by:
                raise TrajectoryError(
                    "the branched trajectory closes into a loop: the branch through %s comes back to the "
                    "node at %s; a branched trajectory is a tree, open the loop" % (
                        _where(points[2 * chains[b][0][0]]), _where(points[at_node[keep[v]][0]])))
            came_by[v] = b
            order.append(b)
            flip[b] = renumber[node_of[chains[b][2]]] != u  # the chain runs toward u: turn it round
            stack.append(v)
    if len(order) < len(chains):
        lost = sorted({p for b in range(len(chains)) if b not in flip for p in chains[b][0]})
        raise TrajectoryError(
            "the branched trajectory is in several parts: %s %s not connected to %s; join every "
            "branch to the tree at a node" % (", ".join(names[p] for p in lost), "is" if len(lost) == 1 else "are",
                                             names[chains[order[0]][0][0]] if order else names[0]))
    # branches oriented away from the root, numbered in tree order
    number = {b: i for i, b in enumerate(order)}
    branches = []
    for b in order:
        chain, backwards, first, last = chains[b]
        if flip[b]:
            chain, backwards, first, last = chain[::-1], tuple(not r for r in backwards[::-1]), last, first
        branches.append(Branch(number[b], tuple(chain), tuple(backwards),
                               (renumber[node_of[first]], renumber[node_of[last]])))
    ends_here = [[] for _ in keep]
    for br in branches:
        for at in (0, 1):
            piece = br.pieces[0] if at == 0 else br.pieces[-1]
            backwards = br.reversed[0] if at == 0 else br.reversed[-1]
            e = 2 * piece + ((1 if backwards else 0) if at == 0 else (0 if backwards else 1))
            ends_here[br.nodes[at]].append(End(br.index, at, directions[e].copy()))
    nodes = [_classify(i, points[at_node[k][0]].copy(), tuple(ends_here[i]), names, branches)
             for i, k in enumerate(keep)]
    return BranchTree(tuple(nodes), tuple(branches), root, tuple(range(len(branches))))


def _classify(index, point, ends, names, branches):
    """The :class:`Node` with its kind, or the error of a junction GenCone cannot close."""
    if len(ends) == 1:
        return Node(index, point, ends, "leaf")
    where = _where(point)

    def name(e):
        return "branch %d (%s)" % (e.branch + 1, names[branches[e.branch].pieces[0]])

    d = [e.direction for e in ends]
    angles = {(i, j): _angle(d[i], d[j]) for i in range(len(d)) for j in range(i + 1, len(d))}
    for (i, j), a in angles.items() if len(d) == 3 else ():
        if a <= TANGENT_TOL:
            k = 3 - i - j
            if np.pi - angles[tuple(sorted((i, k)))] <= TANGENT_TOL and np.pi - angles[tuple(sorted((j, k)))] <= TANGENT_TOL:
                return Node(index, point, ends, "tangent", k)
            raise TrajectoryError(
                "%s and %s leave the node at %s in the same direction, but %s does not arrive along it "
                "(%.2f degrees off): two branches may leave tangent only when they both continue the "
                "third (the thesis' junction); else they must be at least %.0f degrees apart" % (
                    name(ends[i]), name(ends[j]), where, name(ends[k]),
                    np.degrees(np.pi - max(angles[tuple(sorted((i, k)))], angles[tuple(sorted((j, k)))])),
                    np.degrees(MIN_ANGLE)))
    (i, j), a = min(angles.items(), key=lambda item: item[1])
    if a < MIN_ANGLE:
        raise TrajectoryError(
            "%s and %s leave the node at %s only %.1f degrees apart: branches of a junction must be at "
            "least %.0f degrees apart (or leave tangent, both continuing the third branch)" % (
                name(ends[i]), name(ends[j]), where, np.degrees(a), np.degrees(MIN_ANGLE)))
    trunk = next(k for k, e in enumerate(ends) if e.at == 1)  # the branch arriving from the root
    return Node(index, point, ends, "sharp", trunk)
