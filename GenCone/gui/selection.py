"""What a selection holds for a generalized cone, in any order: the trajectory, the section, a
profile and morph sections, told apart by their shapes (Part Sweep and AdditivePipe ask for an
order; GenCone does not need one).

- edges picked in an object: the trajectory (those edges);
- a closed planar wire: the section (more of them: the sections it morphs into, in the order
  selected, spread evenly over p);
- an open curve: the trajectory, unless it is a profile: its name or label says "profile", or
  it lies in the XY plane inside the unit box (x and y in 0..1), where profiles are drawn;
- a closed curve that is not planar: a closed trajectory (a ring).

What stays ambiguous (two open curves, a ring and a section both planar, two profiles) is
left for the task panel to ask, with the question in words.
"""

import Part

PROFILE_WORDS = ("profile",)
#: how far outside the unit box a profile drawn in it may reach (mm)
UNIT_BOX_SLACK = 1e-6


class Picked:
    """One selected item: its object, its picked edges (sub-element names) and its kind."""

    def __init__(self, obj, subs=(), kind="unusable"):
        self.obj, self.subs, self.kind = obj, list(subs), kind

    def link(self):
        return (self.obj, self.subs) if self.subs else self.obj

    def __repr__(self):
        return "Picked(%s, %s, %s)" % (self.obj.Name, self.subs, self.kind)


def _wire(shape):
    try:
        return Part.Wire(Part.__sortEdges__(shape.Edges))
    except Exception:  # noqa: BLE001 - edges that make no single wire
        return None


def kind_of(obj, subs=()):
    """"edges", "closed" (planar closed wire), "ring" (closed, not planar), "profile", "open"
    or "unusable" (no edges, solids and faces without picked edges, several wires)."""
    subs = [s for s in subs if s.startswith("Edge")]
    shape = getattr(obj, "Shape", None)
    if shape is None or shape.isNull() or not shape.Edges:
        return "unusable"
    if subs:
        return "edges"
    if shape.Faces or shape.Solids:
        return "unusable"
    wire = _wire(shape)
    if wire is None or len(wire.Edges) != len(shape.Edges):
        return "unusable"
    if wire.isClosed():
        try:
            planar = wire.findPlane() is not None
        except Exception:  # noqa: BLE001
            planar = False
        return "closed" if planar else "ring"
    name = (obj.Name + " " + obj.Label).lower()
    box = wire.BoundBox
    in_unit_box = (abs(box.ZMin) <= UNIT_BOX_SLACK and abs(box.ZMax) <= UNIT_BOX_SLACK
                   and box.XMin >= -UNIT_BOX_SLACK and box.XMax <= 1 + UNIT_BOX_SLACK
                   and box.YMin >= -UNIT_BOX_SLACK and box.YMax <= 1 + UNIT_BOX_SLACK)
    if any(w in name for w in PROFILE_WORDS) or in_unit_box:
        return "profile"
    return "open"


def usable(selection):
    """True when some selected item may be an input of a cone: edges picked, or an object whose
    shape has edges and no faces. Cheap (the command's IsActive asks it all the time); the
    command itself tells the inputs apart (:func:`classify`)."""
    for sel in selection:
        shape = getattr(sel.Object, "Shape", None)
        if shape is None or shape.isNull() or not shape.Edges:
            continue
        if any(n.startswith("Edge") for n in sel.SubElementNames) or not shape.Faces:
            return True
    return False


def classify(selection):
    """Roles from a ``Gui.Selection.getSelectionEx()`` list: dict(trajectory, section, profile
    (:class:`Picked` or None), morph (list), question (None, or what to ask), ignored (names))."""
    items = [Picked(s.Object, s.SubElementNames, kind_of(s.Object, s.SubElementNames)) for s in selection]
    by = {k: [i for i in items if i.kind == k] for k in ("edges", "closed", "ring", "profile", "open", "unusable")}
    roles = dict(trajectory=None, section=None, profile=None, morph=[], question=None,
                 ignored=[i.obj.Label for i in by["unusable"]])
    questions = []
    paths = by["edges"] + by["ring"] + by["open"]
    profiles = list(by["profile"])
    if not paths and profiles and len(profiles) == 1 and by["closed"]:
        paths, profiles = profiles, []  # the one open curve is the path, even drawn like a profile
    closed = list(by["closed"])
    if not paths and len(closed) >= 2:
        questions.append("%s could each be the trajectory (a closed ring) or the section: pick the trajectory"
                         % " and ".join(c.obj.Label for c in closed))
        closed = []
    elif len(paths) > 1:
        questions.append("%s could each be the trajectory: pick the trajectory" % " and ".join(p.obj.Label for p in paths))
    elif paths:
        roles["trajectory"] = paths[0]
    if closed:
        roles["section"] = closed[0]
        roles["morph"] = closed[1:]
    if len(profiles) > 1:
        questions.append("%s could each be the profile: pick the profile" % " and ".join(p.obj.Label for p in profiles))
    elif profiles:
        roles["profile"] = profiles[0]
    if roles["trajectory"] is None and not questions:
        questions.append("pick the trajectory: a sketch, wire or edges to sweep along")
    if roles["section"] is None and not any("section" in q for q in questions):
        questions.append("pick the section: a closed planar sketch or wire")
    roles["question"] = "; ".join(questions) or None
    return roles
