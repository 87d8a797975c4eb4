"""The macro API: ``GenCone.make_cone(...)`` builds a parametric generalized cone in a document."""

import FreeCAD
import Part

from .core.cone import validate
from .core.errors import GenConeError, InputError
from .core.validity import INPUT_RULE, RULES, Finding, check_spec
from .core.quaternion import to_angles_nbt
from .objects.cone import GeneralizedCone, inputs_of
from .occ import build_shape
from .objects.properties import restore_traceback_limit
from .occ.inputs import cone_spec, fitting_units, law_input, orientation_law


def _as_document_input(doc, value, name, created):
    """Document objects (or (object, [sub-names])) stay; Part shapes become Part::Feature objects,
    recorded in ``created``."""
    if isinstance(value, tuple) and len(value) == 2 and hasattr(value[0], "Document"):
        return value
    if isinstance(value, Part.Shape):
        feature = doc.addObject("Part::Feature", name)
        feature.Shape = value
        created.append(feature)
        return feature
    if hasattr(value, "Document") and hasattr(value, "Shape"):
        if value.Document is not doc:
            raise InputError("%s belongs to document %s, not to %s" % (value.Label, value.Document.Name, doc.Name))
        return value
    raise InputError("the %s must be a document object with a shape or a Part shape, got %r" % (name.lower(), value))


def _recompute_or_remove(doc, obj, created=(), what="the object"):
    """Recompute ``doc``; when ``obj`` failed, remove it and the ``created`` input objects (the
    document is as it was) and raise the very error its recompute raised (the proxy's
    ``last_error``, with its findings), else a GenConeError with its Status."""
    doc.recompute()
    restore_traceback_limit()
    if obj.Status == "OK":
        return
    error = getattr(obj.Proxy, "last_error", None)
    if error is None:
        # FreeCAD does not run an object whose input failed: say which
        failed = ["%s failed: %s" % (o.Label, getattr(o, "Status", "") or "see the report view")
                  for o in obj.OutList if "Invalid" in o.State]
        error = GenConeError(obj.Status or "%s could not be built%s" % (what, ": its input " + "; ".join(failed)
                                                                         if failed else ""))
    for o in [obj] + list(created):
        doc.removeObject(o.Name)
    raise error


def make_cone(trajectory, section, profile=None, twist=None, frame="Frenet", solid=True, tolerance=0.001,
              doc=None, twist_along="Trajectory", name="GeneralizedCone", up=None, spread_closing_twist=True,
              orientation=None, profile2=None, profile3=None, sections=None, warn=(), angular_tolerance=1e-4,
              profile_units=None):
    """Create a GeneralizedCone feature and recompute it.

    trajectory: a document object, an (object, ["Edge1", ...]) pair or a Part shape (edge, wire).
    section: a document object or a Part shape: a planar wire, closed for a solid.
    profile: None (scale 1), a number (constant scale), (x, y) points (cubic B-spline,
        x in 0..1 along the trajectory, y >= 0 the scale; x may go back and forth), or a curve
        drawn in XY (sketch, edge, wire).
    twist: None, a total angle in degrees, or (x, degrees) points; ``twist_along`` chooses
        whether x is the trajectory fraction P_x(p) ("Trajectory") or p ("Profile").
    frame: one of "Frenet", "RotationMinimizing", "Fixed", "UpVector" (``up``: the direction the
        binormal follows, default +Z). ``spread_closing_twist``: on a closed trajectory with the
        rotation-minimizing frame, spread its closing twist evenly (default) or keep it raw.
    orientation: keys (x, degrees about N, about B, about TG) or (x, (w, x, y, z)), slerped.
    profile2, profile3: like ``profile``; the scale of the section's y, and of the out-of-plane
        coordinate of a 3D section (needed for a non-planar section). They are read at the
        profile's abscissa x, so each keeps its own points; they start and end at the profile's
        x and turn back (vertical tangent or cusp) exactly where the profile does.
    sections: [(p, section), ...]: the section morphs into each one, reached at p.
    profile_units: what the profiles' x measure: "Fraction" (0..1 of the trajectory length) or
        "Length" (mm of arc length from the trajectory's start); None picks the one that fits
        profile curves as drawn (Length when one reaches beyond x = 1 but not beyond the
        trajectory's length, see :func:`GenCone.occ.inputs.fitting_units`); point lists stay
        Fraction unless told.
    tolerance: mm between the B-spline surface and the exact cone.
    angular_tolerance: radians between the surface's normals and the exact cone's.
    warn: validity rules (:data:`GenCone.core.validity.RULES`) reported as warnings instead of
        errors (the object's ``Checks``); the input rules and the final guard always hold.

    Bad input raises a :class:`GenCone.InputError` (or another :class:`GenCone.GenConeError`;
    a cone that would overlap itself a :class:`GenCone.ValidityError` listing every finding)
    and leaves nothing in the document. Returns the new object.
    """
    if profile_units is None:
        profile_units = fitting_units((profile, profile2, profile3), trajectory)
    spec = cone_spec(trajectory, section, profile, twist, twist_along, frame, solid, tolerance, up,
                     spread_closing_twist, orientation, profile2, profile3, sections, angular_tolerance,
                     profile_units)
    validate(spec)

    doc = doc or FreeCAD.ActiveDocument or FreeCAD.newDocument()
    created = []
    trajectory = _as_document_input(doc, trajectory, "Trajectory", created)
    section = _as_document_input(doc, section, "Section", created)
    obj = doc.addObject("Part::FeaturePython", name)
    GeneralizedCone(obj)
    obj.Trajectory = trajectory if isinstance(trajectory, tuple) else (trajectory, [])
    obj.Section = section
    kind, value = law_input(profile)
    if kind in ("none", "number"):
        obj.ProfileScale = 1.0 if value is None else value
    elif kind == "points":
        obj.ProfilePoints = [FreeCAD.Vector(x, y, 0) for x, y in value]
    else:
        obj.Profile = _as_document_input(doc, value, "Profile", created)
    kind, value = law_input(twist)
    if kind == "number" and abs(value) > 360.0:
        # FreeCAD's angle properties hold -360..360 (Twist = 720 would become 360, silently):
        # the same linear law as points
        kind, value = "points", [(0.0, 0.0), (1.0, float(value))]
    if kind == "number":
        obj.Twist = value
    elif kind == "points":
        obj.TwistPoints = [FreeCAD.Vector(x, a, 0) for x, a in value]
    for n, law in ((2, profile2), (3, profile3)):
        kind, value = law_input(law)
        if kind == "number":
            setattr(obj, "Profile%dMode" % n, "Scale")
            setattr(obj, "Profile%dScale" % n, value)
        elif kind == "points":
            setattr(obj, "Profile%dMode" % n, "Points")
            setattr(obj, "Profile%dPoints" % n, [FreeCAD.Vector(x, y, 0) for x, y in value])
        elif kind == "curve":
            setattr(obj, "Profile%dMode" % n, "Curve")
            setattr(obj, "Profile%d" % n, _as_document_input(doc, value, "Profile%d" % n, created))
    if sections:
        obj.Sections = [_as_document_input(doc, sec, "MorphSection", created) for _, sec in sections]
        obj.SectionPositions = [float(p) for p, _ in sections]
    obj.ProfileUnits = profile_units
    obj.TwistAlong = twist_along
    obj.FrameMode = frame
    obj.UpVector = FreeCAD.Vector(*spec.up_vector)
    obj.SpreadClosingTwist = bool(spread_closing_twist)
    keys = orientation_law(orientation)  # as given: the spec drops keys that only roll a circle
    if keys is not None:
        angles = to_angles_nbt(keys.q)
        obj.OrientationKeys = ["%.12g, %.12g, %.12g, %.12g" % tuple(v + 0.0 for v in (x,) + tuple(a))
                               for x, a in zip(keys.x, angles)]
    obj.Solid = bool(solid)
    obj.Tolerance = float(tolerance)
    obj.AngularTolerance = float(spec.angular_tolerance)
    if warn:
        unknown = [r for r in warn if r not in RULES]
        if unknown:
            for o in [obj] + created:
                doc.removeObject(o.Name)
            raise InputError("warn names unknown rule %r: use some of %s" % (unknown[0], ", ".join(RULES)))
        obj.Checks = ["%s: %s" % (rule, "warning" if rule in warn else "error") for rule in RULES]
    if FreeCAD.GuiUp:
        from .viewproviders.view_cone import ViewProviderGeneralizedCone

        ViewProviderGeneralizedCone(obj.ViewObject)
    _recompute_or_remove(doc, obj, created, "the cone")
    if FreeCAD.GuiUp:
        for child in obj.ViewObject.Proxy.claimChildren():
            child.ViewObject.Visibility = False
    return obj


def make_junction(first, second, tolerance=None, doc=None, name="ConeJunction", tension=1.0, method="Bridge"):
    """Join the end of GeneralizedCone ``first`` to the start of ``second``.

    method "Bridge" (the default): both cones as they are, whatever their trajectories have
        before the joined ends (a line and a tangent arc, fillets), and a cubic bridge between
        them, G1 to both by construction; ``tension`` scales its tangents (1: the gap's chord).
    method "Concatenation": one C2 surface through both cones' point matrices (thesis
        III.2.3.1); both cones must be smooth.

    Both cones are hidden and become the junction's children. Returns the object; bad input
    raises a :class:`GenCone.GenConeError` and adds nothing to the document."""
    from .objects.junction import ConeJunction, _cone_inputs, join_geometry

    if first is None or second is None or first is second:
        raise InputError("a junction needs two different GeneralizedCone objects")
    join_geometry(cone_spec(**_cone_inputs(first, "first")), cone_spec(**_cone_inputs(second, "second")), tolerance,
                  method, tension)
    doc = doc or first.Document
    obj = doc.addObject("Part::FeaturePython", name)
    ConeJunction(obj)
    obj.First, obj.Second = first, second
    obj.Method = method
    obj.Tension = float(tension)
    if tolerance is not None:
        obj.Tolerance = float(tolerance)
    if FreeCAD.GuiUp:
        from .viewproviders.view_cone import ViewProviderConeJunction

        ViewProviderConeJunction(obj.ViewObject)
    _recompute_or_remove(doc, obj, (), "the junction")
    if FreeCAD.GuiUp:
        for cone in (first, second):
            cone.ViewObject.Visibility = False
    return obj


def _store_branch_laws(doc, obj, laws, count, created, kind):
    """The BranchedCone's Profile* (``kind`` "Profile": scales, points, curves) or Twist* ("Twist":
    total angles, points) properties from make_branched_cone's ``profiles`` or ``twists``."""
    from .occ.inputs import law_input, per_entry

    values, counts, points, curves, owners = [], [], [], [], []
    for k, law in enumerate(per_entry(laws, count, kind.lower())):
        form, value = law_input(law)
        values.append(float(value) if form == "number" else 1.0 if kind == "Profile" else 0.0)
        counts.append(len(value) if form == "points" else 0)
        if form == "points":
            points += [FreeCAD.Vector(float(x), float(y), 0) for x, y in value]
        elif form == "curve":  # (a profile's: make_branched_cone refuses a twist's)
            link = _as_document_input(doc, law, "Profile", created)
            curves.append(link[0] if isinstance(link, tuple) else link)
            owners.append(k + 1)
    setattr(obj, "ProfileScales" if kind == "Profile" else "TwistAngles", values)
    if points:
        setattr(obj, kind + "PointCounts", counts)
        setattr(obj, kind + "Points", points)
    if curves:
        obj.ProfileCurves = curves
        obj.ProfileCurveBranches = owners


def make_branched_cone(branches, sections, profiles=None, doc=None, tolerance=0.001, name="BranchedCone",
                       limit_distance=None, twists=None):
    """Create a BranchedCone feature: ``sections`` swept along every branch of the tree that
    ``branches`` make (document objects, (object, ["Edge1", ...]) pairs or Part shapes: edges,
    wires, sketches, whose ends meet at the nodes within 1e-6 mm), its Y junctions closed by
    patches joined G1 to the branches (thesis VII). Returns the new object.

    sections: one closed planar section for every branch, or a list of one per entry of
        ``branches`` (a branch made of several entries takes one section). profiles: None, one
        profile for all branches or a list of one per entry of ``branches``, each as for
        make_cone (a number, (x, y) points or a curve), with x from 0 to 1 along the branch as
        its first edge is drawn and rising (no back and forth on a branch). limit_distance: the
        limit sections' distance from every node (mm; None: automatic), checked. twists: None,
        one for all or one per entry of ``branches``: a total angle in degrees or (x, degrees)
        points, x along the branch as drawn (a round section's twist changes nothing). Each section is one closed smooth edge (a circle, an
        ellipse). A tree in one plane with one section closes its junctions with planar holes;
        any other tree (branches in 3D, sections of different sizes) with the general junction,
        whose holes are filled by quads joined exactly G1 (GenCone.core.g1.fill). Bad input
        raises a :class:`GenCone.GenConeError` naming the node and leaves nothing in the
        document."""
    from .objects.branched import BranchedCone

    per_branch = None
    if isinstance(sections, (list, tuple)) and not (isinstance(sections, tuple) and len(sections) == 2
                                                     and hasattr(sections[0], "Document")):
        sections = list(sections)
        if not sections:
            raise InputError("no section given: pick a closed sketch or wire to sweep along the branches")
        if len({id(x) for x in sections}) == 1:
            sections = sections[0]
        else:
            per_branch = sections
            sections = sections[0]
    if isinstance(branches, Part.Shape) or hasattr(branches, "Document"):
        branches = [branches]
    branches = list(branches)
    from .occ.inputs import law_input, per_entry

    # (the counts, and the twists' kinds, checked before anything is added to the document)
    for value, what in ((twists, "twist"), (profiles, "profile"), (per_branch, "section")):
        per_entry(value, len(branches), what)
    for k, law in enumerate(per_entry(twists, len(branches), "twist")):
        if law_input(law)[0] == "curve":
            raise InputError("the twist of branch %d must be None, a number of degrees or (x, degrees) points, got %r"
                             % (k + 1, law))
    doc = doc or FreeCAD.ActiveDocument or FreeCAD.newDocument()
    created = []
    links = []
    for k, b in enumerate(branches):
        b = _as_document_input(doc, b, "Branch", created)
        links.append(b if isinstance(b, tuple) else (b, []))
    section = _as_document_input(doc, sections, "Section", created)
    if per_branch is not None:
        per_branch = [section] + [_as_document_input(doc, x, "Section", created) for x in per_branch[1:]]
    obj = doc.addObject("Part::FeaturePython", name)
    BranchedCone(obj)
    if per_branch is not None:
        obj.Sections = per_branch
    if profiles is not None:
        _store_branch_laws(doc, obj, profiles, len(branches), created, "Profile")
    if limit_distance:
        obj.LimitDistance = float(limit_distance)
    if twists is not None:
        _store_branch_laws(doc, obj, twists, len(branches), created, "Twist")
    obj.Branches = [(o, list(subs) if subs else [""]) for o, subs in links] if any(subs for _, subs in links) else \
        [o for o, _ in links]
    obj.Section = section
    obj.Tolerance = float(tolerance)
    if FreeCAD.GuiUp:
        from .viewproviders.view_cone import ViewProviderBranchedCone

        ViewProviderBranchedCone(obj.ViewObject)
    # the recompute is the one build; a failure removes what was added and raises its error
    _recompute_or_remove(doc, obj, created, "the branched cone")
    if FreeCAD.GuiUp:
        for child in obj.ViewObject.Proxy.claimChildren():
            child.ViewObject.Visibility = False
    return obj


#: The rule name of what OCC's own checks find on a built shape (:func:`check` with ``occ``).
OCC_RULE = "occ-check"


def check(obj=None, occ=False, **inputs):
    """Validity findings (:class:`GenCone.core.validity.Finding`) of a GeneralizedCone object,
    or of make_cone-style keyword inputs, without building anything: an empty list when the
    cone is valid. Inputs that cannot be read give one finding of the ``input`` rule.

    ``occ``: also run OCC's own checks (BRepCheck, the boolean operations' check that booleans,
    fillets and STEP export rely on, inside-out solids: :func:`GenCone.occ.occ_problems`) on the
    shape, which a recompute does not pay for (0.2-3 s); each problem is a finding of the
    ``occ-check`` rule. For an object that is its current shape (also a ConeJunction's); for
    keyword inputs the cone is built first, when the check passes."""
    from .objects.cone import warned_rules
    from .occ import occ_problems

    if obj is not None and getattr(getattr(obj, "Proxy", None), "Type", None) == "ConeJunction":
        findings = []
    else:
        try:
            if obj is not None:
                warn = warned_rules(obj.Checks)
                spec = cone_spec(**inputs_of(obj))
            else:
                warn = tuple(inputs.pop("warn", ()) or ())
                spec = cone_spec(**inputs)
        except GenConeError as err:
            return [Finding(INPUT_RULE, str(err))]
        findings = check_spec(spec, warn)
    if not occ:
        return findings
    if obj is not None:
        shape = obj.Shape
    elif any(f.severity == "error" for f in findings):
        return findings
    else:
        shape = build_shape(spec, warn, check=False)[0]
    if shape.isNull():
        return findings + [Finding(OCC_RULE, "there is no shape to check: recompute the object first")]
    return findings + [Finding(OCC_RULE, "%s; the shape may fail booleans, fillets or STEP export: please report "
                                         "it with this file" % problem) for problem in occ_problems(shape)]


RAY_TYPES = ("GeneralizedCone", "BranchedCone")


def ray_target(obj, what="intersect_ray"):
    """What rays meet for a document object: a GeneralizedCone's ConeSpec (from its current
    inputs), or a BranchedCone's exact surface (:class:`GenCone.core.raycast.Union`: its
    branches' exact cones and its junctions' patches), kept from its last recompute unless it is
    touched or the file was reopened since (then made again from its inputs)."""
    kind = getattr(getattr(obj, "Proxy", None), "Type", None)
    if kind == "GeneralizedCone":
        return cone_spec(**inputs_of(obj))
    if kind == "BranchedCone":
        rays = getattr(obj.Proxy, "rays", None)
        if rays is None or "Touched" in obj.State:
            from .objects.branched import build_branched

            rays = obj.Proxy.rays = build_branched(obj)[1]["rays"]
        return rays
    raise InputError("%s takes a GeneralizedCone or a BranchedCone object, not %s" % (
        what, getattr(obj, "Label", None) or type(obj).__name__))


def intersect_ray(obj, origin, direction):
    """The hits of a ray with the *exact* cone of a GeneralizedCone (thesis V, not its B-spline
    faces) or of a BranchedCone (its branches' exact cones and its junctions' patches), ahead
    of ``origin``: a list of ``(distance, FreeCAD.Vector point)`` sorted by distance, the
    distance along ``direction`` taken as a unit vector. Batch form: ``origin`` and
    ``direction`` lists of as many vectors (or (x, y, z) triples) give one such list per ray.
    Hits lie on the exact cone to 1e-9 mm; the built shape is within the cone's ``Tolerance``
    of them."""
    from .core.raycast import intersect

    target = ray_target(obj)

    def triples(value, what):
        try:
            rows = [[float(v) for v in (x.x, x.y, x.z)] if hasattr(x, "x") else [float(v) for v in x] for x in value]
        except (TypeError, ValueError):
            raise InputError("intersect_ray: the %s must be vectors or (x, y, z) triples, got %r" % (what, value))
        if any(len(r) != 3 for r in rows):
            raise InputError("intersect_ray: each %s needs three coordinates, got %r" % (what, value))
        return rows

    single = hasattr(origin, "x") or (len(origin) == 3 and not hasattr(origin[0], "__len__") and not hasattr(origin[0], "x"))
    origins = triples([origin] if single else origin, "origin")
    directions = triples([direction] if single else direction, "direction")
    if not origins and not directions:
        return []
    hits = target.intersect(origins, directions) if hasattr(target, "intersect") else intersect(
        target, origins, directions)
    out = [[(d, FreeCAD.Vector(*p)) for d, p in hits.of(k)] for k in range(len(origins))]
    return out[0] if single else out


def view_camera(view=None, size=None):
    """The :class:`GenCone.core.render.Camera` of a FreeCAD 3D view (the active one by default)
    at ``size`` (width, height) pixels, the view's own size when None."""
    from .core.render import Camera

    if view is None:
        try:
            import FreeCADGui

            gui_doc = getattr(FreeCADGui, "ActiveDocument", None)  # (headless FreeCAD has none)
        except ImportError:
            gui_doc = None
        view = getattr(gui_doc, "ActiveView", None) if gui_doc is not None else None
    if view is None or not hasattr(view, "getCameraNode"):
        raise InputError("there is no 3D view to take the camera from: open the document in a 3D view, or give "
                         "render_exact_view a camera (GenCone.core.render.Camera)")
    from pivy import coin

    cam = view.getCameraNode()
    rotation = cam.orientation.getValue()
    direction = rotation.multVec(coin.SbVec3f(0, 0, -1)).getValue()
    up = rotation.multVec(coin.SbVec3f(0, 1, 0)).getValue()
    orthographic = view.getCameraType() == "Orthographic"
    extent = cam.height.getValue() if orthographic else cam.heightAngle.getValue()
    if size is None:
        size = tuple(view.getSize())
    return Camera(tuple(cam.position.getValue().getValue()), tuple(direction), tuple(up), orthographic, float(extent),
                  (int(size[0]), int(size[1])))


def render_exact_view(objects=None, path=None, size=None, shadows=False, camera=None, light=None):
    """Ray-trace GeneralizedCones' and BranchedCones' exact surfaces (thesis V, :mod:`GenCone.core.render`) from
    the active 3D view's camera (or ``camera``) into a PNG at ``path`` (None: GenCone_exact_view.png
    in the temporary folder), ``size`` (width, height) pixels (None: the view's); ``objects``:
    the cones (None: the selected ones, else every GeneralizedCone of the active document), each
    in its ShapeColor when it has a view. Lambert and specular shading on the exact normals,
    ``shadows`` optional. Returns the PNG's path."""
    import os
    import tempfile

    from .core.render import render, write_png

    if objects is None:
        objects = []
        try:
            import FreeCADGui

            objects = list(FreeCADGui.Selection.getSelection())
        except Exception:  # noqa: BLE001 - headless FreeCAD: no GUI, no selection
            pass
        if not any(getattr(getattr(o, "Proxy", None), "Type", None) in RAY_TYPES for o in objects):
            doc = FreeCAD.ActiveDocument
            objects = list(doc.Objects) if doc is not None else []
        objects = [o for o in objects if getattr(getattr(o, "Proxy", None), "Type", None) in RAY_TYPES]
    else:
        objects = list(objects)
        for o in objects:
            if getattr(getattr(o, "Proxy", None), "Type", None) not in RAY_TYPES:
                raise InputError("render_exact_view draws GeneralizedCone and BranchedCone objects, not %s" % (
                    getattr(o, "Label", None) or type(o).__name__))
    if not objects:
        raise InputError("there is no generalized cone to render: select one or more GeneralizedCone or "
                         "BranchedCone objects")
    if camera is None:
        camera = view_camera(size=size)
    elif size is not None:
        import dataclasses

        camera = dataclasses.replace(camera, size=(int(size[0]), int(size[1])))
    specs = [ray_target(o, "render_exact_view") for o in objects]
    colors = []
    for o in objects:
        vo = getattr(o, "ViewObject", None)
        colors.append(tuple(vo.ShapeColor[:3]) if vo is not None and hasattr(vo, "ShapeColor") else (0.35, 0.6, 0.85))
    image, _ = render(specs, camera, light=light, shadows=shadows, colors=colors)
    path = path or os.path.join(tempfile.gettempdir(), "GenCone_exact_view.png")
    write_png(path, image)
    return path


def _chain_curve(points):
    """A smooth curve through a chain's node points: a line for two, else the C2 cubic
    B-spline through them (chord-length parameters); with the arc-length fraction at each."""
    vectors = [FreeCAD.Vector(*map(float, p)) for p in points]
    if len(vectors) == 2:
        edge = Part.makeLine(vectors[0], vectors[1])
        return edge, [0.0, 1.0]
    curve = Part.BSplineCurve()
    curve.interpolate(vectors)
    edge = curve.toShape()
    length = edge.Length
    fractions = [0.0]
    for v in vectors[1:-1]:
        u = curve.parameter(v)
        fractions.append(curve.length(curve.FirstParameter, u) / length)
    fractions.append(1.0)
    return edge, fractions


def _radius_profile(fractions, radii, scale):
    """The branch's profile from its nodes' radii: a constant where they agree, a straight law
    where they change linearly with the arc length, else the curve
    (x = arc-length fraction, y = radius / scale) through them, cubic (x(t) = t, so it goes
    forward) unless the cubic would dip below 0 near a radius 0 (then straight between)."""
    ys = [float(r) / scale for r in radii]
    if max(ys) - min(ys) <= 1e-12 * max(1.0, max(ys)):
        return ys[0]
    slope = (ys[-1] - ys[0]) / (fractions[-1] - fractions[0])
    if all(abs(ys[0] + slope * (x - fractions[0]) - y) <= 1e-9 * max(1.0, max(ys)) for x, y in zip(fractions, ys)):
        return [(0.0, ys[0]), (1.0, ys[-1])]  # radii changing linearly along the branch: one straight law
    pts = [FreeCAD.Vector(x, y, 0.0) for x, y in zip(fractions, ys)]
    if len(pts) > 2:
        curve = Part.BSplineCurve()
        curve.interpolate(pts, Parameters=list(fractions))
        edge = curve.toShape()
        if min(p.y for p in edge.discretize(400)) >= -1e-12:
            return edge
    return Part.makePolygon(pts)


def import_skeleton(path, doc=None, section=None, tolerance=0.001, name=None):
    """Read a skeleton graph file (``nodes``: x y z per line, ``edges``: i j per line, 0-based,
    ``radii``: one per node; see :mod:`GenCone.core.skeleton`) and make a BranchedCone of it:
    each chain of valence-2 nodes is one branch along the C2 cubic through its nodes, the node
    radii its profile (a circle of radius 1 scaled by them, or ``section`` scaled so), every
    node of valence 3 a junction, every leaf a cap, or a point where its radius is 0. A bad
    file raises :class:`GenCone.core.skeleton.SkeletonError` naming the line; nothing is added
    then. Returns the BranchedCone (its branches are one Part feature each)."""
    import os

    from .core.skeleton import chains, parse

    with open(path) as f:
        skel = parse(f.read(), os.path.basename(path))
    runs = chains(skel)
    edges, profiles = [], []
    for run in runs:
        edge, fractions = _chain_curve(skel.nodes[run])
        edges.append(edge)
        profiles.append(_radius_profile(fractions, skel.radii[run], 1.0))
    doc = doc or FreeCAD.ActiveDocument or FreeCAD.newDocument()
    stem = name or os.path.splitext(os.path.basename(path))[0] or "Skeleton"
    created, holders = [], []
    profile_objects = []
    try:
        for k, (run, edge) in enumerate(zip(runs, edges)):
            # one object a branch: a link list keeps one entry per object, so the branches'
            # profiles stay one per entry
            holder = doc.addObject("Part::Feature", "Branch")
            holder.Label = "%s branch %d (nodes %d-%d)" % (stem, k + 1, run[0], run[-1])
            holder.Shape = edge
            created.append(holder)
            holders.append(holder)
        for k, law in enumerate(profiles):
            if isinstance(law, Part.Shape):
                feature = doc.addObject("Part::Feature", "Profile")
                feature.Label = "%s radii %d" % (stem, k + 1)
                feature.Shape = law
                created.append(feature)
                profile_objects.append(feature)
            else:
                profile_objects.append(law)
        circle = section if section is not None else Part.Wire(Part.makeCircle(1.0))
        tree = make_branched_cone(holders, circle, profiles=profile_objects, doc=doc, tolerance=tolerance,
                                  name=stem.replace(" ", "_") or "BranchedCone")
    except Exception:
        for obj in created:
            if doc.getObject(obj.Name) is not None:
                doc.removeObject(obj.Name)
        raise
    if FreeCAD.GuiUp:
        for obj in created:
            obj.ViewObject.Visibility = False
    return tree
