"""Skeleton graph files (GenCone.core.skeleton): every bad file names its line and what to change;
a good one cuts into branches at the nodes of valence other than 2."""

import pytest

from GenCone.core.skeleton import SkeletonError, chains, parse

GOOD = """# a Y
nodes
0 0 0
0 0 20
0 0 40
10 0 55
-10 0 55
edges
0 1
1 2
2 3
2 4
radii
3
2.5
2
1.5
0
"""


def lines_with(replace=None, drop=None, add=None):
    rows = GOOD.splitlines()
    if replace:
        for number, text in replace.items():
            rows[number - 1] = text
    if drop:
        rows = [r for k, r in enumerate(rows, start=1) if k not in drop]
    if add:
        for number, text in sorted(add.items(), reverse=True):
            rows.insert(number - 1, text)
    return "\n".join(rows) + "\n"


def test_a_good_file_reads_and_cuts_into_branches():
    skel = parse(GOOD)
    assert skel.nodes.shape == (5, 3) and skel.edges == [(0, 1), (1, 2), (2, 3), (2, 4)]
    assert list(skel.radii) == [3, 2.5, 2, 1.5, 0]
    assert skel.node_lines == [3, 4, 5, 6, 7]
    runs = chains(skel)
    assert sorted(runs, key=len) == [[2, 3], [2, 4], [0, 1, 2]] or sorted(map(sorted, runs)) == [[0, 1, 2], [2, 3], [2, 4]]
    assert sum(len(r) - 1 for r in runs) == len(skel.edges)


def test_a_path_without_junctions_is_one_branch():
    skel = parse("nodes\n0 0 0\n0 0 1\n0 1 2\n1 1 3\nedges\n0 1\n2 1\n2 3\nradii\n1\n1\n1\n1\n")
    assert chains(skel) == [[0, 1, 2, 3]]


@pytest.mark.parametrize("text, message", [
    (lines_with(replace={10: "1 0"}), "line 10: edge 1 0 is given twice (also line 9)"),
    (lines_with(add={13: "3 4"}), "line 13: edge 3 4 closes a cycle (nodes 3 and 4 are already joined)"),
    (lines_with(replace={11: "2 7"}), "line 11: node index 7 is out of range: the nodes are numbered 0 to 4"),
    (lines_with(replace={11: "2 2"}), "line 11: edge 2 2 joins node 2 to itself"),
    (lines_with(replace={11: "2 1.5"}), "line 11: an edge is two node indices (whole numbers)"),
    (lines_with(replace={6: "0 0 20"}), "line 6: node 3 is at the same place as node 1 (line 4)"),
    (lines_with(replace={5: "0 0"}), "line 5: a node is 3 numbers, got '0 0'"),
    (lines_with(replace={5: "0 zero 40"}), "line 5: a node is 3 numbers"),
    (lines_with(replace={16: "-1"}), "line 16: radius -1 of node 2 must be a finite number >= 0"),
    (lines_with(drop={18}), "the radii block has 4 radii for 5 nodes (after line 17): give one radius per node"),
    (lines_with(replace={15: "0"}), "line 15: radius 0 at node 1 (line 4, at 0, 0, 20), which is not a leaf"),
    (lines_with(drop={12}), "the skeleton is in 2 pieces: node 4 (line 7) is not joined to node 0"),
    (lines_with(replace={13: "Radii", 2: "Nodes"}, add={1: "1 2 3"}), "line 1: '1 2 3' comes before any block"),
    (lines_with(replace={13: "nodes"}), "line 13: a second nodes block"),
    (lines_with(drop=set(range(13, 19))), "the file has no radii block"),
    ("nodes\n0 0 0\nedges\nradii\n1\n", "the nodes block has 1 node: a skeleton needs at least 2"),
    ("nodes\n0 0 0\n1 0 0\nedges\nradii\n1\n1\n", "the edges block is empty"),
])
def test_bad_files_name_their_line(text, message):
    with pytest.raises(SkeletonError) as info:
        parse(text)
    assert message in str(info.value)


def test_comments_blank_lines_commas_and_case_are_fine():
    text = "NODES  # three\n\n0, 0, 0\n0 0 10 # top\n1 2 3\nEdges\n0 1\n1 2\nradii\n1\n1\n0.5\n"
    skel = parse(text)
    assert skel.nodes.tolist() == [[0, 0, 0], [0, 0, 10], [1, 2, 3]] and chains(skel) == [[0, 1, 2]]
