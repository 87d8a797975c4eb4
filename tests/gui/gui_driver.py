"""Runs inside the real FreeCAD GUI (under Xvfb): drives GenCone as a user would.

Started by tests/gui/test_gui.py as ``freecad -M <repo> gui_driver.py``; writes what it saw to
the JSON file named by GENCONE_GUI_OUT and leaves with os._exit (closing the main window would
wait on dialogs).
"""

import os
import sys

import FreeCAD as App
import FreeCADGui as Gui
import Part
from PySide import QtCore, QtGui

sys.path.insert(0, os.environ["GENCONE_GUI_DIR"])
from driver_common import OUT, result, start, step, wait_for  # noqa: E402

SHOT = os.environ.get("GENCONE_GUI_SHOT", os.path.splitext(OUT)[0] + ".png")
V = App.Vector



def close_modal_later(record):
    """Accept the next modal dialog (a warning box) and remember its text."""

    def close():
        box = QtGui.QApplication.activeModalWidget()
        if box is None:
            QtCore.QTimer.singleShot(100, close)
            return
        record.append(box.text() if hasattr(box, "text") else box.windowTitle())
        box.accept() if hasattr(box, "accept") else box.close()

    QtCore.QTimer.singleShot(200, close)




def panel_form():
    """The open task panel's parameter form (a closed panel's widgets may linger, hidden)."""
    forms = [w for w in Gui.getMainWindow().findChildren(QtGui.QWidget, "TaskCone") if w.isVisible()]
    return forms[0] if forms else None


def open_panel(cone):
    """Open the cone's task panel once the previous one has closed, and wait for its form."""
    form = panel_form
    wait_for(lambda: not Gui.Control.activeDialog() and form() is None)
    Gui.ActiveDocument.setEdit(cone.Name, 0)
    wait_for(lambda: form() is not None)


def edit_panel(change, button):
    """Change the open GenCone task panel's widgets, then press its OK or Cancel button."""
    mw = Gui.getMainWindow()
    form = panel_form()
    change(form)
    QtGui.QApplication.processEvents()
    which = QtGui.QDialogButtonBox.Ok if button == "Ok" else QtGui.QDialogButtonBox.Cancel
    for box in mw.findChildren(QtGui.QDialogButtonBox):
        b = box.button(which)
        if b is not None and b.isVisible():
            b.click()
            break
    QtGui.QApplication.processEvents()


def GenCone_make(doc):
    """A second cone after the first one's end (the arc runs from (60, 0, 60) to the origin,
    leaving it along -Z), in its own transaction as a user's macro would be."""
    import GenCone

    doc.openTransaction("second cone")
    line = Part.makeLine(V(15, 0, -40), V(40, 0, -90))
    cone = GenCone.make_cone(line, Part.makeCircle(8.0), doc=doc, name="SecondCone")
    doc.commitTransaction()
    return cone


def sketches(doc):
    traj = doc.addObject("Sketcher::SketchObject", "Trajectory")
    traj.Placement = App.Placement(V(0, 0, 0), App.Rotation(V(1, 0, 0), 90))
    traj.addGeometry(Part.ArcOfCircle(Part.Circle(V(60, 0, 0), V(0, 0, 1), 60), 1.5707963, 3.1415926))
    sec = doc.addObject("Sketcher::SketchObject", "Section")
    sec.addGeometry(Part.Circle(V(0, 0, 0), V(0, 0, 1), 8))
    doc.recompute()
    return traj, sec


def run():
    Gui.activateWorkbench("GenConeWorkbench")
    wb = Gui.activeWorkbench()
    step("workbench", wb.MenuText)
    step("command_registered", "GenCone_GeneralizedCone" in Gui.listCommands())
    doc = App.newDocument("GuiTest")
    traj, sec = sketches(doc)

    # a selection without a section: the panel opens and asks for it, nothing is created;
    # Cancel closes it
    Gui.Selection.clearSelection()
    Gui.Selection.addSelection(doc.Name, traj.Name)
    Gui.runCommand("GenCone_GeneralizedCone")
    mw = Gui.getMainWindow()

    def visible_note():
        notes = [w for w in mw.findChildren(QtGui.QLabel, "inputsNote") if w.isVisible()]
        return notes[0] if notes else None

    wait_for(lambda: visible_note() is not None)
    note = visible_note()
    step("bad_selection_objects", len(doc.Objects))
    result["bad_selection_message"] = [note.text() if note is not None else None]
    for box in mw.findChildren(QtGui.QDialogButtonBox):
        b = box.button(QtGui.QDialogButtonBox.Cancel)
        if b is not None and b.isVisible():
            b.click()
            break
    wait_for(lambda: not Gui.Control.activeDialog())

    Gui.Selection.clearSelection()
    Gui.Selection.addSelection(doc.Name, traj.Name)
    Gui.Selection.addSelection(doc.Name, sec.Name)
    Gui.runCommand("GenCone_GeneralizedCone")
    cones = [o for o in doc.Objects if getattr(getattr(o, "Proxy", None), "Type", "") == "GeneralizedCone"]
    step("cones_after_command", len(cones))
    cone = cones[0]
    step("cone_valid", cone.Shape.isValid() and cone.Shape.ShapeType == "Solid")
    step("cone_volume", cone.Shape.Volume)
    step("inputs_hidden", [traj.ViewObject.Visibility, sec.ViewObject.Visibility])
    step("children", [c.Name for c in cone.ViewObject.Proxy.claimChildren()])
    step("icon_exists", os.path.exists(cone.ViewObject.Proxy.getIcon()))

    # the task panel, used through its widgets: OK commits, Cancel reverts
    open_panel(cone)
    step("task_panel_open", bool(Gui.Control.activeDialog()))
    edit_panel(lambda form: form.findChild(QtGui.QDoubleSpinBox, "profileScale").setValue(0.5), "Ok")
    step("scale_after_ok", cone.ProfileScale)
    step("volume_after_ok", cone.Shape.Volume)
    open_panel(cone)
    edit_panel(lambda form: form.findChild(QtGui.QDoubleSpinBox, "profileScale").setValue(2.0), "Cancel")
    step("scale_after_cancel", cone.ProfileScale)
    step("task_panel_closed", not Gui.Control.activeDialog())

    # Check with OCC: enabled on a cone only, its verdict in a message box
    from GenCone.gui import commands

    Gui.Selection.clearSelection()
    Gui.Selection.addSelection(doc.Name, traj.Name)
    step("check_enabled_on_a_sketch", commands.CommandCheckWithOCC().IsActive())
    Gui.Selection.clearSelection()
    Gui.Selection.addSelection(doc.Name, cone.Name)
    step("check_enabled_on_a_cone", commands.CommandCheckWithOCC().IsActive())
    verdict = []
    close_modal_later(verdict)
    Gui.runCommand("GenCone_CheckWithOCC")
    QtGui.QApplication.processEvents()
    step("check_message", verdict)

    # a second cone and the junction command on the two cones
    second = GenCone_make(doc)
    Gui.Selection.clearSelection()
    Gui.Selection.addSelection(doc.Name, cone.Name)
    Gui.Selection.addSelection(doc.Name, second.Name)
    Gui.runCommand("GenCone_ConeJunction")
    junctions = [o for o in doc.Objects if getattr(getattr(o, "Proxy", None), "Type", "") == "ConeJunction"]
    step("junctions_after_command", len(junctions))
    step("junction_valid", bool(junctions) and junctions[0].Shape.isValid() and junctions[0].Shape.ShapeType == "Solid")
    step("junction_children", [c.Name for c in junctions[0].ViewObject.Proxy.claimChildren()] if junctions else [])
    doc.undo()  # the junction
    doc.undo()  # the second cone
    doc.recompute()

    # the branched cone command: a tree of three lines, then a circle, selected in that order
    tree = doc.addObject("Part::Feature", "Tree")
    tree.Shape = Part.Compound([Part.makeLine(App.Vector(-30, 0, 0), App.Vector(0, 0, 0)),
                                Part.makeLine(App.Vector(0, 0, 0), App.Vector(15, 26, 0)),
                                Part.makeLine(App.Vector(0, 0, 0), App.Vector(15, -26, 0))])
    ring = doc.addObject("Part::Circle", "TreeSection")
    ring.Radius = 2.0
    doc.recompute()
    Gui.Selection.clearSelection()
    Gui.Selection.addSelection(doc.Name, tree.Name)
    Gui.Selection.addSelection(doc.Name, ring.Name)
    Gui.runCommand("GenCone_BranchedCone")
    branched = [o for o in doc.Objects if getattr(getattr(o, "Proxy", None), "Type", "") == "BranchedCone"]
    step("branched_after_command", len(branched))
    step("branched_valid", bool(branched) and branched[0].Shape.isValid() and branched[0].Shape.ShapeType == "Solid"
         and branched[0].Status == "OK")
    step("branched_children", [c.Name for c in branched[0].ViewObject.Proxy.claimChildren()] if branched else [])
    step("branched_icon", bool(branched) and os.path.exists(branched[0].ViewObject.Proxy.getIcon()))
    doc.undo()  # the branched cone
    step("branched_after_undo", len([o for o in doc.Objects
                                     if getattr(getattr(o, "Proxy", None), "Type", "") == "BranchedCone"]))
    doc.removeObject(tree.Name)
    doc.removeObject(ring.Name)
    doc.recompute()
    # three branches in 3D, then a circle for each, in the branches' order
    lines, rings = [], []
    for k, (a, b) in enumerate(((App.Vector(-30, 0, 0), App.Vector(0, 0, 0)), (App.Vector(0, 0, 0), App.Vector(18, 20, 9)),
                                (App.Vector(0, 0, 0), App.Vector(15, -22, -10)))):
        line = doc.addObject("Part::Feature", "Branch%d" % k)
        line.Shape = Part.makeLine(a, b)
        lines.append(line)
        ring = doc.addObject("Part::Circle", "Ring%d" % k)
        ring.Radius = (3.0, 2.0, 1.5)[k]
        rings.append(ring)
    doc.recompute()
    Gui.Selection.clearSelection()
    for obj in lines + rings:
        Gui.Selection.addSelection(doc.Name, obj.Name)
    Gui.runCommand("GenCone_BranchedCone")
    branched = [o for o in doc.Objects if getattr(getattr(o, "Proxy", None), "Type", "") == "BranchedCone"]
    step("branched_3d", [len(branched), bool(branched) and branched[0].Status == "OK" and branched[0].Shape.isValid(),
                         [o.Name for o in branched[0].Sections] if branched else []])
    doc.undo()
    for obj in lines + rings:
        doc.removeObject(obj.Name)
    doc.recompute()

    view = Gui.ActiveDocument.ActiveView
    view.viewIsometric()
    view.fitAll()
    QtGui.QApplication.processEvents()
    view.saveImage(SHOT, 800, 600, "White")
    step("screenshot", os.path.exists(SHOT) and os.path.getsize(SHOT) > 1000)

    doc.undo()  # the task-panel edit
    doc.undo()  # the cone
    doc.recompute()
    remaining = [o for o in doc.Objects if getattr(getattr(o, "Proxy", None), "Type", "") == "GeneralizedCone"]
    step("cones_after_undo", len(remaining))
    step("inputs_visible_after_undo", [traj.ViewObject.Visibility, sec.ViewObject.Visibility])


start(run)
