"""The ConeJunction document object: two generalized cones joined into one C2 surface
(thesis III.2.3.1). Like GeneralizedCone, the proxy is thin and keeps no state."""

from ..core.errors import InputError
from .cone import inputs_of
from .properties import ensure_property, recompute_error, report_failure

SCHEMA = 1


def _cone_inputs(obj, role):
    if obj is None:
        raise InputError("no %s cone given: link a GeneralizedCone" % role)
    if getattr(getattr(obj, "Proxy", None), "Type", None) != "GeneralizedCone":
        raise InputError("the %s of a junction must be a GeneralizedCone, %s is not" % (role, obj.Label))
    return inputs_of(obj)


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
        from ..core.cone import join_cones
        from ..occ import cone_shape, cone_spec, occ_guard

        try:
            first = cone_spec(**_cone_inputs(obj.First, "first"))
            second = cone_spec(**_cone_inputs(obj.Second, "second"))
            tol = obj.Tolerance.Value or None
            geometry = join_cones(first, second, tol)
            shape = cone_shape(geometry, solid=first.solid)
            # the bridge is an interpolation no validity check sees before it is built: OCC's
            # full check judges it
            occ_guard(shape, "the joined solid: the bridge between the two cones runs into one of them or into "
                               "itself; place the second cone's start ahead of the first cone's end, in the direction "
                               "it leaves, with room for the bend")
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
