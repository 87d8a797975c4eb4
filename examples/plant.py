"""A small plant read from a skeleton graph file (examples/plant.skel: nodes, edges, radii, the
format skeleton tools exchange): each chain of nodes a branch along the C2 cubic through them,
the node radii its profile, the forks Y junctions closed G1, the twigs capped."""

import os

import GenCone

TITLE = "Plant (BranchedCone imported from a skeleton file)"
HERE = os.path.dirname(os.path.abspath(__file__))


def build(doc):
    return GenCone.import_skeleton(os.path.join(HERE, "plant.skel"), doc=doc, name="Plant")
