"""FreeCAD shapes to core inputs: edges and wires as exact NURBS, in the right coordinates.

``Shape.toNurbs()`` (BRepBuilderAPI_NurbsConvert) gives the exact rational form of lines,
arcs, circles, ellipses and of B-spline and Bezier edges; ``Curve.toBSpline()`` would only
approximate circles, so it is not used.
"""

import numpy as np

import FreeCAD
import Part

from ..core.bspline import Nurbs
from ..core.path import CircularArc
from ..core.errors import InputError, NonPlanarSectionError, TrajectoryError, ZeroLengthError

_TOL = 1e-7


def vec(p):
    return np.array([p.x, p.y, p.z], dtype=float)


def edge_to_nurbs(edge, start=None):
    """The edge as a clamped :class:`Nurbs` in global coordinates.

    ``start`` (a point) orients it: the result begins at the end of the edge nearer to it.
    """
    try:
        own = edge.Curve
    except Exception:  # noqa: BLE001 - a curve Part cannot hand out: NurbsConvert below
        own = None
    # a B-spline edge is used as it is (OCC's NurbsConvert copies the whole edge; under the
    # FreeCAD 1.0 GUI its result once had no curve to read for a 120-pole interpolated spline)
    converted = edge if isinstance(own, Part.BSplineCurve) else edge.toNurbs().Edges[0]
    curve = (own if converted is edge else converted.Curve).copy()
    first, last = converted.FirstParameter, converted.LastParameter
    if curve.isPeriodic():
        curve.setNotPeriodic()
    if abs(first - curve.FirstParameter) > 1e-12 or abs(last - curve.LastParameter) > 1e-12:
        curve.segment(first, last)
    knots = np.repeat(curve.getKnots(), curve.getMultiplicities())
    # a curve made not periodic keeps one knot outside each end of its domain (a circle: [-a,
    # 0, 0, a, ...]); where the domain's end knot is there degree times, that knot does not
    # act inside the domain (N_0 = (t_p+1 - u) / (t_p+1 - t_1) N_1,p-1 there), so the curve is
    # clamped by moving it onto the end: its end points are then its end poles
    p = curve.Degree
    if knots[0] < knots[1] == knots[p]:
        knots[0] = knots[1]
    if knots[-1] > knots[-2] == knots[-p - 1]:
        knots[-1] = knots[-2]
    poles = np.array([tuple(pole) for pole in curve.getPoles()], dtype=float)
    weights = np.array(curve.getWeights()) if curve.isRational() else None
    nurbs = Nurbs(curve.Degree, knots, poles, weights)
    if start is not None:
        a, b = nurbs.ends()
        if np.linalg.norm(b - start) < np.linalg.norm(a - start):
            nurbs = nurbs.reversed()
    return nurbs


def shape_of(obj):
    """The Part shape of a document object, a Part shape, or a (object, [sub-names]) link."""
    if isinstance(obj, tuple) and len(obj) == 2:
        base, subs = obj
        shape = shape_of(base)
        subs = [s for s in (subs or []) if s]
        if not subs:
            return shape
        try:
            return Part.Compound([shape.getElement(s) for s in subs])
        except Exception:
            raise InputError("%s has no sub-element %s" % (getattr(base, "Label", base), ", ".join(subs)))
    if isinstance(obj, Part.Shape):
        return obj
    shape = getattr(obj, "Shape", None)
    if shape is None:
        raise InputError("%r is not a shape or an object with a shape" % (obj,))
    return shape


def single_wire(shape, what):
    """The one wire a trajectory, section or profile must be, with edges in order."""
    if shape is None or shape.isNull() or not shape.Edges:
        raise InputError("the %s is empty: it has no edge" % what)
    if shape.ShapeType == "Face":
        if len(shape.Wires) > 1:
            raise InputError("the %s face has holes: use a face or sketch with one closed outline" % what)
        return shape.OuterWire
    if shape.ShapeType == "Wire":
        return shape
    if len(shape.Wires) == 1 and len(shape.Wires[0].Edges) == len(shape.Edges):
        return shape.Wires[0]
    edges = shape.Edges
    groups = Part.sortEdges(edges) if hasattr(Part, "sortEdges") else Part.__sortEdges__(edges)
    if groups and isinstance(groups[0], list):
        if len(groups) > 1:
            raise InputError(
                "the %s is made of %d separate pieces: it must be one connected chain of edges" % (what, len(groups))
            )
        edges = groups[0]
    else:
        edges = groups
    try:
        return Part.Wire(edges)
    except Exception as err:
        raise InputError("the %s edges do not form one connected wire (%s)" % (what, err))


def wire_to_nurbs(wire, what, with_edges=False):
    """Ordered, consistently oriented NURBS of a wire, in global coordinates (and, with
    ``with_edges``, the edges they come from)."""
    edges = wire.OrderedEdges
    vertices = wire.OrderedVertexes
    curves, used = [], []
    for i, edge in enumerate(edges):
        if edge.Length <= _TOL:
            continue
        start = vec(vertices[i].Point) if i < len(vertices) else None
        curves.append(edge_to_nurbs(edge, start))
        used.append(edge)
    if not curves:
        raise ZeroLengthError(
            "the %s has zero length (%.3g mm): draw it longer than %g mm" % (what, wire.Length, _TOL)
        )
    return (curves, used) if with_edges else curves



def local_frame(shape, curves, what, allow_3d=False):
    """Origin and rotation (rows = local axes) of the plane a planar wire is drawn in.

    The shape's own placement when the wire lies in its XY plane (a sketch, a Draft object);
    otherwise the plane OCC finds through the wire, with its origin at the point of that plane
    nearest to the placement's origin.
    """
    placement = shape.Placement
    rot = np.array(placement.Rotation.toMatrix().A, dtype=float).reshape(4, 4)[:3, :3]
    origin = vec(placement.Base)
    poles = np.concatenate([c.poles for c in curves])
    size = max(1.0, float(np.ptp(poles, axis=0).max()))
    z = (poles - origin) @ rot[:, 2]
    if np.all(np.abs(z) <= 1e-7 * size):
        return origin, rot.T
    try:
        plane = shape.findPlane()
    except Exception:
        plane = None
    if plane is None and allow_3d:
        return origin, rot.T  # a 3D section, in its placement's coordinates (third profile)
    if plane is None:
        raise NonPlanarSectionError(
            "the %s is not planar: draw it in one plane (a sketch), its points are up to %.3g mm off its XY plane"
            % (what, float(np.abs(z).max()))
        )
    normal = vec(plane.Axis)
    if normal @ rot[:, 2] < 0:
        normal = -normal
    point = vec(plane.Position)
    base = origin - ((origin - point) @ normal) * normal
    x = rot[:, 0] - (rot[:, 0] @ normal) * normal
    if np.linalg.norm(x) < 1e-6:
        x = rot[:, 1] - (rot[:, 1] @ normal) * normal
    x /= np.linalg.norm(x)
    y = np.cross(normal, x)
    return base, np.array([x, y, normal])


def to_local(curves, origin, rows):
    """Curves expressed in the local frame (rows = local axes in global coordinates)."""
    return [c.transformed(rows, -rows @ origin) for c in curves]


def planar_local_curves(obj, what, allow_3d=False):
    """A planar wire's curves in the coordinates of its own plane (x, y, z=0); with ``allow_3d``
    a non-planar wire is given in its placement's coordinates instead. Circles and arcs of
    circles are marked as such (:meth:`CircularArc.known`), from OCC's own geometry."""
    shape = shape_of(obj)
    wire = single_wire(shape, what)
    curves, edges = wire_to_nurbs(wire, what, with_edges=True)
    origin, rows = local_frame(shape, curves, what, allow_3d)
    if len(edges) == 1:
        curves = [_periodic_of(edges[0]) or curves[0]]
    local = to_local(curves, origin, rows)
    for curve, edge in zip(local, edges):
        _mark_circle(curve, edge, origin, rows)
    return local


def _periodic_of(edge):
    """A closed edge on the whole of a periodic polynomial B-spline (a closed spline drawn in the
    sketcher) as the core's unwrapped periodic :class:`Nurbs` (its poles, the first ``degree``
    repeated; OCC's flat knots continued by the period), in global coordinates; None for any
    other edge. :func:`edge_to_nurbs` clamps periodic curves, which leaves a section a seam
    where it closes and the junctions of a branched cone no way round it."""
    curve = edge.Curve
    if not isinstance(curve, Part.BSplineCurve) or not curve.isPeriodic() or curve.isRational():
        return None
    period = curve.LastParameter - curve.FirstParameter
    if abs(edge.LastParameter - edge.FirstParameter - period) > 1e-12 * max(1.0, abs(period)):
        return None
    p, n = curve.Degree, curve.NbPoles
    knots = list(curve.KnotSequence)
    while len(knots) < n + 2 * p + 1:
        knots.append(knots[len(knots) - n] + period)
    poles = np.array([tuple(q) for q in curve.getPoles()], dtype=float)
    nurbs = Nurbs(p, np.array(knots[:n + 2 * p + 1]), np.concatenate([poles, poles[:p]]), None, True)
    lo, hi = nurbs.domain
    if abs(lo - curve.FirstParameter) > 1e-9 * max(1.0, abs(period)) or \
            abs(hi - curve.LastParameter) > 1e-9 * max(1.0, abs(period)):
        return None
    if edge.Orientation == "Reversed":
        nurbs = nurbs.reversed()
    return nurbs


def _mark_circle(curve, edge, origin, rows):
    """Tell the core that ``curve`` (an edge's NURBS in local coordinates) is an arc of a circle,
    when OCC says the edge is one: the test of :meth:`CircularArc.of` samples the curve (0.6 ms
    for a circle, FreeCAD's most common section)."""
    circle = edge.Curve
    if not isinstance(circle, Part.Circle):
        return
    CircularArc.known(curve, rows @ (vec(circle.Center) - origin), rows @ vec(circle.Axis), circle.Radius,
                      abs(edge.LastParameter - edge.FirstParameter))


def trajectory_curves(obj):
    shape = shape_of(obj)
    if shape is None or shape.isNull() or not shape.Edges:
        raise TrajectoryError("the trajectory is empty: it has no edge")
    return wire_to_nurbs(single_wire(shape, "trajectory"), "trajectory")


def app_vector(p):
    return FreeCAD.Vector(float(p[0]), float(p[1]), float(p[2]))
