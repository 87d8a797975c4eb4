"""Render out/<name>.png for every out/<name>.FCStd, inside the FreeCAD GUI (under Xvfb).

Run as: xvfb-run -a freecad scripts/render_examples.py   (GENCONE_OUT names the folder)
The inputs stay hidden as the command leaves them; the cone is shown alone, isometric.
"""

import glob
import os
import traceback

import FreeCAD as App
import FreeCADGui as Gui
from PySide import QtCore, QtGui

OUT = os.environ.get("GENCONE_OUT", os.path.join(os.getcwd(), "out"))
COLOR = (0.35, 0.62, 0.86)


def render():
    status = 0
    for path in sorted(glob.glob(os.path.join(OUT, "*.FCStd"))):
        name = os.path.splitext(os.path.basename(path))[0]
        try:
            doc = App.openDocument(path)
            Gui.activateWorkbench("GenConeWorkbench")
            kinds = ("GeneralizedCone", "ConeJunction", "BranchedCone")
            results = [o for o in doc.Objects if getattr(getattr(o, "Proxy", None), "Type", "") in kinds]
            joined = {c.Name for o in results for c in (getattr(o, "First", None), getattr(o, "Second", None)) if c}
            for obj in doc.Objects:
                vobj = obj.ViewObject
                if vobj is None:
                    continue
                is_cone = obj in results and obj.Name not in joined
                vobj.Visibility = is_cone
                if is_cone:
                    vobj.ShapeColor = COLOR
                    vobj.LineColor = (0.1, 0.2, 0.3)
            view = Gui.getDocument(doc.Name).ActiveView
            view.viewIsometric()
            view.fitAll()
            QtGui.QApplication.processEvents()
            view.saveImage(os.path.join(OUT, name + ".png"), 800, 600, "White")
            App.closeDocument(doc.Name)
            print("rendered %s" % name)
        except Exception:
            traceback.print_exc()
            status = 1
    os._exit(status)


QtCore.QTimer.singleShot(500, render)
