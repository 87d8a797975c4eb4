"""The BranchedCone document object: a section swept along every branch of a tree of
trajectories (one for all, or one per branch), the junctions closed G1 (thesis VII; GenCone.occ.branched). Like GeneralizedCone,
the proxy is thin and keeps no state: everything is found again from the properties."""

from ..core.errors import InputError
from .properties import ensure_property, report_failure

SCHEMA = 1


def branch_inputs(obj):
    """The branches as (object, [sub-element names]) links, whole objects as (object, [])."""
    links = []
    for base, subs in obj.Branches:
        links.append((base, [s for s in (subs if isinstance(subs, (list, tuple)) else [subs]) if s]))
    if not links:
        raise InputError("no branch given: link the edges, wires or sketches of the tree in Branches")
    return links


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
        ensure_property(obj, "App::PropertyLength", "Tolerance", "BranchedCone",
                        "Largest distance between each branch's surface and its exact cone (mm)", 0.001)
        ensure_property(obj, "App::PropertyString", "Status", "Result",
                        "OK, or why the last recompute failed (the shape is then the last good one)", "", read_only=True)
        ensure_property(obj, "App::PropertyInteger", "Junctions", "Result", "Y junctions closed", 0, read_only=True)
        ensure_property(obj, "App::PropertyFloatList", "LimitDistances", "Result",
                        "Each junction's limit sections: their distance from the node along the branches (mm)",
                        read_only=True)
        ensure_property(obj, "App::PropertyInteger", "Schema", "Result",
                        "Version of GenCone's property set in this object", SCHEMA, hidden=True)

    def onDocumentRestored(self, obj):
        self.set_properties(obj)
        obj.Schema = SCHEMA

    def execute(self, obj):
        from ..occ.branched import branched_shape
        from ..occ.guard import brep_guard

        try:
            sections = list(obj.Sections) if obj.Sections else obj.Section
            shape, report = branched_shape(branch_inputs(obj), sections, tolerance=float(obj.Tolerance.Value) or 1e-3)
            # every branch, the branches' clearance and every junction's patches were checked
            # before the solid was sewn: the recompute pays only for BRepCheck, as a cone's does
            brep_guard(shape)
        except Exception as err:
            err = self.last_error = report_failure(obj, err)
            raise err
        self.last_error = None
        obj.Shape = shape
        obj.Status = "OK"
        obj.Junctions = len(report["junctions"])
        obj.LimitDistances = [float(report["limits"][k]) for k in sorted(report["limits"])]

    def dumps(self):
        return None

    def loads(self, state):
        return None

    __getstate__ = dumps
    __setstate__ = loads
