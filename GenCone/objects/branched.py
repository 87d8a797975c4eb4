"""The BranchedCone document object: a section swept along every branch of a tree of
trajectories (one for all, or one per branch), the junctions closed G1 (thesis VII; GenCone.occ.branched). Like GeneralizedCone,
the proxy is thin and keeps no state: everything is found again from the properties."""

from ..core.errors import InputError
from .properties import ensure_property, recompute_error, report_failure

SCHEMA = 1


def branch_inputs(obj):
    """The branches as (object, [sub-element names]) links, whole objects as (object, [])."""
    links = []
    for base, subs in obj.Branches:
        links.append((base, [s for s in (subs if isinstance(subs, (list, tuple)) else [subs]) if s]))
    if not links:
        raise InputError("no branch given: link the edges, wires or sketches of the tree in Branches")
    return links


def _branch_laws(obj, kind, values_name, default):
    """One law per entry of Branches in make_branched_cone's terms (points, or a number from
    ``values_name``) from the ``kind`` ("Profile", "Twist") properties, or None when they set
    none; a profile's curves (ProfileCurves) override."""
    count = len(obj.Branches)
    values = list(getattr(obj, values_name, []) or [])
    counts = list(getattr(obj, kind + "PointCounts", []) or [])
    curves = list(getattr(obj, "ProfileCurves", []) or []) if kind == "Profile" else []
    owners = list(getattr(obj, "ProfileCurveBranches", []) or []) if kind == "Profile" else []
    if not (values or counts or curves):
        return None
    for name, given in ((values_name, values), (kind + "PointCounts", counts)):
        if given and len(given) != count:
            raise InputError("%s has %d entries for %d entries of Branches: give one per branch" % (name, len(given), count))
    if len(owners) != len(curves) or any(not 1 <= k <= count for k in owners):
        raise InputError("ProfileCurveBranches must name the entry of Branches (1 to %d) of each of ProfileCurves"
                         % count)
    points = [(v.x, v.y) for v in getattr(obj, kind + "Points")]
    if sum(counts) != len(points):
        raise InputError("%sPointCounts adds up to %d but %sPoints has %d points" % (kind, sum(counts), kind, len(points)))
    out, start = [], 0
    for k in range(count):
        n = counts[k] if counts else 0
        out.append(points[start:start + n] if n else (values[k] if values else default))
        start += n
    for curve, k in zip(curves, owners):
        out[k - 1] = curve
    return out


def branch_profiles(obj):
    """The profiles, one per entry of Branches (a curve, points or a scale), from the Profile*
    properties; None when they set none."""
    return _branch_laws(obj, "Profile", "ProfileScales", 1.0)


def branch_twists(obj):
    """The twists, one per entry of Branches (points or a total angle), from the Twist*
    properties; None when they set none."""
    return _branch_laws(obj, "Twist", "TwistAngles", 0.0)


class BranchedCone:
    Type = "BranchedCone"
    #: the error of the last failed recompute (make_branched_cone raises it), None after a good one
    last_error = None

    def __init__(self, obj):
        obj.Proxy = self
        self.set_properties(obj)

    def set_properties(self, obj):
        ensure_property(obj, "App::PropertyLinkSubList", "Branches", "BranchedCone",
                        "The tree's trajectories: edges, wires or sketches whose ends meet at the nodes")
        ensure_property(obj, "App::PropertyLink", "Section", "BranchedCone",
                        "The closed planar section swept along every branch (one closed smooth edge, e.g. a circle)")
        ensure_property(obj, "App::PropertyLinkList", "Sections", "BranchedCone",
                        "One section per entry of Branches, in their order (empty: Section along every branch)")
        ensure_property(obj, "App::PropertyFloatList", "ProfileScales", "Profiles",
                        "A constant scale of the section per entry of Branches (empty: 1 for all); overridden by "
                        "ProfilePoints and ProfileCurves")
        ensure_property(obj, "App::PropertyVectorList", "ProfilePoints", "Profiles",
                        "The (x, y) points of the profiles, one branch after the other (ProfilePointCounts says "
                        "how many each entry of Branches takes); x from 0 to 1 along the branch as drawn")
        ensure_property(obj, "App::PropertyIntegerList", "ProfilePointCounts", "Profiles",
                        "How many of ProfilePoints each entry of Branches takes (0: none)")
        ensure_property(obj, "App::PropertyLinkList", "ProfileCurves", "Profiles",
                        "Profile curves drawn in XY (x from 0 to 1 along the branch, y the scale)")
        ensure_property(obj, "App::PropertyIntegerList", "ProfileCurveBranches", "Profiles",
                        "The entry of Branches (1, 2, ...) each of ProfileCurves belongs to")
        ensure_property(obj, "App::PropertyFloatList", "TwistAngles", "Twists",
                        "The total twist (degrees) of the section along each entry of Branches (empty: none); "
                        "overridden by TwistPoints")
        ensure_property(obj, "App::PropertyVectorList", "TwistPoints", "Twists",
                        "The (x, degrees) points of the twists, one branch after the other (TwistPointCounts says "
                        "how many each entry of Branches takes); x from 0 to 1 along the branch as drawn")
        ensure_property(obj, "App::PropertyIntegerList", "TwistPointCounts", "Twists",
                        "How many of TwistPoints each entry of Branches takes (0: none)")
        ensure_property(obj, "App::PropertyLength", "LimitDistance", "BranchedCone",
                        "Distance of every junction's limit sections from its node (mm); 0: automatic, the "
                        "smallest at which any two are the smaller section's radius apart", 0.0)
        ensure_property(obj, "App::PropertyLength", "Tolerance", "BranchedCone",
                        "Largest distance between each branch's surface and its exact cone (mm)", 0.001)
        ensure_property(obj, "App::PropertyString", "Status", "Result",
                        "OK, or why the last recompute failed (the shape is then the last good one)", "", read_only=True)
        ensure_property(obj, "App::PropertyInteger", "Junctions", "Result", "junctions closed (any valence)", 0, read_only=True)
        ensure_property(obj, "App::PropertyFloatList", "LimitDistances", "Result",
                        "Each junction's limit sections: their distance from the node along the branches (mm)",
                        read_only=True)
        ensure_property(obj, "App::PropertyInteger", "Schema", "Result",
                        "Version of GenCone's property set in this object", SCHEMA, hidden=True)

    def onDocumentRestored(self, obj):
        self.set_properties(obj)
        obj.Schema = SCHEMA

    def execute(self, obj):
        from ..occ.guard import brep_guard

        try:
            shape, report = build_branched(obj)
            # every branch, the branches' clearance and every junction's patches were checked
            # before the solid was sewn: the recompute pays only for BRepCheck, as a cone's does
            brep_guard(shape)
        except Exception as err:
            err = self.last_error = report_failure(obj, err)
            raise recompute_error(obj, err) from None
        self.last_error = None
        obj.Shape = shape
        obj.Status = "OK"
        obj.Junctions = len(report["junctions"])
        obj.LimitDistances = [float(report["limits"][k]) for k in sorted(report["limits"])]
        self.rays = report["rays"]  # its exact surface for GenCone.intersect_ray (kept in memory only)

    def dumps(self):
        return None

    def loads(self, state):
        return None

    __getstate__ = dumps
    __setstate__ = loads


def build_branched(obj):
    """(shape, report) of a BranchedCone object's inputs (:func:`GenCone.occ.branched.branched_shape`)."""
    from ..occ.branched import branched_shape

    sections = list(obj.Sections) if obj.Sections else obj.Section
    return branched_shape(branch_inputs(obj), sections, tolerance=float(obj.Tolerance.Value) or 1e-3,
                          profiles=branch_profiles(obj), twists=branch_twists(obj),
                          limit_distance=float(getattr(obj, "LimitDistance", 0.0) or 0.0) or None)
