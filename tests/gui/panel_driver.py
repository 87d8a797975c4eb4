"""Runs inside the real FreeCAD GUI (under Xvfb): the cone's task panel as a user drives it —
inputs selected in any order, picked with the panel's buttons, a law point dragged with the
mouse (QTest), typing that recomputes once after a pause, the failure marker and the report
view's text, the preferences page. Started by tests/gui/test_gui_panel.py; writes what it saw
to GENCONE_GUI_OUT (JSON) and leaves with os._exit.
"""

import math
import os
import sys

import FreeCAD as App
import FreeCADGui as Gui
import Part
from PySide import QtCore, QtGui

sys.path.insert(0, os.environ["GENCONE_GUI_DIR"])
from driver_common import settle, start, step, wait_for  # noqa: E402

try:
    from PySide import QtTest
except ImportError:  # FreeCAD's shim lacks QtTest on some builds: the binding's own module
    try:
        from PySide2 import QtTest  # noqa: F401
    except ImportError:
        from PySide6 import QtTest  # noqa: F401

SHOTS = os.environ.get("GENCONE_GUI_SHOTS", "")
V = App.Vector
XZ = App.Placement(V(0, 0, 0), App.Rotation(V(1, 0, 0), 90))







def sketch(doc, name, geometry, placement=None):
    sk = doc.addObject("Sketcher::SketchObject", name)
    if placement is not None:
        sk.Placement = placement
    for g in geometry:
        sk.addGeometry(g, False)
    return sk


def cones(doc):
    return [o for o in doc.Objects if getattr(getattr(o, "Proxy", None), "Type", "") == "GeneralizedCone"]


def select(doc, *objs):
    Gui.Selection.clearSelection()
    for o in objs:
        if isinstance(o, tuple):
            Gui.Selection.addSelection(doc.Name, o[0].Name, o[1])
        else:
            Gui.Selection.addSelection(doc.Name, o.Name)
    QtGui.QApplication.processEvents()


def widget(name, cls=QtGui.QWidget):
    """The visible widget of that name (a closed panel's widgets may linger, hidden)."""
    found = [w for w in Gui.getMainWindow().findChildren(cls, name) if w.isVisible()]
    return found[0] if found else None


def press_dialog_button(which):
    mw = Gui.getMainWindow()
    button = QtGui.QDialogButtonBox.Ok if which == "Ok" else QtGui.QDialogButtonBox.Cancel
    for box in mw.findChildren(QtGui.QDialogButtonBox):
        b = box.button(button)
        if b is not None and b.isVisible():
            b.click()
            break
    wait_for(lambda: not Gui.Control.activeDialog())


def report_text():
    mw = Gui.getMainWindow()
    texts = [w.toPlainText() for w in mw.findChildren(QtGui.QTextEdit) if "Report" in (w.objectName() + w.windowTitle())]
    if not texts:
        texts = [w.toPlainText() for w in mw.findChildren(QtGui.QTextEdit)]
    return "\n".join(texts)


def clear_report():
    mw = Gui.getMainWindow()
    for w in mw.findChildren(QtGui.QTextEdit):
        if "Report" in (w.objectName() + w.windowTitle()):
            w.clear()


class Recomputes:
    """Counts the document's recomputes (a document observer: FreeCAD's own signal)."""

    def __init__(self):
        self.count = 0
        self.busy = []  # whether the panel's busy bar showed as each recompute started

    def slotBeforeRecomputeDocument(self, doc):
        bar = widget("busy", QtGui.QProgressBar)
        self.busy.append(bar is not None and bar.isVisible())

    def slotRecomputedDocument(self, doc):
        self.count += 1


def drag_to(widget, pos):
    """A mouse move with the left button held (Qt 5's QTest.mouseMove moves the system cursor
    and sends no button state, which Xvfb does not turn into a drag)."""
    event = QtGui.QMouseEvent(QtCore.QEvent.MouseMove, QtCore.QPointF(pos), QtCore.Qt.LeftButton,
                              QtCore.Qt.LeftButton, QtCore.Qt.NoModifier)
    QtGui.QApplication.sendEvent(widget, event)
    QtGui.QApplication.processEvents()


def shoot(name, part="GenConeLaws"):
    """A picture for the docs: the task panel's box ``part`` beside the 3D view (FreeCAD's own
    saveImage: a grab of the GL widget is blank under Xvfb), side by side in one PNG."""
    if not SHOTS:
        return
    QtGui.QApplication.processEvents()
    view_file = os.path.join(SHOTS, "_view.png")
    view = Gui.ActiveDocument.ActiveView
    view.viewIsometric()
    view.fitAll()
    view.saveImage(view_file, 560, 520, "White")
    box = Gui.getMainWindow().findChild(QtGui.QWidget, part)
    left = box.grab() if box is not None else QtGui.QPixmap(10, 10)
    right = QtGui.QPixmap(view_file)
    out = QtGui.QPixmap(left.width() + right.width() + 12, max(left.height(), right.height()))
    out.fill(QtGui.QColor("white"))
    painter = QtGui.QPainter(out)
    painter.drawPixmap(0, 0, left)
    painter.drawPixmap(left.width() + 12, 0, right)
    painter.end()
    out.save(os.path.join(SHOTS, name))
    os.remove(view_file)


def run():
    Gui.activateWorkbench("GenConeWorkbench")
    from GenCone.gui import commands, task_cone

    counter = Recomputes()
    App.addDocumentObserver(counter)
    doc = App.newDocument("PanelTest")
    mw = Gui.getMainWindow()
    mw.resize(1280, 900)
    for dock in mw.findChildren(QtGui.QDockWidget):
        if dock.objectName() in ("Combo View", "ComboView") or "Combo" in dock.windowTitle():
            mw.resizeDocks([dock], [380], QtCore.Qt.Horizontal)
    path = sketch(doc, "Path", [Part.LineSegment(V(0, 0, 0), V(0, 60, 0))], XZ)
    ring = sketch(doc, "Ring", [Part.Circle(V(0, 0, 0), V(0, 0, 1), 5)])
    taper = sketch(doc, "Profile", [Part.LineSegment(V(0, 1, 0), V(60, 0.5, 0))],
                   App.Placement(V(20, 0, 0), App.Rotation()))
    other = sketch(doc, "Other", [Part.LineSegment(V(40, 0, 0), V(40, 50, 0))])
    box = doc.addObject("Part::Box", "Box")
    doc.recompute()
    command = commands.CommandGeneralizedCone()
    step("freecad_version", int(App.Version()[0]))

    # IsActive: a solid alone is nothing usable; an empty selection opens the panel
    select(doc, box)
    step("active_on_a_box", command.IsActive())
    select(doc)
    step("active_on_nothing", command.IsActive())
    select(doc, ring)
    step("active_on_a_section", command.IsActive())

    # reversed order: profile (named so, drawn at the part's size), section, trajectory
    select(doc, taper, ring, path)
    Gui.runCommand("GenCone_GeneralizedCone")
    QtGui.QApplication.processEvents()
    made = cones(doc)
    step("reversed_made", len(made))
    if made:
        c = made[0]
        step("reversed_units", c.ProfileUnits)
        step("reversed_volume", c.Shape.Volume)
        step("reversed_inputs", [c.Trajectory[0].Name, c.Section.Name, c.Profile.Name if c.Profile else None])
    doc.undo()
    doc.recompute()
    step("after_undo", len(cones(doc)))

    # ambiguous: two open curves and a section: the panel asks; the user picks the trajectory
    select(doc, other, ring, path)
    Gui.runCommand("GenCone_GeneralizedCone")
    wait_for(lambda: widget("GenConeInputs") is not None)
    note = widget("inputsNote", QtGui.QLabel)
    step("ambiguous_question", note.text() if note else None)
    step("ambiguous_made_before_pick", len(cones(doc)))
    pick = widget("pick_trajectory", QtGui.QPushButton)
    pick.click()
    step("pick_button_says", pick.text())
    select(doc, (path, "Edge1"))
    pick.click()
    QtGui.QApplication.processEvents()
    made = cones(doc)
    step("ambiguous_made_after_pick", len(made))
    step("ambiguous_listed", [widget("trajectoryList", QtGui.QListWidget).item(i).text()
                              for i in range(widget("trajectoryList", QtGui.QListWidget).count())])
    press_dialog_button("Ok")
    cone = cones(doc)[0]
    step("ambiguous_cone", [cone.Trajectory[0].Name, list(cone.Trajectory[1]), cone.Section.Name, cone.Status])
    step("ambiguous_volume", cone.Shape.Volume)

    # edges added to the trajectory with Add…, removed with Remove; Cancel restores the one edge
    s45 = math.sin(math.pi / 4)
    two = doc.addObject("Part::Feature", "TwoEdges")
    two.Shape = Part.Wire([Part.makeLine(V(100, 0, 0), V(100, 0, 40)),
                           Part.Arc(V(100, 0, 40), V(100 + 20 * (1 - s45), 0, 40 + 20 * s45), V(120, 0, 60)).toShape()])
    doc.recompute()
    import GenCone

    partial = GenCone.make_cone((two, ["Edge1"]), Part.makeCircle(2.0), doc=doc, name="Partial")
    Gui.ActiveDocument.setEdit(partial.Name, 0)
    wait_for(lambda: widget("pick_edges", QtGui.QPushButton) is not None)
    add = widget("pick_edges", QtGui.QPushButton)
    add.click()
    select(doc, (two, "Edge2"))
    add.click()
    settle(task_cone.LIVE_DELAY_MS / 1000.0 + 0.5)
    step("edges_added", [list(partial.Trajectory[1]), partial.Status,
                         partial.Shape.Volume / (math.pi * 4 * (40 + 20 * math.pi / 2))])
    listed = widget("trajectoryList", QtGui.QListWidget)
    listed.setCurrentRow(0)
    widget("removeEdge", QtGui.QPushButton).click()
    step("edges_after_remove", list(partial.Trajectory[1]))
    press_dialog_button("Cancel")
    step("edges_after_cancel", list(partial.Trajectory[1]))
    doc.removeObject(partial.Name)
    doc.recompute()

    # empty selection: the panel collects the inputs; Cancel removes the cone it made
    select(doc)
    Gui.runCommand("GenCone_GeneralizedCone")
    wait_for(lambda: widget("GenConeInputs") is not None)
    for role, obj in (("section", ring), ("trajectory", other)):
        b = widget("pick_" + role, QtGui.QPushButton)
        b.click()
        select(doc, obj)
        b.click()
        QtGui.QApplication.processEvents()
    step("empty_made", len(cones(doc)))
    press_dialog_button("Cancel")
    doc.recompute()
    step("empty_after_cancel", len(cones(doc)))

    # the law editor: drag the profile's end point up with the mouse
    Gui.ActiveDocument.setEdit(cone.Name, 0)
    wait_for(lambda: widget("lawPlot") is not None)
    plot = widget("lawPlot")
    selector = widget("lawSelector", QtGui.QComboBox)
    selector.setCurrentText("Profile")
    QtGui.QApplication.processEvents()
    step("plot_points_before", list(plot.points))
    start = plot.screen_position(1)
    target = QtCore.QPoint(start.x(), start.y() - 40)
    before = counter.count
    QtTest.QTest.mousePress(plot, QtCore.Qt.LeftButton, QtCore.Qt.NoModifier, start)
    for k in range(1, 9):
        drag_to(plot, QtCore.QPoint(start.x(), start.y() - 5 * k))
    QtTest.QTest.mouseRelease(plot, QtCore.Qt.LeftButton, QtCore.Qt.NoModifier, target)
    QtGui.QApplication.processEvents()
    step("plot_points_after", list(plot.points))
    step("profile_points_property", [(v.x, v.y) for v in cone.ProfilePoints])
    step("recomputes_right_after_drag", counter.count - before)
    settle(task_cone.LIVE_DELAY_MS / 1000.0 + 0.6)
    step("recomputes_after_pause", counter.count - before)
    step("busy_on_a_fast_recompute", counter.busy[-1])
    r1 = plot.points[-1][1]
    step("volume_after_drag", [cone.Shape.Volume, math.pi * 25 * 60 * (1 + r1 + r1 * r1) / 3.0])
    # double click adds a point between its neighbours, Delete removes it
    mid = QtCore.QPoint((plot.screen_position(0).x() + plot.screen_position(1).x()) // 2,
                        (plot.screen_position(0).y() + plot.screen_position(1).y()) // 2 - 25)
    QtTest.QTest.mouseDClick(plot, QtCore.Qt.LeftButton, QtCore.Qt.NoModifier, mid)
    QtGui.QApplication.processEvents()
    step("points_after_double_click", len(cone.ProfilePoints))
    table = widget("lawTable", QtGui.QTableWidget)
    step("table_rows", table.rowCount())
    QtTest.QTest.keyClick(plot, QtCore.Qt.Key_Delete)
    QtGui.QApplication.processEvents()
    step("points_after_delete", len(cone.ProfilePoints))
    # a table cell typed in moves the point
    table.item(0, 1).setText("0.8")
    QtGui.QApplication.processEvents()
    step("first_point_after_table", (cone.ProfilePoints[0].x, cone.ProfilePoints[0].y))

    # typing in a spin box: one recompute after the pause, not one per keystroke
    settle(task_cone.LIVE_DELAY_MS / 1000.0 + 0.3)
    spin = widget("profileScale", QtGui.QDoubleSpinBox)
    before = counter.count
    spin.selectAll()
    spin.setFocus()
    QtTest.QTest.keyClicks(spin.findChild(QtGui.QLineEdit), "1.25")
    QtGui.QApplication.processEvents()
    step("recomputes_while_typing", counter.count - before)
    settle(task_cone.LIVE_DELAY_MS / 1000.0 + 0.6)
    step("recomputes_after_typing", counter.count - before)
    step("scale_typed", cone.ProfileScale)

    # the other laws show in the same plot
    shown = {}
    for law in ("Twist", "Profile 2", "Orientation about N"):
        selector.setCurrentText(law)
        QtGui.QApplication.processEvents()
        shown[law] = [plot.kind, len(plot.points), plot.editable]
    step("other_laws", shown)
    selector.setCurrentText("Twist")
    QtGui.QApplication.processEvents()
    QtTest.QTest.mouseDClick(plot, QtCore.Qt.LeftButton, QtCore.Qt.NoModifier,
                             QtCore.QPoint(plot.width() // 2, plot.height() // 3))
    QtGui.QApplication.processEvents()
    step("twist_points", [(v.x, v.y) for v in cone.TwistPoints])
    selector.setCurrentText("Profile")
    Gui.runCommand("Std_ViewFitAll")  # a command while the panel is open commits nothing
    QtGui.QApplication.processEvents()
    step("objects_before_cancel", sorted(o.Name for o in doc.Objects))
    press_dialog_button("Cancel")
    step("cancel_restores", [len(cone.ProfilePoints), len(cone.TwistPoints), cone.ProfileScale])

    # a failure with a place: a section wider than the bend folds (local overlap at some p)
    arc = sketch(doc, "Arc", [Part.ArcOfCircle(Part.Circle(V(60, 0, 0), V(0, 0, 1), 60), 1.5707963, 3.1415926)], XZ)
    small = sketch(doc, "Small", [Part.Circle(V(0, 0, 0), V(0, 0, 1), 8)])
    doc.recompute()

    bent = GenCone.make_cone(arc, small, doc=doc, name="Bent")
    good_volume = bent.Shape.Volume
    clear_report()
    bent.ProfileScale = 9.0  # radius 72 on a bend of radius 60
    doc.recompute()
    QtGui.QApplication.processEvents()
    text = report_text()
    step("failed_status", bent.Status)
    step("failed_places", list(bent.FindingPlaces))
    step("failed_volume_kept", abs(bent.Shape.Volume - good_volume) < 1e-6)
    step("report_text", text)
    step("failed_state", list(bent.State))
    root = bent.ViewObject.RootNode
    names = [root.getChild(i).getName() for i in range(root.getNumChildren())]
    step("marker_shown", "GenConeMarker" in [str(n) for n in names])
    step("failed_icon", os.path.basename(bent.ViewObject.Proxy.getIcon()))
    settle(0.6)  # the tree updates its icons on a timer
    if SHOTS:
        for t in mw.findChildren(QtGui.QTreeWidget):
            if t.findItems("Bent", QtCore.Qt.MatchRecursive | QtCore.Qt.MatchExactly):
                t.grab().save(os.path.join(SHOTS, "_tree.png"))
    Gui.ActiveDocument.setEdit(bent.Name, 0)
    wait_for(lambda: widget("findingsList") is not None)
    findings = widget("findingsList", QtGui.QListWidget)
    step("findings_listed", findings.count())
    findings.setCurrentRow(0)
    QtGui.QApplication.processEvents()
    step("marker_chosen", bent.ViewObject.Proxy.chosen)
    press_dialog_button("Cancel")
    bent.ProfileScale = 1.0
    doc.recompute()
    names = [str(root.getChild(i).getName()) for i in range(root.getNumChildren())]
    step("marker_gone_when_fixed", "GenConeMarker" not in names and bent.Status == "OK")
    step("fixed_icon", os.path.basename(bent.ViewObject.Proxy.getIcon()))

    # the preferences page: its widgets store the defaults new cones get
    from GenCone.gui import preferences

    prefs = preferences.group()
    prefs.SetFloat("Tolerance", 0.0005)
    prefs.SetInt("FrameMode", 1)
    select(doc, ring, path)
    Gui.runCommand("GenCone_GeneralizedCone")
    QtGui.QApplication.processEvents()
    newest = cones(doc)[-1]
    step("preference_defaults", [newest.Tolerance.Value, newest.FrameMode])
    prefs.RemFloat("Tolerance")
    prefs.RemInt("FrameMode")
    found = []

    def look_at_preferences():
        dialog = QtGui.QApplication.activeModalWidget()
        if dialog is None:
            QtCore.QTimer.singleShot(200, look_at_preferences)
            return
        page = dialog.findChild(QtGui.QWidget, "GenConePreferences")
        found.append(page is not None)
        if page is not None:
            found.append(sorted(w.objectName() for w in page.findChildren(QtGui.QWidget)
                                if w.objectName() in ("tolerance", "angularTolerance", "frameMode", "livePreview")))
        dialog.reject()

    QtCore.QTimer.singleShot(300, look_at_preferences)
    Gui.runCommand("Std_DlgPreferences")
    QtGui.QApplication.processEvents()
    step("preferences_page", found)
    step("help_file", os.path.exists(task_cone.help_url().toLocalFile()))
    # the tree's mark of the failed cone, as FreeCAD draws it
    tree = mw.findChildren(QtGui.QTreeWidget)
    marks = []
    for t in tree:
        for item in t.findItems("Bent", QtCore.Qt.MatchRecursive | QtCore.Qt.MatchExactly):
            marks.append([item.foreground(0).color().name(), item.toolTip(0)[:200]])
    step("tree_marks", marks)

    # a slow cone (a 120-point 3D spline at Tolerance 1e-6, ~1.2 s): once a recompute has taken
    # over half a second, the next shows the busy bar
    wiggle = Part.BSplineCurve()
    wiggle.interpolate([V(10 * i, 8 * math.sin(i), 6 * math.cos(1.3 * i)) for i in range(120)])
    bar = Part.makePolygon([V(-2, -1, 0), V(2, -1, 0), V(2, 1, 0), V(-2, 1, 0), V(-2, -1, 0)])
    slow = GenCone.make_cone(wiggle.toShape(), bar, doc=doc, twist=300, profile=[(0, 1), (0.5, 1.5), (1, 1)],
                             tolerance=1e-6, name="Slow")
    Gui.ActiveDocument.setEdit(slow.Name, 0)
    wait_for(lambda: widget("update", QtGui.QPushButton) is not None)
    update = widget("update", QtGui.QPushButton)
    slow.ProfileScale = 0.95
    update.click()  # ~1.2 s, no bar yet: the panel has not seen a slow recompute
    first = counter.busy[-1]
    panel_seconds = task_cone.SLOW_SECONDS
    slow.ProfileScale = 0.9
    update.click()
    step("busy_on_slow_recomputes", [first, counter.busy[-1], panel_seconds])
    step("busy_hidden_after", widget("busy", QtGui.QProgressBar) is None)
    press_dialog_button("Cancel")
    doc.removeObject(slow.Name)

    # the junction's panel: a line and a tangent arc joined to a straight cone; the tension
    # typed in recomputes once after the pause, Cancel restores it

    s45 = math.sin(math.pi / 4)
    bend = Part.Wire([Part.makeLine(V(0, 0, 0), V(0, 0, 40)),
                      Part.Arc(V(0, 0, 40), V(10 * (1 - s45), 0, 40 + 10 * s45), V(10, 0, 50)).toShape()])
    a = GenCone.make_cone(bend, Part.makeCircle(3.0), doc=doc, name="Bend")
    b = GenCone.make_cone(Part.makeLine(V(40, 0, 50), V(80, 0, 50)), Part.makeCircle(4.0), doc=doc, name="Straight")
    junction = GenCone.make_junction(a, b)
    natural = junction.Shape.Volume
    Gui.ActiveDocument.setEdit(junction.Name, 0)
    wait_for(lambda: widget("junctionTension") is not None)
    before = counter.count
    widget("junctionTension", QtGui.QDoubleSpinBox).setValue(0.5)
    step("junction_recomputes_at_once", counter.count - before)
    settle(task_cone.LIVE_DELAY_MS / 1000.0 + 0.6)
    step("junction_recomputes_after_pause", counter.count - before)
    step("junction_tension", [junction.Tension, junction.Status, junction.Shape.Volume < natural])
    step("junction_names", [widget("junctionFirstName", QtGui.QLineEdit).text(),
                            widget("junctionSecondName", QtGui.QLineEdit).text()])
    press_dialog_button("Cancel")
    doc.recompute()
    step("junction_after_cancel", [junction.Tension, abs(junction.Shape.Volume - natural) < 1e-6])

    showcase()


def showcase():
    """The README's pictures: a vase whose profile goes back and forth, edited in its panel,
    and a fold marked on a bent tube."""
    import GenCone

    doc = App.newDocument("Showcase")
    axis = sketch(doc, "Axis", [Part.LineSegment(V(0, 0, 0), V(0, 80, 0))], XZ)
    square = sketch(doc, "Square", [Part.LineSegment(V(-8, -8, 0), V(8, -8, 0)), Part.LineSegment(V(8, -8, 0), V(8, 8, 0)),
                                    Part.LineSegment(V(8, 8, 0), V(-8, 8, 0)), Part.LineSegment(V(-8, 8, 0), V(-8, -8, 0))])
    doc.recompute()
    vase = GenCone.make_cone(axis, square, profile=[(0, 1.0), (0.35, 1.7), (0.5, 1.2), (0.42, 0.8), (0.7, 0.7), (1, 1.1)],
                             twist=90.0, doc=doc, name="Vase")
    for o in (axis, square):
        o.ViewObject.Visibility = False
    Gui.ActiveDocument.setEdit(vase.Name, 0)
    wait_for(lambda: widget("lawPlot") is not None)
    widget("lawSelector", QtGui.QComboBox).setCurrentText("Profile")
    settle(0.3)
    shoot("gui_panel.png")
    press_dialog_button("Cancel")
    doc.removeObject(vase.Name)
    arc = sketch(doc, "Arc", [Part.ArcOfCircle(Part.Circle(V(60, 0, 0), V(0, 0, 1), 60), 1.5707963, 3.1415926)], XZ)
    small = sketch(doc, "Small", [Part.Circle(V(0, 0, 0), V(0, 0, 1), 8)])
    doc.recompute()
    bent = GenCone.make_cone(arc, small, profile=[(0, 1), (0.5, 2.5), (1, 1)], doc=doc, name="Bent")
    bent.ProfilePoints = [V(0, 1, 0), V(0.5, 8, 0), V(1, 1, 0)]
    doc.recompute()
    Gui.ActiveDocument.setEdit(bent.Name, 0)
    wait_for(lambda: widget("findingsList") is not None)
    settle(0.3)
    shoot("gui_failure.png", "GenConeFindings")
    press_dialog_button("Cancel")


start(run)
