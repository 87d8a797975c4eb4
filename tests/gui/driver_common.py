"""What the GUI drivers (gui_driver.py, panel_driver.py, render_driver.py) share, inside the real
FreeCAD GUI: the report (``result``, rewritten at every :func:`step` so that a hang shows where
it happened, written out in full at the end), waiting on the event loop, and :func:`start`,
which runs the driver from a QTimer once the main window is up and leaves with os._exit
(closing the window would wait on dialogs). gui_runner.run_driver puts this folder in
GENCONE_GUI_DIR for the drivers' import."""

import json
import os
import time
import traceback

from PySide import QtCore, QtGui

OUT = os.environ["GENCONE_GUI_OUT"]
result = {"steps": [], "errors": []}


def step(name, value=True):
    """Record a step; the partial report is rewritten each time."""
    result["steps"].append(name)
    result[name] = value
    with open(OUT + ".partial", "w") as f:
        json.dump(result, f, indent=1, default=str)


def wait_for(condition, seconds=20.0):
    """Process events until ``condition()`` holds (a busy machine can take a while to open or
    close a task panel); returns whether it did."""
    end = time.time() + seconds
    while not condition():
        if time.time() > end:
            return False
        QtGui.QApplication.processEvents()
        time.sleep(0.02)
    return True


def settle(seconds):
    """Process events for ``seconds``."""
    end = time.time() + seconds
    while time.time() < end:
        QtGui.QApplication.processEvents()
        time.sleep(0.01)


def start(run, delay_ms=500):
    """Run ``run()`` from the event loop, record any exception, write the report, leave."""

    def main():
        try:
            run()
        except Exception:
            result["errors"].append(traceback.format_exc())
        with open(OUT, "w") as f:
            json.dump(result, f, indent=1, default=str)
        os._exit(0)

    QtCore.QTimer.singleShot(delay_ms, main)
