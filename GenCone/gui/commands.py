"""The GenCone commands. Each one runs inside a transaction (undo works) and goes through
``Gui.doCommand`` so macro recording writes the same ``GenCone.make_cone`` call a user would."""

import FreeCAD
import FreeCADGui

from .. import resources


def selection_inputs(selection):
    """(trajectory, section, profile) Python expressions from a Gui.Selection.getSelectionEx() list.

    The trajectory is the first selected object (with its selected edges, if any), the section
    the second, the profile the optional third.
    """
    if len(selection) < 2 or len(selection) > 3:
        raise ValueError(
            "select the trajectory, then the section, then optionally a profile (%d object(s) selected)" % len(selection)
        )
    doc = "App.getDocument(%r)" % selection[0].Object.Document.Name

    def ref(sel):
        return "%s.getObject(%r)" % (doc, sel.Object.Name)

    first = selection[0]
    edges = [s for s in first.SubElementNames if s.startswith("Edge")]
    trajectory = "(%s, %r)" % (ref(first), edges) if edges else ref(first)
    profile = ref(selection[2]) if len(selection) == 3 else "None"
    return trajectory, ref(selection[1]), profile


class CommandGeneralizedCone:
    def GetResources(self):
        return {
            "Pixmap": resources.icon("GenCone_Cone"),
            "MenuText": "Generalized cone",
            "ToolTip": "Sweep a section along a trajectory, scaled by a profile and turned by a twist.\n"
                       "Select the trajectory, then the section (a closed sketch), then optionally a profile sketch.",
        }

    def IsActive(self):
        return FreeCAD.ActiveDocument is not None

    def Activated(self):
        doc = FreeCAD.ActiveDocument
        try:
            trajectory, section, profile = selection_inputs(FreeCADGui.Selection.getSelectionEx())
        except ValueError as err:
            report("Generalized cone", str(err))
            return
        doc.openTransaction("Generalized cone")
        try:
            FreeCADGui.addModule("GenCone")
            FreeCADGui.doCommand("cone = GenCone.make_cone(%s, %s, profile=%s)" % (trajectory, section, profile))
            doc.commitTransaction()
        except Exception as err:
            doc.abortTransaction()
            report("Generalized cone", str(err))


class CommandConeJunction:
    def GetResources(self):
        return {
            "Pixmap": resources.icon("GenCone_Junction"),
            "MenuText": "Cone junction",
            "ToolTip": "Join the end of one generalized cone to the start of another in one smooth (C2) surface.\n"
                       "Select the two cones, the first one first.",
        }

    def IsActive(self):
        return FreeCAD.ActiveDocument is not None

    def Activated(self):
        doc = FreeCAD.ActiveDocument
        selection = FreeCADGui.Selection.getSelection()
        cones = [o for o in selection if getattr(getattr(o, "Proxy", None), "Type", None) == "GeneralizedCone"]
        if len(selection) != 2 or len(cones) != 2:
            report("Cone junction", "select two generalized cones, the one to continue first (%d object(s) selected)"
                   % len(selection))
            return
        ref = "App.getDocument(%r).getObject(%%r)" % doc.Name
        doc.openTransaction("Cone junction")
        try:
            FreeCADGui.addModule("GenCone")
            FreeCADGui.doCommand("junction = GenCone.make_junction(%s, %s)" % (ref % cones[0].Name, ref % cones[1].Name))
            doc.commitTransaction()
        except Exception as err:
            doc.abortTransaction()
            report("Cone junction", str(err))


def report(title, message):
    """Tell the user in the report view and in a message box."""
    FreeCAD.Console.PrintError("%s: %s\n" % (title, message))
    from PySide import QtGui

    QtGui.QMessageBox.warning(FreeCADGui.getMainWindow(), title, message)


FreeCADGui.addCommand("GenCone_GeneralizedCone", CommandGeneralizedCone())
FreeCADGui.addCommand("GenCone_ConeJunction", CommandConeJunction())

COMMANDS = ["GenCone_GeneralizedCone", "GenCone_ConeJunction"]
