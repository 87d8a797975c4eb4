"""Task panel editing a GeneralizedCone (SheetMetal's pattern: .ui file, expression bindings,
one transaction that OK commits and Cancel aborts)."""

import FreeCAD
import FreeCADGui

from .. import resources


class TaskPanelCone:
    def __init__(self, obj):
        self.obj = obj
        self.form = FreeCADGui.PySideUic.loadUi(resources.ui("TaskCone"))
        obj.Document.openTransaction("Edit %s" % obj.Label)
        f = self.form
        names = [o.Label for o in (obj.Trajectory[0] if obj.Trajectory else None, obj.Section, obj.Profile) if o is not None]
        f.inputs.setText(", ".join(names))
        f.profileScale.setValue(obj.ProfileScale)
        f.twist.setProperty("rawValue", obj.Twist.Value)
        f.tolerance.setProperty("rawValue", obj.Tolerance.Value)
        f.twistAlong.addItems(obj.getEnumerationsOfProperty("TwistAlong"))
        f.twistAlong.setCurrentText(obj.TwistAlong)
        f.frameMode.addItems(obj.getEnumerationsOfProperty("FrameMode"))
        f.frameMode.setCurrentText(obj.FrameMode)
        f.solid.setChecked(obj.Solid)
        self.bindings = []
        for widget, prop in ((f.twist, "Twist"), (f.tolerance, "Tolerance")):
            binding = FreeCADGui.ExpressionBinding(widget)
            binding.bind(obj, prop)
            self.bindings.append(binding)
        f.profileScale.valueChanged.connect(lambda v: self.set("ProfileScale", float(v)))
        f.twist.valueChanged.connect(lambda q: self.set("Twist", f.twist.property("rawValue")))
        f.tolerance.valueChanged.connect(lambda q: self.set("Tolerance", f.tolerance.property("rawValue")))
        f.twistAlong.currentTextChanged.connect(lambda t: self.set("TwistAlong", str(t)))
        f.frameMode.currentTextChanged.connect(lambda t: self.set("FrameMode", str(t)))
        f.solid.toggled.connect(lambda b: self.set("Solid", bool(b)))
        self.show_status()

    def set(self, prop, value):
        if getattr(self.obj, prop) == value:
            return
        setattr(self.obj, prop, value)
        self.obj.Document.recompute()
        self.show_status()

    def show_status(self):
        text = self.obj.Status or ""
        ok = text in ("", "OK")
        self.form.status.setText("" if ok else text)
        self.form.status.setStyleSheet("" if ok else "color: #b00020")

    def getStandardButtons(self):
        from PySide import QtGui

        return int(QtGui.QDialogButtonBox.Ok | QtGui.QDialogButtonBox.Cancel)

    def accept(self):
        doc = self.obj.Document
        doc.recompute()
        doc.commitTransaction()
        FreeCADGui.ActiveDocument.resetEdit()
        return True

    def reject(self):
        doc = self.obj.Document
        doc.abortTransaction()
        doc.recompute()
        FreeCADGui.ActiveDocument.resetEdit()
        return True
