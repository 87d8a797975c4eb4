"""View provider of the GeneralizedCone: icon, inputs as tree children, edit task panel.

Like Draft's view providers it keeps no state (``dumps`` returns None): everything it needs is
found again from the object when the file is reopened.

While a recompute's failure stands, the 3D view marks where it is: the exact section at each
finding's profile parameter p (``FindingPlaces``) drawn in red over the last good shape, with
a dot at its centre; the task panel's findings list highlights one of them.
"""

from .. import resources

#: the marker's colours: every finding's place, and the one selected in the task panel
MARK = (0.85, 0.0, 0.1)
CHOSEN = (1.0, 0.55, 0.0)


def marker_lines(obj, places):
    """Polylines (lists of (x, y, z)) of the exact sections at profile parameters ``places``;
    [] when the inputs do not make a cone spec (an input error: nothing on the cone to mark)."""
    from ..core.cone import section_outline
    from ..objects.cone import inputs_of
    from ..occ.inputs import cone_spec

    try:
        spec = cone_spec(**inputs_of(obj))
    except Exception:  # noqa: BLE001 - an input error has no place on the cone
        return []
    return [[line.tolist() for line in section_outline(spec, p)] for p in places]


class ViewProviderGeneralizedCone:
    def __init__(self, vobj):
        vobj.Proxy = self

    def attach(self, vobj):
        self.Object = vobj.Object
        self.ViewObject = vobj
        self.marker = None
        self.chosen = None

    def getIcon(self):
        # red while a failed recompute stands (with FreeCAD's own error overlay on top)
        return resources.icon("GenCone_Cone_failed" if self.failed() else "GenCone_Cone")

    def updateData(self, obj, prop):
        if prop == "Status":
            failed = self.failed()
            if failed != getattr(self, "shown_failed", False):
                self.shown_failed = failed
                vobj = getattr(self, "ViewObject", None)
                if vobj is not None and hasattr(vobj, "signalChangeIcon"):
                    vobj.signalChangeIcon()
        if prop in ("Status", "FindingPlaces"):
            self.show_marker()

    def failed(self):
        obj = getattr(self, "Object", None)
        return obj is not None and (getattr(obj, "Status", "") or "OK") != "OK"

    def places(self):
        """The profile parameters the marker shows: every finding's with a place while a failure
        stands, or the one finding chosen in the task panel."""
        obj = self.Object
        places = list(getattr(obj, "FindingPlaces", []) or [])
        if self.chosen is not None:
            return [places[self.chosen]] if 0 <= self.chosen < len(places) and places[self.chosen] >= 0 else []
        return [p for p in places if p >= 0] if self.failed() else []

    def highlight(self, index):
        """Mark the place of finding ``index`` (None: back to every failure's place)."""
        self.chosen = index
        self.show_marker()

    def show_marker(self):
        """Rebuild the red marker in the 3D view (removed when there is nothing to mark)."""
        vobj = getattr(self, "ViewObject", None)
        if vobj is None:
            return
        try:
            from pivy import coin
        except ImportError:
            return
        root = vobj.RootNode
        if getattr(self, "marker", None) is not None:
            root.removeChild(self.marker)
            self.marker = None
        places = self.places()
        if not places:
            return
        lines = [line for section in marker_lines(self.Object, places) for line in section]
        if not lines:
            return
        sep = coin.SoSeparator()
        sep.setName("GenConeMarker")
        pick = coin.SoPickStyle()
        pick.style = coin.SoPickStyle.UNPICKABLE
        sep.addChild(pick)
        color = coin.SoBaseColor()
        color.rgb.setValue(*(CHOSEN if self.chosen is not None else MARK))
        sep.addChild(color)
        style = coin.SoDrawStyle()
        style.lineWidth = 4
        style.pointSize = 9
        sep.addChild(style)
        points = [p for line in lines for p in line]
        coords = coin.SoCoordinate3()
        coords.point.setValues(0, len(points), points)
        sep.addChild(coords)
        strip = coin.SoLineSet()
        strip.numVertices.setValues(0, len(lines), [len(line) for line in lines])
        sep.addChild(strip)
        centres = coin.SoSeparator()
        dots = coin.SoCoordinate3()
        middle = [[sum(c) / len(line) for c in zip(*line)] for line in lines]
        dots.point.setValues(0, len(middle), middle)
        centres.addChild(dots)
        centres.addChild(coin.SoPointSet())
        sep.addChild(centres)
        root.addChild(sep)
        self.marker = sep

    def claimChildren(self):
        obj = getattr(self, "Object", None)
        if obj is None:
            return []
        children = []
        if obj.Trajectory is not None:
            children.append(obj.Trajectory[0])
        extra = [getattr(obj, name, None) for name in ("Profile2", "Profile3")] + list(getattr(obj, "Sections", []))
        for child in [obj.Section, obj.Profile] + extra:
            if child is not None and child not in children:
                children.append(child)
        return children

    def onDelete(self, vobj, subelements):
        for child in self.claimChildren():
            if child.ViewObject is not None:
                child.ViewObject.Visibility = True
        return True

    def setEdit(self, vobj, mode=0):
        if mode != 0:
            return None
        import FreeCADGui
        from ..gui.task_cone import TaskPanelCone

        self.chosen = None
        FreeCADGui.Control.showDialog(TaskPanelCone(vobj.Object))
        return True

    def unsetEdit(self, vobj, mode=0):
        if mode != 0:
            return None
        import FreeCADGui

        FreeCADGui.Control.closeDialog()
        if getattr(self, "chosen", None) is not None:
            self.highlight(None)
        return True

    def doubleClicked(self, vobj):
        import FreeCADGui

        FreeCADGui.ActiveDocument.setEdit(vobj.Object.Name, 0)
        return True

    def dumps(self):
        return None

    def loads(self, state):
        return None

    __getstate__ = dumps
    __setstate__ = loads


class ViewProviderConeJunction(ViewProviderGeneralizedCone):
    """The junction shows the two cones it joins as its children."""

    def getIcon(self):
        return resources.icon("GenCone_Junction")

    def claimChildren(self):
        obj = getattr(self, "Object", None)
        return [c for c in (getattr(obj, "First", None), getattr(obj, "Second", None)) if c is not None]

    def setEdit(self, vobj, mode=0):
        if mode != 0:
            return None
        import FreeCADGui
        from ..gui.task_junction import TaskPanelJunction

        FreeCADGui.Control.showDialog(TaskPanelJunction(vobj.Object))
        return True


class ViewProviderBranchedCone(ViewProviderGeneralizedCone):
    """The branched cone shows its branches and its section as its children."""

    def getIcon(self):
        return resources.icon("GenCone_Branched")

    def claimChildren(self):
        obj = getattr(self, "Object", None)
        if obj is None:
            return []
        children = []
        for base, _ in getattr(obj, "Branches", []):
            if base not in children:
                children.append(base)
        for section in [getattr(obj, "Section", None)] + list(getattr(obj, "Sections", None) or []):
            if section is not None and section not in children:
                children.append(section)
        return children

    def setEdit(self, vobj, mode=0):
        return None

    def doubleClicked(self, vobj):
        return False
