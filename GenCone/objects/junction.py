"""The ConeJunction document object: the end of one generalized cone joined smoothly to the
start of another, by a bridge G1 to both cones as they are (:mod:`GenCone.core.joining`, any
trajectories, G1 vertices before the end included) or by one C2 surface through both
(thesis III.2.3.1, smooth cones only). Like GeneralizedCone, the proxy is thin and keeps no state."""

from ..core.errors import InputError
from .cone import inputs_of
from .properties import ensure_enumeration, ensure_property, recompute_error, report_failure

#: 1: first release (one C2 surface). 2: Method and Tension; objects saved before get Method
#: "Concatenation", so they reopen with the shape they had.
SCHEMA = 2
METHODS = ("Bridge", "Concatenation")


def _cone_inputs(obj, role):
    if obj is None:
        raise InputError("no %s cone given: link a GeneralizedCone" % role)
    if getattr(getattr(obj, "Proxy", None), "Type", None) != "GeneralizedCone":
        raise InputError("the %s of a junction must be a GeneralizedCone, %s is not" % (role, obj.Label))
    return inputs_of(obj)


def join_geometry(first, second, tolerance, method="Bridge", tension=1.0):
    """The joined :class:`ConeGeometry` of two ConeSpecs by ``method``."""
    if method == "Bridge":
        from ..core.joining import bridge_cones

        return bridge_cones(first, second, tolerance, tension)
    if method == "Concatenation":
        from ..core.cone import join_cones

        return join_cones(first, second, tolerance)
    raise InputError("the junction's Method must be one of %s, got %r" % (", ".join(METHODS), method))


class ConeJunction:
    Type = "ConeJunction"

    def __init__(self, obj):
        obj.Proxy = self
        self.set_properties(obj)

    def set_properties(self, obj):
        ensure_property(obj, "App::PropertyLink", "First", "Junction", "The cone whose end is joined")
        ensure_property(obj, "App::PropertyLink", "Second", "Junction", "The cone whose start is joined")
        ensure_property(obj, "App::PropertyLength", "Tolerance", "Junction",
                        "Largest distance between the surface and the two cones' sampled sections (0: the "
                        "smaller of the cones' tolerances)", 0.0)
        old = "Method" not in obj.PropertiesList and "Status" in obj.PropertiesList
        ensure_enumeration(obj, "Method", "Junction",
                           "Bridge: both cones as they are, whatever their trajectories have before the joined "
                           "ends, and a bridge joined G1 to both. Concatenation: one C2 surface through both cones' "
                           "point matrices (thesis III.2.3.1); both cones must be smooth", METHODS, "Bridge")
        if old:
            obj.Method = "Concatenation"
        ensure_property(obj, "App::PropertyFloat", "Tension", "Junction",
                        "Length of the bridge's tangents, 1 the natural one (the gap's chord): lower bends "
                        "tighter near the gap, higher sweeps further out of each cone (Method Bridge)", 1.0)
        ensure_property(obj, "App::PropertyString", "Status", "Result",
                        "OK, or why the last recompute failed (the shape is then the last good one)", "", read_only=True)
        ensure_property(obj, "App::PropertyInteger", "Samples", "Result",
                        "Rows of the concatenated point matrix", 0, read_only=True)
        ensure_property(obj, "App::PropertyInteger", "Schema", "Result",
                        "Version of GenCone's property set in this object", SCHEMA, hidden=True)

    def onDocumentRestored(self, obj):
        self.set_properties(obj)
        obj.Schema = SCHEMA

    def execute(self, obj):
        from ..core.errors import ValidityError
        from ..core.joining import bridge_crossings
        from ..core.validity import require_valid
        from ..occ import brep_guard, cone_shape, cone_spec, occ_guard
        from .cone import warned_rules

        fault = ("the joined solid: the bridge between the two cones runs into one of them or into itself, or the "
                 "cones into each other; place the second cone's start ahead of the first cone's end, in the direction "
                 "it leaves, with room for the bend, and the cones apart")
        try:
            first = cone_spec(**_cone_inputs(obj.First, "first"))
            second = cone_spec(**_cone_inputs(obj.Second, "second"))
            # each cone is built again as it is alone: it must be valid alone, by its own rules
            warned = False
            for spec, cone, role in ((first, obj.First, "first"), (second, obj.Second, "second")):
                try:
                    findings = require_valid(spec, warned_rules(getattr(cone, "Checks", [])))
                except ValidityError as err:
                    raise ValidityError("the %s cone, %s: %s" % (role, cone.Label, err), err.findings) from None
                warned = warned or any(f.severity == "warning" for f in findings)
            tol = obj.Tolerance.Value or None
            geometry = join_geometry(first, second, tol, obj.Method, obj.Tension)
            shape = cone_shape(geometry, solid=first.solid)
            if obj.Method == "Bridge" and not warned:
                # the cones are valid alone and the bridge is G1 to both by construction: what is
                # left is the bridge running through itself or a cone, or the cones through each
                # other (their sides, or one through the other's planar cap), which a fine grid of
                # the faces sees (core.joining.bridge_crossings)
                crossings = bridge_crossings(geometry)
                if crossings:
                    raise ValidityError("%s (%d crossings on a fine grid)" % (fault, crossings))
                brep_guard(shape, fault)
            else:
                # the thesis' one C2 surface through both cones' point matrices is no cone's, so no
                # rule judged it, and a cone built although a downgraded rule warned is vouched
                # for by no rule: OCC's full check judges those
                occ_guard(shape, fault)
        except Exception as err:
            raise recompute_error(obj, report_failure(obj, err)) from None
        obj.Shape = shape
        obj.Status = "OK"
        obj.Samples = geometry.samples

    def dumps(self):
        return None

    def loads(self, state):
        return None

    __getstate__ = dumps
    __setstate__ = loads
