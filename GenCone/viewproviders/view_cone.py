"""View provider of the GeneralizedCone: icon, inputs as tree children, edit task panel.

Like Draft's view providers it keeps no state (``dumps`` returns None): everything it needs is
found again from the object when the file is reopened.
"""

from .. import resources


class ViewProviderGeneralizedCone:
    def __init__(self, vobj):
        vobj.Proxy = self

    def attach(self, vobj):
        self.Object = vobj.Object

    def getIcon(self):
        return resources.icon("GenCone_Cone")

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

        FreeCADGui.Control.showDialog(TaskPanelCone(vobj.Object))
        return True

    def unsetEdit(self, vobj, mode=0):
        if mode != 0:
            return None
        import FreeCADGui

        FreeCADGui.Control.closeDialog()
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
        return None

    def doubleClicked(self, vobj):
        return False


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
