"""The GeneralizedCone document object (thesis III: a section swept under profile and twist laws).

The proxy is thin, as Draft's are: ``execute`` reads the properties, hands plain inputs to the
OCC adapter and the numpy core, and stores the shape. It keeps no state of its own (module path
and class name are frozen: files saved with them must reopen).
"""

import FreeCAD

from ..core.errors import InputError, ValidityError
from ..core.frames import FRAME_MODES
from ..core.laws import TWIST_ALONG
from ..occ.inputs import PROFILE_UNITS
from .properties import ensure_enumeration, ensure_property, recompute_error, report_failure, restore_traceback_limit

#: Version of the property set; onDocumentRestored migrates older objects up to it.
#: 1: first release. 2: FrameMode gains RotationMinimizing and UpVector; UpVector,
#: SpreadClosingTwist and OrientationKeys are added (older objects get their defaults).
#: 3: second and third profiles (Profile2Mode, ...) and morph sections (Sections,
#: SectionPositions); older objects get "Same as profile", "None" and no morph.
#: 4: the validity check's Checks (every rule an error) and Findings.
#: 5: AngularTolerance (older objects get 1e-4 rad, so they recompute with normals that good)
#: and AngleErrorBound.
#: 6: ProfileUnits (older objects get Fraction, their profiles' meaning until then) and
#: FindingPlaces.
SCHEMA = 6

PROFILE2_MODES = ("Same as profile", "Scale", "Points", "Curve")
PROFILE3_MODES = ("None", "Scale", "Points", "Curve")


def _points(vectors):
    return [(v.x, v.y) for v in vectors]


def orientation_keys(lines):
    """Orientation keys from the OrientationKeys strings "x, about N, about B, about TG"."""
    keys = []
    for i, line in enumerate(lines):
        text = line.replace(";", ",").strip()
        if not text:
            continue
        try:
            keys.append(tuple(float(v) for v in text.split(",")))
        except ValueError:
            raise InputError("OrientationKeys line %d is not four numbers 'x, about N, about B, about TG': %r"
                             % (i + 1, line))
    return keys


def _extra_profile(obj, n):
    """Profile n (2 or 3) in make_cone's terms, from its mode and value properties."""
    mode = getattr(obj, "Profile%dMode" % n)
    if mode == "Scale":
        return getattr(obj, "Profile%dScale" % n)
    if mode == "Points":
        return _points(getattr(obj, "Profile%dPoints" % n))
    if mode == "Curve":
        link = getattr(obj, "Profile%d" % n)
        if link is None:
            raise InputError("Profile%dMode is Curve but Profile%d links no curve: pick a sketch or edge" % (n, n))
        return link
    return None


def _sections(obj):
    links, positions = list(obj.Sections), list(obj.SectionPositions)
    if len(links) != len(positions):
        raise InputError("Sections has %d sections but SectionPositions %d positions: give one p per section"
                         % (len(links), len(positions)))
    return list(zip(positions, links)) or None


def _places(findings):
    """FindingPlaces: each finding's profile parameter p, -1 where it has none."""
    return [-1.0 if f.p is None else float(f.p) for f in findings]


def default_checks():
    from ..core.validity import RULES

    return ["%s: error" % rule for rule in RULES]


def warned_rules(lines):
    """The rules the Checks lines downgrade to warnings; bad lines raise :class:`InputError`."""
    from ..core.validity import INPUT_RULE, RULES

    warn = []
    for i, line in enumerate(lines):
        text = line.strip()
        if not text:
            continue
        rule, _, level = (part.strip() for part in text.partition(":"))
        if rule in (INPUT_RULE, "final-guard"):
            raise InputError("Checks line %d: the %s rule cannot be changed (it always holds)" % (i + 1, rule))
        if rule not in RULES:
            raise InputError("Checks line %d names unknown rule %r: use one of %s" % (i + 1, rule, ", ".join(RULES)))
        if level not in ("error", "warning"):
            raise InputError("Checks line %d: write '%s: error' or '%s: warning', not %r" % (i + 1, rule, rule, line))
        if level == "warning":
            warn.append(rule)
    return tuple(warn)


def inputs_of(obj):
    """The make_cone-style inputs an object's properties describe."""
    trajectory = None
    if obj.Trajectory is not None:
        base, subs = obj.Trajectory
        trajectory = (base, list(subs)) if subs and any(subs) else base
    if obj.Profile is not None:
        profile = obj.Profile
    elif len(obj.ProfilePoints) > 0:
        profile = _points(obj.ProfilePoints)
    else:
        profile = obj.ProfileScale
    twist = _points(obj.TwistPoints) if len(obj.TwistPoints) > 0 else obj.Twist.Value
    return dict(
        trajectory=trajectory,
        section=obj.Section,
        profile=profile,
        twist=twist,
        twist_along=obj.TwistAlong,
        frame=obj.FrameMode,
        solid=obj.Solid,
        tolerance=obj.Tolerance.Value,
        angular_tolerance=obj.AngularTolerance,
        up=obj.UpVector,
        spread_closing_twist=obj.SpreadClosingTwist,
        orientation=orientation_keys(obj.OrientationKeys),
        profile2=_extra_profile(obj, 2),
        profile3=_extra_profile(obj, 3),
        sections=_sections(obj),
        profile_units=obj.ProfileUnits,
    )


class GeneralizedCone:
    """Proxy of a ``Part::FeaturePython`` generalized cone."""

    Type = "GeneralizedCone"

    #: the error of the last failed recompute, for make_cone to raise (not saved with the file)
    last_error = None

    def __init__(self, obj):
        obj.Proxy = self
        self.set_properties(obj)

    def set_properties(self, obj):
        ensure_property(obj, "App::PropertyLinkSub", "Trajectory", "Cone",
                        "The path the section follows: a sketch, edge or wire (optionally some of its edges)")
        ensure_property(obj, "App::PropertyLink", "Section", "Cone",
                        "The section swept along the trajectory: a planar wire or sketch, closed for a solid. "
                        "Its local x goes along the frame normal N, its y along the binormal B, its origin rides on the trajectory")
        ensure_property(obj, "App::PropertyLink", "Profile", "Sweep rules",
                        "Optional profile curve drawn in XY: x (0..1) is the fraction of the trajectory length, "
                        "y (>= 0) the scale of the section. Overrides ProfilePoints and ProfileScale")
        ensure_property(obj, "App::PropertyVectorList", "ProfilePoints", "Sweep rules",
                        "Profile as (x, y) points interpolated by a cubic B-spline; x may go back and forth. "
                        "Used when Profile is empty; overrides ProfileScale")
        ensure_enumeration(obj, "ProfileUnits", "Sweep rules",
                           "What the x of the profiles (Profile, ProfilePoints, second and third profiles) measure: "
                           "Fraction (0..1 of the trajectory length) or Length (mm of arc length from the "
                           "trajectory's start, for a profile sketched beside the part at its own size)",
                           PROFILE_UNITS, "Fraction")
        ensure_property(obj, "App::PropertyFloat", "ProfileScale", "Sweep rules",
                        "Constant scale of the section when there is no Profile nor ProfilePoints", 1.0)
        ensure_property(obj, "App::PropertyAngle", "Twist", "Sweep rules",
                        "Total rotation of the section in its plane, reached at the end (linear law). FreeCAD's angle "
                        "properties hold -360..360 degrees: for more turns give TwistPoints (0, 0), (1, angle)", 0.0)
        ensure_property(obj, "App::PropertyVectorList", "TwistPoints", "Sweep rules",
                        "Twist as (x, degrees) points with increasing x in 0..1; overrides Twist")
        ensure_enumeration(obj, "TwistAlong", "Sweep rules",
                           "Twist defined along the trajectory (x = P_x(p), the same twist at the same place) "
                           "or along the profile parameter p", TWIST_ALONG, "Trajectory")
        ensure_enumeration(obj, "FrameMode", "Construction",
                           "How the section is oriented along the trajectory: Frenet (normal towards the centre of "
                           "curvature, kept continuous through straight parts and inflections), RotationMinimizing "
                           "(no twist about the tangent), Fixed (the first frame kept all along) or UpVector "
                           "(binormal as close as possible to UpVector)", FRAME_MODES, "Frenet")
        ensure_property(obj, "App::PropertyVector", "UpVector", "Construction",
                        "Direction the binormal follows as closely as it can, with FrameMode UpVector",
                        FreeCAD.Vector(0, 0, 1))
        ensure_property(obj, "App::PropertyBool", "SpreadClosingTwist", "Construction",
                        "On a closed trajectory with FrameMode RotationMinimizing, spread the frame's closing twist "
                        "evenly so the ring closes without a seam twist", True)
        ensure_property(obj, "App::PropertyStringList", "OrientationKeys", "Sweep rules",
                        "Extra orientation of the section in its frame, one key per line: 'x, degrees about N, "
                        "degrees about B, degrees about TG' (x in 0..1 as for the twist), slerp between keys; "
                        "turns about N and B stay below 90 degrees")
        ensure_property(obj, "App::PropertyBool", "Solid", "Construction",
                        "Make a closed solid (caps or a ring); otherwise a shell", True)
        ensure_property(obj, "App::PropertyLength", "Tolerance", "Construction",
                        "Largest distance allowed between the B-spline surface and the exact cone", 0.001)
        ensure_property(obj, "App::PropertyFloat", "AngularTolerance", "Construction",
                        "Largest angle allowed between the surface's normals and the exact cone's, in radians "
                        "(shading, zebra stripes, offsets and fillets read the normals)", 1e-4)
        ensure_enumeration(obj, "Profile2Mode", "Sweep rules",
                           "Scale of the section's y: the same as the profile, a constant (Profile2Scale), points "
                           "(x, y) (Profile2Points) or a curve (Profile2), read at the profile's abscissa and turning back "
                           "where the profile does (thesis III.2.1)", PROFILE2_MODES, "Same as profile")
        ensure_property(obj, "App::PropertyLink", "Profile2", "Sweep rules", "Second profile curve drawn in XY")
        ensure_property(obj, "App::PropertyVectorList", "Profile2Points", "Sweep rules",
                        "Second profile as (x, y) points; read at the same abscissa x as the profile")
        ensure_property(obj, "App::PropertyFloat", "Profile2Scale", "Sweep rules",
                        "Constant scale of the section's y (Profile2Mode Scale)", 1.0)
        ensure_enumeration(obj, "Profile3Mode", "Sweep rules",
                           "Scale of the out-of-plane coordinate of a 3D section (thesis III.2.2.2); a non-planar "
                           "section needs one", PROFILE3_MODES, "None")
        ensure_property(obj, "App::PropertyLink", "Profile3", "Sweep rules", "Third profile curve drawn in XY")
        ensure_property(obj, "App::PropertyVectorList", "Profile3Points", "Sweep rules", "Third profile as (x, y) points")
        ensure_property(obj, "App::PropertyFloat", "Profile3Scale", "Sweep rules",
                        "Constant scale of a 3D section's out-of-plane coordinate (Profile3Mode Scale)", 1.0)
        ensure_property(obj, "App::PropertyLinkList", "Sections", "Cone",
                        "Further sections the section morphs into (thesis III.2.3.2), one per SectionPositions value")
        ensure_property(obj, "App::PropertyFloatList", "SectionPositions", "Cone",
                        "Profile parameter p (increasing, in 0..1] at which each of Sections is reached")
        ensure_property(obj, "App::PropertyStringList", "Checks", "Validity",
                        "Validity rules, one per line 'rule: error' or 'rule: warning'. An expert may downgrade a "
                        "rule to a warning; the input rules and the final guard on the built solid always hold",
                        default_checks())
        ensure_property(obj, "App::PropertyStringList", "Findings", "Result",
                        "What the validity check found at the last recompute (errors, or warnings of downgraded "
                        "rules)", [], read_only=True)
        ensure_property(obj, "App::PropertyFloatList", "FindingPlaces", "Result",
                        "The profile parameter p of each of Findings (-1 where a finding has no place), for the "
                        "3D view's marker", [], read_only=True)
        ensure_property(obj, "App::PropertyString", "Status", "Result",
                        "OK, or why the last recompute failed (the shape is then the last good one)", "", read_only=True)
        ensure_property(obj, "App::PropertyInteger", "Samples", "Result",
                        "Number of profile parameters sampled along the cone", 0, read_only=True)
        ensure_property(obj, "App::PropertyLength", "ErrorBound", "Result",
                        "Bound on the distance between the surface and the exact cone", 0.0, read_only=True)
        ensure_property(obj, "App::PropertyFloat", "AngleErrorBound", "Result",
                        "Estimate of the largest angle between the surface's normals and the exact cone's, in "
                        "radians", 0.0, read_only=True)
        ensure_property(obj, "App::PropertyInteger", "Schema", "Result",
                        "Version of GenCone's property set in this object", SCHEMA, hidden=True)

    def onDocumentRestored(self, obj):
        self.set_properties(obj)
        obj.Schema = SCHEMA

    def execute(self, obj):
        from ..occ import build_shape, cone_spec

        restore_traceback_limit()
        try:
            warn = warned_rules(obj.Checks)
            shape, geometry = build_shape(cone_spec(**inputs_of(obj)), warn)
        except Exception as err:
            err = self.last_error = report_failure(obj, err)
            findings = getattr(err, "findings", None) or []
            obj.Findings = [str(f) for f in findings] or [str(err) if isinstance(err, ValidityError) else "input: %s" % err]
            obj.FindingPlaces = _places(findings) if findings else [-1.0]
            raise recompute_error(obj, err) from None
        self.last_error = None
        obj.Shape = shape
        obj.Status = "OK"
        obj.Findings = [str(f) for f in geometry.findings]
        obj.FindingPlaces = _places(geometry.findings)
        for f in geometry.findings:
            FreeCAD.Console.PrintWarning("%s: %s\n" % (obj.Label, f))
        obj.Samples = geometry.samples
        obj.ErrorBound = geometry.error_bound
        obj.AngleErrorBound = float(geometry.angle_error_bound)

    def dumps(self):
        return None

    def loads(self, state):
        return None

    __getstate__ = dumps
    __setstate__ = loads
