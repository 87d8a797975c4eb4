"""Task panel of a ConeJunction: the two cones (picked like the cone panel's inputs), how the
bridge is made (its tension: the length of its tangents, 1 the natural one), the method and the
tolerance. One persistent transaction: OK commits, Cancel restores; the preview recomputes
after a pause in editing, as the cone's panel does."""

import FreeCAD
import FreeCADGui
from PySide import QtCore, QtGui

from . import preferences
from .task_cone import LIVE_DELAY_MS


def _is_cone(obj):
    return getattr(getattr(obj, "Proxy", None), "Type", None) == "GeneralizedCone"


class TaskPanelJunction:
    def __init__(self, obj):
        self.obj = obj
        self.doc = obj.Document
        self.recomputes = 0
        self.timer = QtCore.QTimer()
        self.timer.setSingleShot(True)
        self.timer.setInterval(LIVE_DELAY_MS)
        self.timer.timeout.connect(self.recompute_now)
        FreeCAD.setActiveTransaction("Edit %s" % obj.Label, True)
        self.form = self._form()
        self.refresh()

    def _form(self):
        form = QtGui.QWidget()
        form.setObjectName("GenConeJunction")
        form.setWindowTitle("Cone junction")
        layout = QtGui.QFormLayout(form)
        self.names, self.picks = {}, {}
        for role, tip in (("First", "The cone whose end is joined"), ("Second", "The cone whose start is joined")):
            line = QtGui.QHBoxLayout()
            name = QtGui.QLineEdit()
            name.setReadOnly(True)
            name.setObjectName("junction%sName" % role)
            button = QtGui.QPushButton("Pick…")
            button.setObjectName("pick%s" % role)
            button.setCheckable(True)
            button.setToolTip(tip + ": press, select a generalized cone, press Done")
            button.clicked.connect(lambda *args, r=role: self.toggle_pick(r))
            line.addWidget(name, 1)
            line.addWidget(button)
            layout.addRow(role + " cone", line)
            self.names[role], self.picks[role] = name, button
        self.method = QtGui.QComboBox()
        self.method.setObjectName("junctionMethod")
        self.method.addItems(self.obj.getEnumerationsOfProperty("Method"))
        self.method.setToolTip("Bridge: both cones as they are, joined G1 by a bridge (any trajectories). "
                               "Concatenation: one C2 surface through both cones (thesis III.2.3.1; smooth cones only)")
        self.method.currentTextChanged.connect(lambda t: self.set_property("Method", str(t)))
        layout.addRow("Method", self.method)
        self.tension = QtGui.QDoubleSpinBox()
        self.tension.setObjectName("junctionTension")
        self.tension.setRange(0.05, 20.0)
        self.tension.setDecimals(3)
        self.tension.setSingleStep(0.1)
        self.tension.setToolTip("Length of the bridge's tangents, 1 the natural one: lower makes a tighter bend "
                                "near the gap, higher a longer sweep out of each cone")
        self.tension.valueChanged.connect(lambda v: self.set_property("Tension", float(v)))
        layout.addRow("Tension", self.tension)
        self.tolerance = QtGui.QDoubleSpinBox()
        self.tolerance.setObjectName("junctionTolerance")
        self.tolerance.setRange(0.0, 10.0)
        self.tolerance.setDecimals(6)
        self.tolerance.setSingleStep(0.001)
        self.tolerance.setToolTip("Largest distance to the exact cones, mm (0: the smaller of the cones' tolerances)")
        self.tolerance.valueChanged.connect(lambda v: self.set_property("Tolerance", float(v)))
        layout.addRow("Tolerance", self.tolerance)
        self.status = QtGui.QLabel()
        self.status.setObjectName("junctionStatus")
        self.status.setWordWrap(True)
        layout.addRow(self.status)
        self.live = QtGui.QCheckBox("Live preview")
        self.live.setChecked(preferences.live_preview())
        layout.addRow(self.live)
        return form

    def refresh(self):
        self._filling = True
        try:
            for role in ("First", "Second"):
                link = getattr(self.obj, role)
                self.names[role].setText(link.Label if link is not None else "")
            self.method.setCurrentText(self.obj.Method)
            self.tension.setValue(self.obj.Tension)
            self.tolerance.setValue(self.obj.Tolerance.Value)
        finally:
            self._filling = False
        text = self.obj.Status or ""
        ok = text in ("", "OK")
        self.status.setText("" if ok else text)
        self.status.setStyleSheet("" if ok else "color: #b00020")
        self.tension.setEnabled(self.obj.Method == "Bridge")

    def toggle_pick(self, role):
        button = self.picks[role]
        if button.isChecked():
            button.setText("Done")
            FreeCADGui.Selection.clearSelection()
            return
        button.setText("Pick…")
        cones = [o for o in FreeCADGui.Selection.getSelection() if _is_cone(o)]
        if not cones:
            self.status.setText("select a generalized cone for the %s cone, then press Done" % role.lower())
            return
        self.set_property(role, cones[0])
        self.refresh()

    def set_property(self, prop, value):
        if getattr(self, "_filling", False) or getattr(self.obj, prop) == value:
            return
        setattr(self.obj, prop, value)
        if self.live.isChecked():
            self.timer.start()

    def recompute_now(self):
        self.timer.stop()
        self.doc.recompute()
        self.recomputes += 1
        self.refresh()

    def getStandardButtons(self):
        return int(QtGui.QDialogButtonBox.Ok | QtGui.QDialogButtonBox.Cancel)

    def accept(self):
        self.timer.stop()
        self.doc.recompute()
        FreeCAD.closeActiveTransaction()
        FreeCADGui.ActiveDocument.resetEdit()
        return True

    def reject(self):
        self.timer.stop()
        FreeCAD.closeActiveTransaction(True)
        self.doc.recompute()
        FreeCADGui.ActiveDocument.resetEdit()
        return True
