"""Skeleton graphs, the format skeleton-modelling tools exchange: a text file with a ``nodes``
block (one ``x y z`` line per node), an ``edges`` block (one ``i j`` pair of 0-based node
indices per line) and a ``radii`` block (one radius per node). Blank lines and ``#``
comments are ignored; block names are case-insensitive.

:func:`parse` reads one (every error names the line of the file and what to change);
:func:`chains` cuts the tree into branches: each run of valence-2 nodes between two nodes of
another valence (leaves, junctions) is one branch. Pure Python and numpy.
"""

from dataclasses import dataclass
from typing import List, Tuple

import numpy as np

from .errors import InputError

BLOCKS = ("nodes", "edges", "radii")


class SkeletonError(InputError):
    """A skeleton file that cannot be read as a tree of nodes with radii."""


@dataclass
class Skeleton:
    nodes: np.ndarray  # (n, 3)
    edges: List[Tuple[int, int]]
    radii: np.ndarray  # (n,)
    node_lines: List[int]  # the file's line of each node (1-based)
    edge_lines: List[int]
    name: str = "skeleton"

    def where(self, node):
        """A node in the user's terms: its index, its line and its position."""
        x, y, z = self.nodes[node]
        return "node %d (line %d, at %.6g, %.6g, %.6g)" % (node, self.node_lines[node], x, y, z)


def _numbers(text, count, line, what):
    parts = text.replace(",", " ").split()
    if len(parts) != count:
        raise SkeletonError("line %d: %s is %d number%s, got %r" % (line, what, count, "s" if count > 1 else "", text))
    try:
        return [float(p) for p in parts]
    except ValueError:
        raise SkeletonError("line %d: %s is %d number%s, got %r" % (line, what, count, "s" if count > 1 else "", text))


def parse(text, name="skeleton"):
    """A :class:`Skeleton` from the file's text; :class:`SkeletonError` naming the line."""
    blocks = {b: [] for b in BLOCKS}
    seen = []
    current = None
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        word = line.lower()
        if word in BLOCKS:
            if word in seen:
                raise SkeletonError("line %d: a second %s block: give each block once" % (number, word))
            seen.append(word)
            current = word
            continue
        if current is None:
            raise SkeletonError("line %d: %r comes before any block: start with a 'nodes' line" % (number, line))
        blocks[current].append((number, line))
    for block in BLOCKS:
        if block not in seen:
            raise SkeletonError("the file has no %s block: a skeleton needs 'nodes', 'edges' and 'radii' blocks" % block)
    nodes, node_lines = [], []
    for number, line in blocks["nodes"]:
        nodes.append(_numbers(line, 3, number, "a node"))
        node_lines.append(number)
    if len(nodes) < 2:
        raise SkeletonError("the nodes block has %d node%s: a skeleton needs at least 2" % (len(nodes), "" if len(nodes) == 1 else "s"))
    pts = np.array(nodes, dtype=float)
    if not np.all(np.isfinite(pts)):
        i = int(np.nonzero(~np.all(np.isfinite(pts), axis=1))[0][0])
        raise SkeletonError("line %d: node %d is not a finite point" % (node_lines[i], i))
    size = max(1.0, float(np.ptp(pts, axis=0).max()))
    order = np.lexsort(pts.T[::-1])
    for a, b in zip(order[:-1], order[1:]):
        if np.linalg.norm(pts[a] - pts[b]) <= 1e-9 * size:
            first, second = sorted((int(a), int(b)))
            raise SkeletonError("line %d: node %d is at the same place as node %d (line %d): remove one and renumber "
                                "the edges" % (node_lines[second], second, first, node_lines[first]))
    n = len(pts)
    edges, edge_lines = [], []
    parent = list(range(n))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    known = {}
    for number, line in blocks["edges"]:
        values = _numbers(line, 2, number, "an edge")
        if any(v != int(v) for v in values):
            raise SkeletonError("line %d: an edge is two node indices (whole numbers), got %r" % (number, line))
        i, j = (int(v) for v in values)
        for k in (i, j):
            if not 0 <= k < n:
                raise SkeletonError("line %d: node index %d is out of range: the nodes are numbered 0 to %d"
                                    % (number, k, n - 1))
        if i == j:
            raise SkeletonError("line %d: edge %d %d joins node %d to itself" % (number, i, j, i))
        key = (min(i, j), max(i, j))
        if key in known:
            raise SkeletonError("line %d: edge %d %d is given twice (also line %d)" % (number, i, j, known[key]))
        known[key] = number
        ri, rj = root(i), root(j)
        if ri == rj:
            raise SkeletonError("line %d: edge %d %d closes a cycle (nodes %d and %d are already joined): a skeleton "
                                "must be a tree; remove an edge of the cycle" % (number, i, j, i, j))
        parent[ri] = rj
        edges.append((i, j))
        edge_lines.append(number)
    if not edges:
        raise SkeletonError("the edges block is empty: join the nodes by edges 'i j'")
    roots = {root(i) for i in range(n)}
    if len(roots) > 1:
        lonely = next(i for i in range(n) if root(i) != root(edges[0][0]))
        raise SkeletonError("the skeleton is in %d pieces: node %d (line %d) is not joined to node %d; a branched "
                            "cone is one tree" % (len(roots), lonely, node_lines[lonely], edges[0][0]))
    radii, radius_lines = [], []
    for number, line in blocks["radii"]:
        r = _numbers(line, 1, number, "a radius")[0]
        if not np.isfinite(r) or r < 0:
            raise SkeletonError("line %d: radius %g of node %d must be a finite number >= 0" % (number, r, len(radii)))
        radii.append(r)
        radius_lines.append(number)
    if len(radii) != n:
        where = ("after line %d" % radius_lines[-1]) if radius_lines else "in the radii block"
        raise SkeletonError("the radii block has %d radii for %d nodes (%s): give one radius per node"
                            % (len(radii), n, where))
    skel = Skeleton(pts, edges, np.array(radii, dtype=float), node_lines, edge_lines, name)
    for node in range(n):
        if skel.radii[node] == 0 and valences(skel)[node] != 1:
            raise SkeletonError("line %d: radius 0 at %s, which is not a leaf: only a branch's free end may end in a "
                                "point" % (radius_lines[node], skel.where(node)))
    return skel


def valences(skel):
    counts = np.zeros(len(skel.nodes), dtype=int)
    for i, j in skel.edges:
        counts[i] += 1
        counts[j] += 1
    return counts


def chains(skel):
    """The branches: lists of node indices from one node of valence != 2 to the next through
    valence-2 nodes, each edge in exactly one chain (a tree without junctions is one chain
    from leaf to leaf)."""
    n = len(skel.nodes)
    neighbours = [[] for _ in range(n)]
    for i, j in skel.edges:
        neighbours[i].append(j)
        neighbours[j].append(i)
    valence = valences(skel)
    stops = [k for k in range(n) if valence[k] != 2]
    used = set()
    out = []
    for start in stops:
        for nxt in neighbours[start]:
            if (min(start, nxt), max(start, nxt)) in used:
                continue
            chain = [start, nxt]
            used.add((min(start, nxt), max(start, nxt)))
            while valence[chain[-1]] == 2:
                a, b = chain[-2], chain[-1]
                c = neighbours[b][0] if neighbours[b][0] != a else neighbours[b][1]
                used.add((min(b, c), max(b, c)))
                chain.append(c)
            out.append(chain)
    return out
