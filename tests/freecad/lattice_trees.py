"""Random trees on a cubic lattice, for the branched cones' scale tests and benchmark: junctions
of valence 3 to 6 with branches at right angles or straight through, never running into each
other (the lattice keeps them a spacing apart)."""

import numpy as np

import FreeCAD
import Part

V = FreeCAD.Vector
AXES = [np.array(a) for a in ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1))]


def lattice_tree(edges, seed=0, spacing=20.0, stub=0.35):
    """Part lines of a random tree of ``edges`` lattice edges grown from the origin, each step an
    edge from a random node of the tree to a free lattice neighbour (at most six at a node). A
    node where the tree turns a corner (two edges at a right angle) gets a short leaf across
    both (``stub`` spacings long), so that every branch runs straight: the corners would be
    junctions of two, which a branched cone joins into one branch with a kink."""
    rng = np.random.default_rng(seed)
    nodes = {(0, 0, 0): []}
    order = [(0, 0, 0)]
    count = 0
    while count < edges:
        p = order[int(rng.integers(len(order)))]
        free = [a for a in AXES if tuple(int(x) for x in np.add(p, a)) not in nodes]
        if not free:
            continue
        a = free[int(rng.integers(len(free)))]
        q = tuple(int(x) for x in np.add(p, a))
        nodes[p].append(tuple(int(x) for x in a))
        nodes[q] = [tuple(int(x) for x in -a)]
        order.append(q)
        count += 1
    pieces, done = [], set()
    for p, dirs in nodes.items():
        here = np.multiply(p, spacing).astype(float)
        for a in dirs:
            q = tuple(int(x) for x in np.add(p, a))
            key = tuple(sorted((p, q)))
            if key in done:
                continue
            done.add(key)
            pieces.append(Part.makeLine(V(*here), V(*(np.multiply(q, spacing).astype(float)))))
        if len(dirs) == 2 and np.dot(dirs[0], dirs[1]) == 0:
            across = np.cross(dirs[0], dirs[1])
            pieces.append(Part.makeLine(V(*here), V(*(here + stub * spacing * across))))
    return pieces
