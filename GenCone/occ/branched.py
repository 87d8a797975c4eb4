"""A branched cone's shape (thesis VII): the tree of its trajectory (GenCone.core.tree), one cone
per branch between its limit sections (GenCone.core.cone), the junctions' faces
(GenCone.core.branching), sewn into one solid.

A tree in one plane with one section closes its junctions with planar holes; any other (branches
in 3D, one section per branch) with the general junction, whose holes are filled by quads joined
exactly G1. Every branch passes the single cone's validity check, branches must stay apart away
from the nodes, and every junction's patches must be clear of each other and of the cones
(:func:`GenCone.core.branching.junction_crossings`): the solid needs no boolean check of OCC's.
"""

import dataclasses
import math

import numpy as np

import FreeCAD
import Part

from ..core.bspline import Nurbs
from ..core.branching import (LIMIT_A, JunctionEnd, branches_apart, junction_crossings, limit_distances, planar_y_junction,
                              sections_apart, y_junction)
from ..core.cone import Section, build_cone, prepare
from ..core.errors import InputError, TrajectoryError, ValidityError
from ..core.g1.bridge import patch_end
from ..core.laws import PartProfile, PartTwist
from ..core.g1.splines import piece
from ..core.path import ArcLength, unit_tangent
from ..core.tree import branch_tree
from ..core.validity import require_valid
from .build import _sewn_shell, cone_shape, face_ranges, knots_and_mults
from .convert import edge_to_nurbs, planar_local_curves, shape_of
from .inputs import cone_spec, per_entry

V = FreeCAD.Vector


def _edges_of(branches):
    edges, names, owners = [], [], []
    for k, obj in enumerate(branches):
        shape = shape_of(obj)
        if shape is None or shape.isNull() or not shape.Edges:
            raise InputError("branch %d is empty: give edges, wires or sketches" % (k + 1))
        label = getattr(obj, "Label", None) or "input %d" % (k + 1)  # a shape: its place among the inputs
        for i, e in enumerate(shape.Edges):
            edges.append(e)
            names.append(label if len(shape.Edges) == 1 else "%s edge %d" % (label, i + 1))
            owners.append(k)
    return edges, names, owners


def _part_curve(nurbs):
    knots, mults = knots_and_mults(nurbs.knots)
    curve = Part.BSplineCurve()
    weights = None if nurbs.weights is None else [float(w) for w in nurbs.weights]
    curve.buildFromPolesMultsKnots([V(*map(float, p)) for p in nurbs.poles], mults, knots, False, nurbs.degree,
                                   weights)
    return curve


class _Branch:
    """A branch's oriented pieces, their arc lengths, and what trims it."""

    def __init__(self, tree_branch, pieces):
        self.curves = [pieces[p].reversed() if r else pieces[p] for p, r in zip(tree_branch.pieces, tree_branch.reversed)]
        self.tables = [ArcLength(c) for c in self.curves]
        self.offsets = np.concatenate([[0.0], np.cumsum([t.length for t in self.tables])])
        self.length = float(self.offsets[-1])

    def _at(self, s):
        k = int(np.clip(np.searchsorted(self.offsets, s, side="right") - 1, 0, len(self.curves) - 1))
        return k, float(self.tables[k].parameter_at(np.array([s - self.offsets[k]]))[0])

    def point_tangent(self, s):
        k, t = self._at(s)
        d = self.curves[k].evaluate(np.array([t]), nd=2)
        return d[0][0], unit_tangent(d)[0]

    def points(self, s):
        """Trajectory points at the arc lengths ``s`` (an array), one evaluation per piece."""
        s = np.asarray(s, float)
        k = np.clip(np.searchsorted(self.offsets, s, side="right") - 1, 0, len(self.curves) - 1)
        out = np.empty((len(s), 3))
        for i in np.unique(k):
            m = k == i
            t = self.tables[i].parameter_at(s[m] - self.offsets[i])
            out[m] = self.curves[i](t)
        return out

    def wire(self, s0, s1):
        edges = []
        for k, c in enumerate(self.curves):
            a, b = self.offsets[k], self.offsets[k + 1]
            if b <= s0 + 1e-12 or a >= s1 - 1e-12:
                continue
            lo = c.domain[0] if s0 <= a else self._at(s0)[1]
            hi = c.domain[1] if s1 >= b else self._at(s1)[1]
            edges.append(Part.Edge(_part_curve(c if (lo, hi) == c.domain else piece(c, lo, hi))))
        return Part.Wire(edges)


def _plane_normal(pieces, size):
    points = np.concatenate([p.poles for p in pieces])
    centred = points - points.mean(axis=0)
    _, sv, vt = np.linalg.svd(centred, full_matrices=False)
    normal = vt[-1]
    off = float(np.max(np.abs(centred @ normal)))
    return normal, off


def _bridge_surface(degree, knots, poles):
    k, m = knots_and_mults(knots)
    order = np.asarray(poles).shape[1]
    surface = Part.BSplineSurface()
    surface.buildFromPolesMultsKnots(np.asarray(poles).tolist(), m, [order, order], k, [0.0, 1.0], False, False,
                                     degree, order - 1)
    return surface


def _bridge_faces(bridge):
    """A bridge's faces, cut along s for OCC's mass integration (build.face_ranges), each on its
    own piece of the surface (Surface.segment: nothing moves), and the s of the cuts inside.

    Cut at every knot where the bridge is only C1: a paced bridge (degree 9, knots of
    multiplicity 8) and the bridges between arcs of different knots (a cubic's double knots, a
    quintic's quadruple ones, the cube node of six shapes). OCC's one Gauss rule over C1 joins
    converges slowly: an H of five shapes, each paced bridge one face, had its Shape.Volume
    2.1e-3 high; cut to 12 spans a face and raised across to 48 points, 5.9e-5; 5 spans and 61
    points, 1e-6; the cube node's unpaced bridges as single faces 2.8e-6. Over one span the
    rule is exact: OCC takes 2 (degree + 1) points along a segment's one span (20 for degree 9)
    and 12 across, for an integrand of degree 26 by 14 (3e-8 on the Y of three shapes, 5e-8 on
    the H). Bridges of circles (quintics, C3 at their double knots) stay whole: a random tree of
    them is exact to 1.5e-9, and cut at every knot they left slivers of 1e-4 mm^2, whose mesh
    crossed itself. Segments, not trimmed faces of the whole surface: OCC's boolean check took
    more than 300 s on the Y's 87 trimmed faces, 6 s on the segments."""
    surface = _bridge_surface(*bridge)
    ranges = face_ranges(surface, u_joins=True)
    faces = []
    for r in ranges:
        piece = surface.copy()
        piece.segment(*r)
        faces.append(piece.toShape())
    cuts = sorted({r[0] for r in ranges} | {r[1] for r in ranges})
    return faces, cuts[1:-1]


def _quad_face(poles):
    """A hole fill's quad, a Bezier patch, as a B-spline face (one span each way)."""
    m = np.asarray(poles).shape[0]
    return _bridge_surface(m - 1, np.r_[[0.0] * m, [1.0] * m], poles).toShape()


def _hole_face(curves):
    edges = []
    for c in curves:
        curve = Part.BezierCurve()
        curve.setPoles([V(*map(float, p)) for p in c])
        edges.append(Part.Edge(curve))
    return Part.Face(Part.Wire(Part.__sortEdges__(edges)))


#: the thesis' bound A of the limit sections' distance rule (VII.3.2.1.1), tried in turn at a
#: crowded junction: the default (the smaller section's radius between the sections' spheres),
#: then closer, the last still keeping the spheres apart (the thesis' non-intersection test)
LIMIT_SHARES = (LIMIT_A, 0.25, 0.1)
#: the least share of a branch left for its cone between the limit sections of its junctions
MIN_LEFT = 0.05
#: the tubes' test samples a branch until its polyline's sag is at most this share of its radius
SAG_SHARE = 0.05


def _require_apart(tree, runs, limits, radii, names):
    """Branches whose tubes run into each other away from their junctions (beyond the limit
    sections) are refused, naming both and the place (``radii``: each branch's section's
    circumscribed radius)."""
    lines, reach = [], []
    for b, run, radius in zip(tree.branches, runs, radii):
        s0 = limits.get(b.nodes[0], 0.0)
        s1 = run.length - limits.get(b.nodes[1], 0.0)
        most = max(16, min(4000, int(math.ceil((s1 - s0) / max(radius, 1e-9) * 8))))
        count = 16
        while True:
            s = np.linspace(s0, s1, count + 1)
            points = run.points(s)
            # the chord sag of the polyline, from the distance of the mid-points to their chords
            # (twice it: the largest sag of a span is near its middle for small steps)
            mids = run.points(0.5 * (s[:-1] + s[1:]))
            sag = 2.0 * float(np.max(np.linalg.norm(mids - 0.5 * (points[:-1] + points[1:]), axis=1)))
            # fine enough when the sag is a small share of the radius (it widens the test's
            # clearance): a straight branch needs 16 segments, not 8 a radius
            if sag <= SAG_SHARE * radius or count >= most:
                break
            count = min(2 * count, most)
        lines.append(points)
        reach.append((radius, sag))
    found = branches_apart(lines, reach)
    if found is not None:
        i, j, dist, point = found
        raise ValidityError(
            "branches %d (%s) and %d (%s) run into each other near (%.6g, %.6g, %.6g): their trajectories come "
            "%.4g mm apart, less than the sections' %.4g mm; move them apart or use a smaller section" % (
                i + 1, names[tree.branches[i].pieces[0]], j + 1, names[tree.branches[j].pieces[0]], *point, dist,
                radii[i] + radii[j]))


def _radius(section, label):
    """The section's circumscribed radius about its own origin, the point the trajectory carries."""
    local = Section.from_curves(planar_local_curves(section, label, allow_3d=True))
    return max(float(np.max(np.linalg.norm(c(np.linspace(*c.domain, 257))[:, :2], axis=1))) for c in local.curves)


def _branch_sections(tree, sections, owners, names, count):
    """The section of every tree branch from ``sections`` (one for all, or one per input)."""
    given = per_entry(sections, count, "section")
    for k, sec in enumerate(given):
        if sec is None:
            raise InputError("no section given for branch %d: pick a closed sketch or wire to sweep along it" % (k + 1))
    out = []
    for b in tree.branches:
        inputs = sorted({owners[p] for p in b.pieces})
        if len({id(given[i]) for i in inputs}) > 1:
            raise InputError("branch %d (%s) runs through inputs %s with different sections: give them one section"
                             % (b.index + 1, names[b.pieces[0]], ", ".join(str(i + 1) for i in inputs)))
        out.append(given[inputs[0]])
    return out


def _branch_laws(tree, given, owners, count, read, what):
    """(law, reversed) of every tree branch from ``given`` (None, one for all, or one per input;
    ``read`` turns one into a law), or None when there is none: the law over the whole branch,
    x along its first input as drawn (``reversed`` when the tree runs that input backwards)."""
    if given is None:
        return None
    given = per_entry(given, count, what)
    laws = {}
    out = []
    for b in tree.branches:
        first = owners[b.pieces[0]]
        if first not in laws:
            try:
                laws[first] = read(given[first])
            except InputError as err:
                raise type(err)("the %s of branch %d: %s" % (what, first + 1, err))
        out.append((laws[first], bool(b.reversed[0])))
    return out


#: the general junction's branches take the UpVector frame (up: the normal of their junction's
#: plane of tangents) where they stay at least this far from that direction (degrees)
UP_MIN_ANGLE = 30.0


def _junction_up(tree, branch, run, s0, s1, samples=257):
    """The up vector of a branch of a tree off one plane: the normal of the plane of the tangents
    at its first junction (its start node, or its end node when it starts at a leaf), or None
    when the branch between s0 and s1 comes within UP_MIN_ANGLE of that direction."""
    node = tree.nodes[branch.nodes[0]]
    if node.kind == "leaf":
        node = tree.nodes[branch.nodes[1]]
    directions = np.array([e.direction for e in node.ends], float)
    up = np.linalg.svd(directions)[2][-1]
    s = np.linspace(s0, s1, samples)
    points = run.points(s)
    chords = np.diff(points, axis=0)
    chords /= np.maximum(np.linalg.norm(chords, axis=1, keepdims=True), 1e-300)
    if np.max(np.abs(chords @ up)) > np.cos(np.radians(UP_MIN_ANGLE)):
        return None
    return tuple(float(x) for x in up)


def _outward_solid(shell, geometry):
    """The solid of the sewn ``shell``, its faces pointing out. ``Part.Solid`` classifies a point
    against every face to orient it, and reading ``Volume`` to check it integrates every face:
    together a sixth of a 40-branch tree's build. GenCone knows which way is out at one point of
    its first cone (:func:`GenCone.core.cone.outward_point` on its first patch); the shell's
    faces agree with each other, so the normal there of the shell's face through that point
    tells. The shell is put into a solid as :func:`oriented_solid` does."""
    from ..core.cone import outward_point
    from .build import _box

    patch = geometry.patches[0]
    if patch.v_periodic:
        point, out, _ = outward_point(patch)
        p = FreeCAD.Vector(*point)
        scale = max(float(np.max(np.ptp(patch.poles.reshape(-1, 3), axis=0))), 1e-300)
        # the shell's face through the point (sewing makes new faces, in its own order): the
        # faces' boxes, then the point's parameters on the one or two whose box holds it
        found = None
        for face in shell.Faces:
            if face.BoundBox.isInside(p):
                u, v = face.Surface.parameter(p)
                if (face.valueAt(u, v) - p).Length <= 1e-7 * scale:
                    found = face
                    break
        if found is not None:
            n = found.normalAt(u, v)
            if n.x * out[0] + n.y * out[1] + n.z * out[2] < 0:
                shell = shell.reversed()
            box, box_shell = _box()
            solid = box.replaceShape([(box_shell, shell)])
            if solid.ShapeType == "Solid":
                return solid
    solid = Part.Solid(shell)  # (not the first cone's face first: OCC orients it)
    return solid.reversed() if solid.Volume < 0 else solid


def _limits(tree, runs, end_radii, limit_distance, names):
    """({node: limit distance}, {node: the A it was placed with}): each junction's limit
    sections at the thesis' default distance rule (VII.3.2.1.1, A = LIMIT_A), or the user's
    ``limit_distance`` checked. A junction too crowded for its sections first shrinks A within
    the thesis' bounds (LIMIT_SHARES: the limit sections closer together, never meeting) where
    no distance on its branches keeps the rule, or where its limit sections (and those of the
    junction at a branch's other end) leave less than MIN_LEFT of a branch; only then is it refused, naming the node, its
    position and what to change."""
    limits, shares = {}, {}

    def place(node, a):
        room = min(runs[e.branch].length for e in node.ends)

        def points_at(d):
            return np.array([runs[e.branch].points(np.array([d if e.at == 0 else runs[e.branch].length - d]))[0]
                             for e in node.ends])

        node_radii = [end_radii[e.branch][e.at] for e in node.ends]
        d = limit_distances(points_at, node_radii, room, a)
        if limit_distance:  # the user's distance: the limit sections must not meet (VII.3.2.1.1's first way)
            user = float(limit_distance)
            if user >= room:
                raise ValidityError(
                    "the limit distance %.4g mm is too long for the junction at (%.6g, %.6g, %.6g): its shortest "
                    "branch is %.4g mm long" % ((user,) + tuple(node.point) + (room,)))
            gap = sections_apart(points_at, node_radii, user)
            if gap <= 0:
                raise ValidityError(
                    "the limit distance %.4g mm puts the limit sections of the junction at (%.6g, %.6g, %.6g) into "
                    "each other (their circumscribed spheres overlap by %.4g mm); give at least the automatic %s" % (
                        (user,) + tuple(node.point) + (-gap, "%.4g mm" % d if d is not None else "distance")))
            return user
        return d

    def crowded(node, why):
        shortest = min(node.ends, key=lambda e: runs[e.branch].length)
        largest = max(end_radii[e.branch][e.at] for e in node.ends)
        return ValidityError(
            "the junction of %d branches at (%.6g, %.6g, %.6g) is too crowded for its sections: %s, even with its "
            "limit sections only %g of the smaller section's diameter apart (the thesis' bound A, %g by default); "
            "use smaller sections there (the largest reaches %.4g mm from its branch), longer branches (the "
            "shortest, branch %d (%s), is %.4g mm long) or wider angles between them" % (
                node.valence, *node.point, why, LIMIT_SHARES[-1], LIMIT_SHARES[0], largest, shortest.branch + 1,
                names[tree.branches[shortest.branch].pieces[0]], runs[shortest.branch].length))

    for node in tree.junctions:
        for a in LIMIT_SHARES:
            d = place(node, a)
            if d is not None or limit_distance:
                break
        if d is None:
            raise crowded(node, "its limit sections would run into each other on branches this short")
        limits[node.index], shares[node.index] = d, a
    if limit_distance:
        return limits, shares
    # a branch between two junctions keeps MIN_LEFT of itself for its cone: else both junctions
    # shrink A a step, until they fit or cannot shrink further
    for _ in range(len(LIMIT_SHARES)):
        short = [b for b in tree.branches if runs[b.index].length - limits.get(b.nodes[0], 0.0) -
                 limits.get(b.nodes[1], 0.0) < MIN_LEFT * runs[b.index].length]
        if not short:
            break
        for n in sorted({n for b in short for n in b.nodes if n in limits}):  # (each a step at a time)
            k = LIMIT_SHARES.index(shares[n])
            if k + 1 < len(LIMIT_SHARES):
                d = place(tree.nodes[n], LIMIT_SHARES[k + 1])
                if d is not None:
                    limits[n], shares[n] = d, LIMIT_SHARES[k + 1]
    for b in tree.branches:
        s0, s1 = limits.get(b.nodes[0], 0.0), runs[b.index].length - limits.get(b.nodes[1], 0.0)
        if s1 - s0 < MIN_LEFT * runs[b.index].length:
            node = tree.nodes[max(b.nodes, key=lambda n: limits.get(n, 0.0))]
            both = all(n in limits for n in b.nodes)
            raise crowded(node, "its limit sections%s leave %.4g mm of the %.4g mm of branch %d (%s) for its cone" % (
                " and those of the junction at the other end" if both else "", max(s1 - s0, 0.0),
                runs[b.index].length, b.index + 1, names[b.pieces[0]]))
    return limits, shares


def branched_shape(branches, section, tolerance=1e-3, profiles=None, limit_distance=None, twists=None):
    """(solid, report) of the branched cone along ``branches`` (shapes or objects: edges, wires,
    sketches; their ends meeting at the nodes) with ``section`` (a closed planar wire, or a list
    of one per input of ``branches``) swept along every branch. ``report`` holds the tree, each
    junction's limit distance and its faces. Raises TrajectoryError / ValidityError with the
    node named. ``limit_distance`` (mm, None or 0: automatic, the A min(D) rule) places every
    junction's limit sections at that distance from the node instead, checked: their
    circumscribed spheres must not meet. ``profiles`` and ``twists``: None, one for all or one
    per input, as make_cone takes them, x along the branch as its first input is drawn.

    A tree in one plane with one section for all closes its junctions with planar holes
    (:func:`GenCone.core.branching.planar_y_junction`, every section placed the same way about
    the plane); any other tree with the general junction (:func:`GenCone.core.branching.y_junction`,
    rotation-minimizing frames)."""
    edges, names, owners = _edges_of(branches)
    pieces = [edge_to_nurbs(e) for e in edges]
    tree = branch_tree(pieces, names)
    if not tree.junctions:
        raise TrajectoryError("the trajectory does not branch: sweep it with a GeneralizedCone (GenCone.make_cone)")
    size = max(float(np.max(np.ptp(np.concatenate([p.poles for p in pieces]), axis=0))), 1e-300)
    normal, off = _plane_normal(pieces, size)
    per_branch = _branch_sections(tree, section, owners, names, len(branches))
    from .inputs import profile_law, twist_law

    laws = _branch_laws(tree, profiles, owners, len(branches), profile_law, "profile")
    turns = _branch_laws(tree, twists, owners, len(branches), twist_law, "twist")
    planar = off <= 1e-9 * size and len({id(x) for x in per_branch}) == 1 and laws is None and turns is None
    radii = [_radius(sec, "section of branch %d" % (b.index + 1)) for sec, b in zip(per_branch, tree.branches)]
    runs = [_Branch(b, pieces) for b in tree.branches]
    # a profile scales its branch's section: the limit distances take its largest scale on the
    # half of the branch at each node, the tubes' test its largest anywhere
    end_radii = [[r, r] for r in radii]
    if laws is not None:
        for k, (law, rev) in enumerate(laws):
            whole = PartProfile(law, 0.0, 1.0, rev, name="profile of branch %d" % (k + 1))
            end_radii[k] = [radii[k] * whole.largest(0.0, 0.5), radii[k] * whole.largest(0.5, 1.0)]
            radii[k] *= whole.largest()
    limits, shares = _limits(tree, runs, end_radii, limit_distance, names)
    _require_apart(tree, runs, limits, radii, names)
    faces, cones, ray_cones, ends_of = [], [], [], {n.index: [] for n in tree.junctions}
    owner_of = {n.index: [] for n in tree.junctions}  # (branch, end) of each of a node's JunctionEnds
    end_patches = {n.index: [] for n in tree.junctions}
    for b, run in zip(tree.branches, runs):
        s0 = limits.get(b.nodes[0], 0.0)
        s1 = run.length - limits.get(b.nodes[1], 0.0)
        if s1 - s0 <= 1e-6 * run.length:
            raise ValidityError(
                "branch %d (%s) is too short for the limit sections of its junctions (%.4g mm of %.4g mm left)" % (
                    b.index + 1, names[b.pieces[0]], s1 - s0, run.length))
        # every section placed the same way about the plane (its binormal the plane's normal), so
        # that the sections' B-splines reach the same height above and below it at their extremes
        if planar:
            spec = cone_spec(run.wire(s0, s1), per_branch[b.index], frame="UpVector",
                             up=tuple(float(x) for x in normal), tolerance=tolerance, solid=True)
        else:
            # the frame set from the junction (VII.2.2): the binormal kept closest to the normal of
            # the plane of the tangents at the branch's first junction, where the branch never runs
            # within UP_MIN_ANGLE of it; else rotation-minimizing
            up = _junction_up(tree, b, run, s0, s1)
            spec = cone_spec(run.wire(s0, s1), per_branch[b.index], frame="UpVector" if up is not None else
                             "RotationMinimizing", up=up, tolerance=tolerance, solid=True)
            if laws is not None:  # the branch's profile over the stretch between its limit sections
                law, rev = laws[b.index]
                spec = dataclasses.replace(spec, profile=PartProfile(law, s0 / run.length, s1 / run.length, rev,
                                                                     name="profile of branch %d" % (b.index + 1)))
            if turns is not None:  # and its twist, along the trajectory
                law, rev = turns[b.index]
                spec = dataclasses.replace(spec, twist=PartTwist(law, s0 / run.length, s1 / run.length, rev),
                                           twist_along="Trajectory")
        prepared = prepare(spec)
        try:  # each branch's cone passes the validity check as a single cone does
            require_valid(spec, (), prepared)
        except ValidityError as err:
            raise ValidityError("branch %d (%s): %s" % (b.index + 1, names[b.pieces[0]], err), err.findings)
        geometry = build_cone(spec, prepared)
        for at, s in ((0, s0), (1, s1)):
            if b.nodes[at] not in limits:
                continue
            if at == 0:
                geometry.start_cap = "none"
            else:
                geometry.end_cap = "none"
            patches = [p for p in geometry.patches if p.u_range == geometry.segments[-at]]
            if len(patches) != 1 or not patches[0].v_periodic:
                raise ValidityError("a junction takes a section of one closed smooth edge (a circle, an ellipse) for now")
            end_patches[b.nodes[at]].append((patches[0], at))
            row, cross, cross2 = patch_end(patches[0], at, second=True)
            center, tangent = run.point_tangent(s)
            if at == 1:
                cross = Nurbs(cross.degree, cross.knots, -cross.poles)
                tangent = -tangent
            ends_of[b.nodes[at]].append(JunctionEnd(row, cross, center, tangent, cross2))
            owner_of[b.nodes[at]].append((b.index, at))
        cones.append(geometry)
        ray_cones.append((spec, (b.nodes[0] not in limits, b.nodes[1] not in limits)))
    junctions = {}
    paced = {}  # (branch, end): the section parameters of the arcs its junction's bridges walk at a pace
    for node in tree.junctions:
        if planar:
            junction = planar_y_junction(ends_of[node.index], normal, node.point, node.kind == "tangent")
            count = junction_crossings(junction, end_patches[node.index])
            if count:
                raise ValidityError(
                    "the junction at (%.6g, %.6g, %.6g) cannot be closed: its patches run into each other or into a "
                    "branch (%d crossing facets); give the branches more room at the node (a wider angle between "
                    "them, smaller sections)" % (tuple(node.point) + (count,)))
        else:
            junction = y_junction(ends_of[node.index], node.point, neighbours=end_patches[node.index])
        junctions[node.index] = junction
        for bridge, pace in zip(junction.bridges, junction.paces or [None] * len(junction.bridges)):
            pieces, splits = _bridge_faces(bridge)
            faces += pieces
            if pace is not None:
                paced.setdefault(owner_of[node.index][pace.end], []).append((pace.section(), splits))
        if junction.fills is None:
            faces += [_hole_face(h) for h in junction.holes]
        else:
            faces += [_quad_face(q) for f in junction.fills for q in f.quads]
    for b, geometry in zip(tree.branches, cones):
        ends = {at: paced[b.index, at] for at in (0, 1) if (b.index, at) in paced}
        faces += cone_shape(geometry, solid=False, paced=ends).Faces
    shell, count = _sewn_shell(faces)
    if shell is None:
        raise ValidityError("GenCone defect: the branched cone's %d faces did not sew into one shell (%d pieces)"
                            % (len(faces), count))
    solid = _outward_solid(shell, cones[0])
    return solid, {"tree": tree, "limits": limits, "limit_shares": shares, "junctions": junctions, "cones": cones,
                   "faces": len(faces), "rays": _ray_union(ray_cones, junctions)}


def _ray_union(ray_cones, junctions):
    """The branched cone's exact surface for rays (:class:`GenCone.core.raycast.Union`): every
    branch's exact cone without the caps its junctions replace, every junction's bridges and
    hole-fill quads (its exact surfaces: the faces are these patches) or planar holes."""
    from ..core.raycast import Patch, Region, Union

    patches, regions = [], []
    for junction in junctions.values():
        for degree, knots, poles in junction.bridges:
            order = np.asarray(poles).shape[1]
            patches.append(Patch(degree, np.asarray(knots, float), order - 1, np.r_[[0.0] * order, [1.0] * order],
                                 np.asarray(poles, float)))
        if junction.fills is None:
            regions += [Region(h) for h in junction.holes]
        else:
            for f in junction.fills:
                for q in f.quads:
                    m = np.asarray(q).shape[0]
                    k = np.r_[[0.0] * m, [1.0] * m]
                    patches.append(Patch(m - 1, k, m - 1, k, np.asarray(q, float)))
    return Union(ray_cones, patches, regions)
