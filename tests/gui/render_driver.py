"""Runs inside the real FreeCAD GUI (under Xvfb): the exact view against FreeCAD's own.

A tube along a 3D spline seen from the isometric camera: FreeCAD's tessellated view
(``saveImage``) and GenCone's ray-traced one (``render_exact_view``, the same camera and size)
must cover the same pixels; the "Render exact view" command shows its PNG in a window. Writes
JSON to GENCONE_GUI_OUT, the two pictures into GENCONE_GUI_SHOTS, and leaves with os._exit.
"""

import math
import os
import sys

import FreeCAD as App
import FreeCADGui as Gui
import Part
from PySide import QtCore, QtGui

sys.path.insert(0, os.environ["GENCONE_GUI_DIR"])
from driver_common import OUT, start, step  # noqa: E402

SHOTS = os.environ.get("GENCONE_GUI_SHOTS", os.path.dirname(OUT))
V = App.Vector



def mask(path, threshold=235):
    """The pixels of a PNG that are not background (white), read by Qt."""
    image = QtGui.QImage(path)
    w, h = image.width(), image.height()
    out = set()
    for y in range(h):
        for x in range(w):
            c = QtGui.QColor(image.pixel(x, y))
            if min(c.red(), c.green(), c.blue()) < threshold:
                out.add((x, y))
    return (w, h), out


def run():
    import GenCone

    doc = App.newDocument("ExactView")
    spine = doc.addObject("Part::Feature", "Spine")
    curve = Part.BSplineCurve()
    curve.interpolate([V(12 * i, 6 * math.sin(0.9 * i), 4 * math.cos(0.7 * i)) for i in range(8)])
    spine.Shape = curve.toShape()
    ring = doc.addObject("Part::Feature", "Ring")
    ring.Shape = Part.Wire(Part.makeCircle(2.5))
    cone = GenCone.make_cone(spine, ring, doc=doc, profile=[(0, 1.0), (0.5, 1.6), (1, 0.7)])
    doc.recompute()
    Gui.activateWorkbench("GenConeWorkbench")
    view = Gui.ActiveDocument.ActiveView
    view.setCameraType("Orthographic")
    view.viewIsometric()
    view.fitAll()
    camera = view.getCameraNode()
    camera.height.setValue(0.6 * camera.height.getValue())  # closer than fitAll's margin
    QtGui.QApplication.processEvents()
    step("cone_ok", cone.Status == "OK")
    tess = os.path.join(SHOTS, "exact_view_tessellated.png")
    exact = os.path.join(SHOTS, "exact_view.png")
    view.saveImage(tess, 480, 320, "White")
    App.Console.PrintMessage("rendering\n")
    GenCone.render_exact_view([cone], path=exact, size=(480, 320), shadows=True)
    (size_t, a), (size_e, b) = mask(tess), mask(exact)
    step("sizes", [list(size_t), list(size_e)])
    step("coverage", [len(a), len(b), len(a & b), len(a | b)])
    # the perspective camera too, at a smaller size
    view.setCameraType("Perspective")
    view.fitAll()
    QtGui.QApplication.processEvents()
    tess_p = os.path.join(SHOTS, "exact_view_tessellated_perspective.png")
    exact_p = os.path.join(SHOTS, "exact_view_perspective.png")
    view.saveImage(tess_p, 240, 200, "White")
    GenCone.render_exact_view([cone], path=exact_p, size=(240, 200))
    (_, a), (_, b) = mask(tess_p), mask(exact_p)
    step("coverage_perspective", [len(a), len(b), len(a & b), len(a | b)])
    view.setCameraType("Orthographic")
    view.fitAll()
    QtGui.QApplication.processEvents()

    # the command: enabled with a cone in the document, its picture in a window
    from GenCone.gui import commands

    step("command_active", commands.CommandRenderExactView().IsActive())
    Gui.Selection.clearSelection()
    Gui.Selection.addSelection(doc.Name, cone.Name)
    Gui.runCommand("GenCone_RenderExactView")
    QtGui.QApplication.processEvents()
    windows = [w for w in QtGui.QApplication.topLevelWidgets() if w.objectName() == "GenConeExactView"]
    windows += Gui.getMainWindow().findChildren(QtGui.QDialog, "GenConeExactView")
    shown = windows[0].findChild(QtGui.QLabel, "exactViewImage").pixmap() if windows else None
    step("command_window", [len(windows) > 0, None if shown is None else [shown.width(), shown.height()],
                            list(view.getSize())])
    # the window's Shadows box renders the same cones again, with shadows, into the same file
    saved = os.path.join(os.path.dirname(doc.FileName) if doc.FileName else __import__("tempfile").gettempdir(),
                         "%s_exact_view.png" % doc.Name)
    before = os.stat(saved).st_mtime_ns if os.path.exists(saved) else None
    box = windows[0].findChild(QtGui.QCheckBox, "exactViewShadows") if windows else None
    if box is not None:
        import time

        time.sleep(0.05)
        box.setChecked(True)
        QtGui.QApplication.processEvents()
    after = os.stat(saved).st_mtime_ns if os.path.exists(saved) else None
    again = windows[0].findChild(QtGui.QLabel, "exactViewImage").pixmap() if windows else None
    step("shadows_again", [box is not None, before is not None and after is not None and after > before,
                           None if again is None else [again.width(), again.height()]])
    for w in windows:
        w.close()
    try:
        GenCone.render_exact_view([spine])
        step("bad_object", "no error")
    except Exception as err:  # noqa: BLE001
        step("bad_object", str(err))


start(run)
