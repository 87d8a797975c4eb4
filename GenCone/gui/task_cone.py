"""Task panel creating or editing a GeneralizedCone (SheetMetal's pattern: a .ui form for the
parameters, expression bindings, one transaction that OK commits and Cancel aborts), with:

- **Inputs** picked like Part Sweep's: a button per input ("Pick…", then "Done" once the
  trajectory's objects or edges, the section, the profile or the morph sections are selected in
  the 3D view or the tree), the picked items listed, edges and morph sections removable;
- the **law editor** (:mod:`GenCone.gui.law_editor`): each sweep law as a plot whose points are
  dragged, added and removed, with its table;
- **Findings**: why the last recompute failed or what it warned about, each one selectable to
  mark its place on the cone in the 3D view (:meth:`ViewProviderGeneralizedCone.highlight`);
- a **live preview** that recomputes after a pause in typing (:data:`LIVE_DELAY_MS`), not per
  keystroke, with a busy indicator when a recompute has been taking over half a second.

Opened without a cone (the command on an empty or ambiguous selection), it collects the inputs
and creates the cone once it has a trajectory and a section; Cancel then removes it again.
"""

import os
import time

import FreeCAD
import FreeCADGui
from PySide import QtCore, QtGui

from .. import resources
from . import preferences
from .law_editor import LawEditor

#: pause (ms) after the last change before the live preview recomputes
LIVE_DELAY_MS = 400
#: recomputes that took longer than this (s) get a busy indicator the next time
SLOW_SECONDS = 0.5


def help_url():
    """The shipped documentation of the GUI (a local file: no network needed)."""
    return QtCore.QUrl.fromLocalFile(os.path.join(resources.ROOT, "docs", "gui.md"))


def _label(link):
    if link is None:
        return ""
    if isinstance(link, tuple):
        base, subs = link
        subs = [s for s in subs if s]
        return "%s: %s" % (base.Label, ", ".join(subs)) if subs else base.Label
    return link.Label


class TaskPanelCone:
    def __init__(self, obj=None, roles=None, doc=None):
        self.obj = obj
        self.doc = obj.Document if obj is not None else (doc or FreeCAD.ActiveDocument)
        self.pending = {"trajectory": None, "section": None, "profile": None, "morph": []}
        self.picking = None
        self.last_seconds = 0.0
        self.recomputes = 0
        self.timer = QtCore.QTimer()
        self.timer.setSingleShot(True)
        self.timer.setInterval(LIVE_DELAY_MS)
        self.timer.timeout.connect(self.recompute_now)
        # persistent: a command run while the panel is open (Fit all, a selection command)
        # must not commit the panel's changes behind its Cancel (doc.openTransaction's would be
        # closed at the end of any command)
        FreeCAD.setActiveTransaction("Edit %s" % obj.Label if obj is not None else "Generalized cone", True)

        self.inputs = self._inputs_box()
        self.params = FreeCADGui.PySideUic.loadUi(resources.ui("TaskCone"))
        self.laws = LawEditor(self)
        self.results = self._results_box()
        self.form = [self.inputs, self.params, self.laws, self.results]
        self._bind_parameters()
        if roles is not None:
            self.pending.update(trajectory=roles.get("trajectory") and roles["trajectory"].link(),
                                section=roles.get("section") and roles["section"].obj,
                                profile=roles.get("profile") and roles["profile"].obj,
                                morph=[m.obj for m in roles.get("morph", [])])
            self.note.setText(roles.get("question") or "")
        if self.obj is None:
            self.try_create()
        self.refresh()

    # -- widgets ----------------------------------------------------------------------------
    def _inputs_box(self):
        """One row per input: its name above, the picked items and the buttons beside them
        (narrow enough for FreeCAD's combo view)."""
        box = QtGui.QWidget()
        box.setObjectName("GenConeInputs")
        box.setWindowTitle("Inputs")
        layout = QtGui.QVBoxLayout(box)
        self.pick_buttons = {}

        def pick_button(role, tip):
            b = QtGui.QPushButton("Pick…")
            b.setObjectName("pick_" + role)
            b.setCheckable(True)
            b.setToolTip(tip)
            b.setWhatsThis(tip + " Press it, select in the 3D view or the tree, then press Done.")
            b.clicked.connect(lambda *args, r=role: self.toggle_pick(r, self.pick_buttons[r].isChecked()))
            self.pick_buttons[role] = b
            return b

        def row(title, field, *buttons):
            layout.addWidget(QtGui.QLabel(title))
            line = QtGui.QHBoxLayout()
            field.setMinimumWidth(80)
            line.addWidget(field, 1)
            column = QtGui.QVBoxLayout()
            for b in buttons:
                column.addWidget(b)
            column.addStretch(1)
            line.addLayout(column)
            layout.addLayout(line)

        self.trajectory_list = QtGui.QListWidget()
        self.trajectory_list.setObjectName("trajectoryList")
        self.trajectory_list.setMaximumHeight(64)
        self.trajectory_list.setToolTip("The path the section follows: an object, or some of its edges")
        self.remove_edge = QtGui.QPushButton("Remove")
        self.remove_edge.setObjectName("removeEdge")
        self.remove_edge.setToolTip("Remove the selected edge from the trajectory")
        self.remove_edge.clicked.connect(self.remove_trajectory_edge)
        row("Trajectory", self.trajectory_list,
            pick_button("trajectory", "Pick the trajectory: a sketch, wire or edges of one object."),
            pick_button("edges", "Add edges of the trajectory's object to it (Part Sweep's Add Edge)."),
            self.remove_edge)
        self.pick_buttons["edges"].setText("Add…")

        self.names = {}
        for role, title, tip in (
                ("section", "Section", "Pick the section: a closed planar sketch or wire (open for a shell)."),
                ("profile", "Profile", "Pick a profile curve drawn in XY (x along the trajectory, y the scale)."),
        ):
            name = QtGui.QLineEdit()
            name.setReadOnly(True)
            name.setObjectName(role + "Name")
            self.names[role] = name
            row(title, name, pick_button(role, tip))
        line = QtGui.QHBoxLayout()
        self.units = QtGui.QComboBox()
        self.units.setObjectName("profileUnits")
        self.units.addItems(["Fraction", "Length"])
        self.units.setToolTip("Profile units. Fraction: x in 0..1 of the trajectory. Length: x in mm along it, for a "
                              "profile sketched beside the part at its own size")
        self.units.currentTextChanged.connect(lambda t: self.set_property("ProfileUnits", str(t)))
        self.clear_profile = QtGui.QPushButton("Clear")
        self.clear_profile.setObjectName("clearProfile")
        self.clear_profile.setToolTip("Drop the profile curve (the law editor's points or the scale are used)")
        self.clear_profile.clicked.connect(self.drop_profile)
        line.addWidget(QtGui.QLabel("units"))
        line.addWidget(self.units, 1)
        line.addWidget(self.clear_profile)
        layout.addLayout(line)

        self.morph_table = QtGui.QTableWidget(0, 2)
        self.morph_table.setObjectName("morphTable")
        self.morph_table.setHorizontalHeaderLabels(["section", "p"])
        self.morph_table.horizontalHeader().setStretchLastSection(True)
        self.morph_table.setMaximumHeight(84)
        self.morph_table.setToolTip("The sections the section morphs into, each reached at its profile parameter p")
        self.morph_table.cellChanged.connect(self.morph_edited)
        self.remove_morph = QtGui.QPushButton("Remove")
        self.remove_morph.setObjectName("removeMorph")
        self.remove_morph.clicked.connect(self.remove_morph_section)
        row("Morph sections", self.morph_table,
            pick_button("morph", "Add morph sections: closed wires the section morphs into."), self.remove_morph)
        self.note = QtGui.QLabel()
        self.note.setObjectName("inputsNote")
        self.note.setWordWrap(True)
        self.note.setStyleSheet("color: #8a4b00")
        layout.addWidget(self.note)
        return box

    def _results_box(self):
        box = QtGui.QWidget()
        box.setObjectName("GenConeFindings")
        box.setWindowTitle("Recompute")
        layout = QtGui.QVBoxLayout(box)
        self.findings = QtGui.QListWidget()
        self.findings.setObjectName("findingsList")
        self.findings.setMaximumHeight(130)
        self.findings.setWordWrap(True)
        self.findings.setHorizontalScrollBarPolicy(QtCore.Qt.ScrollBarAlwaysOff)
        self.findings.setToolTip("What the last recompute found: select one to mark its place on the cone")
        self.findings.currentRowChanged.connect(self.finding_selected)
        layout.addWidget(self.findings)
        self.busy = QtGui.QProgressBar()
        self.busy.setObjectName("busy")
        self.busy.setRange(0, 0)
        self.busy.setFormat("Recomputing…")
        self.busy.setVisible(False)
        layout.addWidget(self.busy)
        row = QtGui.QHBoxLayout()
        self.live = QtGui.QCheckBox("Live preview")
        self.live.setObjectName("livePreview")
        self.live.setChecked(preferences.live_preview())
        self.live.setToolTip("Recompute after a short pause in editing; otherwise on Update and OK")
        self.update_button = QtGui.QPushButton("Update")
        self.update_button.setObjectName("update")
        self.update_button.clicked.connect(self.recompute_now)
        self.help_button = QtGui.QPushButton("Help")
        self.help_button.setObjectName("help")
        self.help_button.setToolTip("Open GenCone's documentation of this panel")
        self.help_button.clicked.connect(lambda: QtGui.QDesktopServices.openUrl(help_url()))
        for w in (self.live, self.update_button, self.help_button):
            row.addWidget(w)
        layout.addLayout(row)
        return box

    def _bind_parameters(self):
        f = self.params
        f.twistAlong.addItems(["Trajectory", "Profile"])
        from ..core.frames import FRAME_MODES

        f.frameMode.addItems(list(FRAME_MODES))
        f.profileScale.valueChanged.connect(lambda v: self.set_property("ProfileScale", float(v)))
        f.twist.valueChanged.connect(lambda q: self.set_property("Twist", f.twist.property("rawValue")))
        f.tolerance.valueChanged.connect(lambda q: self.set_property("Tolerance", f.tolerance.property("rawValue")))
        f.twistAlong.currentTextChanged.connect(lambda t: self.set_property("TwistAlong", str(t)))
        f.frameMode.currentTextChanged.connect(lambda t: self.set_property("FrameMode", str(t)))
        f.solid.toggled.connect(lambda b: self.set_property("Solid", bool(b)))
        self.bindings = []

    # -- state to widgets -------------------------------------------------------------------
    def refresh(self):
        """Show the cone's (or the pending) inputs, parameters, laws and findings."""
        obj = self.obj
        self._filling = True
        try:
            trajectory = obj.Trajectory if obj is not None else self.pending["trajectory"]
            self.trajectory_list.clear()
            if trajectory is not None:
                base, subs = trajectory if isinstance(trajectory, tuple) else (trajectory, [])
                subs = [s for s in subs if s]
                for item in (["%s: %s" % (base.Label, s) for s in subs] or [base.Label]):
                    self.trajectory_list.addItem(item)
            self.names["section"].setText(_label(obj.Section if obj is not None else self.pending["section"]))
            self.names["profile"].setText(_label(obj.Profile if obj is not None else self.pending["profile"]))
            morph = list(zip(obj.Sections, obj.SectionPositions)) if obj is not None else \
                [(m, (i + 1.0) / len(self.pending["morph"])) for i, m in enumerate(self.pending["morph"])]
            self.morph_table.setRowCount(len(morph))
            for i, (m, p) in enumerate(morph):
                item = QtGui.QTableWidgetItem(m.Label)
                item.setFlags(item.flags() & ~QtCore.Qt.ItemIsEditable)
                self.morph_table.setItem(i, 0, item)
                self.morph_table.setItem(i, 1, QtGui.QTableWidgetItem("%.6g" % p))
            for w in (self.params, self.units, self.morph_table, self.remove_morph, self.pick_buttons["morph"],
                      self.clear_profile, self.update_button):
                w.setEnabled(obj is not None)
            if obj is not None:
                self._fill_parameters()
                self.units.setCurrentText(obj.ProfileUnits)
        finally:
            self._filling = False
        self.laws.show_law()
        self.show_status()

    def _fill_parameters(self):
        f, obj = self.params, self.obj
        f.profileScale.setValue(obj.ProfileScale)
        f.twist.setProperty("rawValue", obj.Twist.Value)
        f.tolerance.setProperty("rawValue", obj.Tolerance.Value)
        f.twistAlong.setCurrentText(obj.TwistAlong)
        f.frameMode.setCurrentText(obj.FrameMode)
        f.solid.setChecked(obj.Solid)
        if not self.bindings:
            for widget, prop in ((f.twist, "Twist"), (f.tolerance, "Tolerance")):
                binding = FreeCADGui.ExpressionBinding(widget)
                binding.bind(obj, prop)
                self.bindings.append(binding)

    def show_status(self):
        obj = self.obj
        text = "" if obj is None else (obj.Status or "")
        ok = text in ("", "OK")
        self.params.status.setText("" if ok else text)
        self.params.status.setStyleSheet("" if ok else "color: #b00020")
        self.findings.blockSignals(True)
        self.findings.clear()
        for line in ([] if obj is None else list(obj.Findings)):
            self.findings.addItem(line)
        self.findings.blockSignals(False)

    # -- picking ----------------------------------------------------------------------------
    def toggle_pick(self, role, checked):
        if checked:
            self.picking = role
            for r, b in self.pick_buttons.items():
                b.setEnabled(r == role)
            self.pick_buttons[role].setText("Done")
            FreeCADGui.Selection.clearSelection()
            self.note.setText("Select the %s in the 3D view or the tree, then press Done" % role)
            return
        self.picking = None
        self.pick_buttons[role].setText("Add…" if role == "edges" else "Pick…")
        for b in self.pick_buttons.values():
            b.setEnabled(True)
        self.note.setText("")
        self.take(role, FreeCADGui.Selection.getSelectionEx())

    def take(self, role, selection):
        """The selected items as ``role``'s input (the cone's property, or pending)."""
        from .selection import kind_of

        items = [s for s in selection if kind_of(s.Object, s.SubElementNames) != "unusable"]
        if not items:
            self.note.setText("nothing usable was selected for the %s" % role)
            return
        if role == "edges":
            self.add_edges(items)
            return
        if role == "trajectory":
            first = items[0]
            edges = [s for s in first.SubElementNames if s.startswith("Edge")]
            value = (first.Object, edges)
        elif role == "morph":
            value = [s.Object for s in items]
        else:
            value = items[0].Object
        if self.obj is None:
            if role == "morph":
                self.pending["morph"] += value
            else:
                self.pending[role] = value if role != "trajectory" or value[1] else value[0]
            self.try_create()
            self.refresh()
            return
        if role == "trajectory":
            self.set_property("Trajectory", value)
        elif role == "section":
            self.set_property("Section", value)
        elif role == "profile":
            from ..occ.inputs import fitting_units

            self.set_property("Profile", value)
            self.set_property("ProfileUnits", fitting_units((value,), self.obj.Trajectory))
        else:
            sections = list(self.obj.Sections) + [v for v in value if v not in self.obj.Sections]
            n = len(sections)
            self.set_property("Sections", sections)
            self.set_property("SectionPositions", [(i + 1.0) / n for i in range(n)])
        self.refresh()

    def try_create(self):
        """Create the cone once the pending inputs have a trajectory and a section."""
        if self.obj is not None or self.pending["trajectory"] is None or self.pending["section"] is None:
            return
        from . import commands

        pending = self.pending
        try:
            name = commands.run_make_cone(self.doc, pending["trajectory"], pending["section"], pending["profile"],
                                          pending["morph"])
        except Exception as err:  # noqa: BLE001 - shown in the panel; the user picks again
            self.note.setText(str(err))
            return
        self.obj = self.doc.getObject(name)
        self.note.setText("")

    def add_edges(self, items):
        """The selected edges of the trajectory's object, added after its own (an object without
        picked edges means all of its edges already)."""
        current = self.obj.Trajectory if self.obj is not None else self.pending["trajectory"]
        if current is None:
            self.note.setText("pick a trajectory first, then add edges to it")
            return
        base, subs = current if isinstance(current, tuple) else (current, [])
        subs = [s for s in subs if s]
        if not subs:
            self.note.setText("the trajectory is all of %s already" % base.Label)
            return
        added = [n for sel in items if sel.Object == base for n in sel.SubElementNames
                 if n.startswith("Edge") and n not in subs]
        if not added:
            self.note.setText("select edges of %s to add them to the trajectory" % base.Label)
            return
        if self.obj is None:
            self.pending["trajectory"] = (base, subs + added)
        else:
            self.set_property("Trajectory", (base, subs + added))
        self.note.setText("added %s to the trajectory" % ", ".join(added))
        self.refresh()

    def remove_trajectory_edge(self):
        obj = self.obj
        row = self.trajectory_list.currentRow()
        if obj is None or obj.Trajectory is None or row < 0:
            return
        base, subs = obj.Trajectory
        subs = [s for s in subs if s]
        if len(subs) <= 1:
            self.note.setText("the trajectory keeps at least one edge: pick another trajectory instead")
            return
        del subs[row]
        self.set_property("Trajectory", (base, subs))
        self.refresh()

    def drop_profile(self):
        if self.obj is not None and self.obj.Profile is not None:
            self.set_property("Profile", None)
            self.refresh()

    def morph_edited(self, row, column):
        if self._filling or self.obj is None or column != 1:
            return
        positions = list(self.obj.SectionPositions)
        try:
            positions[row] = float(self.morph_table.item(row, 1).text().replace(",", "."))
        except (ValueError, AttributeError, IndexError):
            self.refresh()
            return
        self.set_property("SectionPositions", positions)

    def remove_morph_section(self):
        row = self.morph_table.currentRow()
        if self.obj is None or row < 0 or row >= len(self.obj.Sections):
            return
        sections, positions = list(self.obj.Sections), list(self.obj.SectionPositions)
        del sections[row]
        if row < len(positions):
            del positions[row]
        self.set_property("Sections", sections)
        self.set_property("SectionPositions", positions)
        self.refresh()

    # -- changes and recomputes -------------------------------------------------------------
    def set_property(self, prop, value):
        """Change a property of the cone; the live preview recomputes after a pause."""
        if self.obj is None or getattr(self, "_filling", False):
            return
        if getattr(self.obj, prop) == value:
            return
        setattr(self.obj, prop, value)
        if self.live.isChecked():
            self.timer.start()  # restarts: one recompute after the last change

    def recompute_now(self):
        self.timer.stop()
        if self.obj is None:
            return
        slow = self.last_seconds > SLOW_SECONDS
        if slow:
            self.busy.setVisible(True)
            QtGui.QApplication.setOverrideCursor(QtCore.Qt.WaitCursor)
            QtGui.QApplication.processEvents()
        start = time.perf_counter()
        try:
            self.doc.recompute()
        finally:
            self.last_seconds = time.perf_counter() - start
            self.recomputes += 1
            if slow:
                QtGui.QApplication.restoreOverrideCursor()
                self.busy.setVisible(False)
        self.show_status()
        self.laws.show_law()

    def finding_selected(self, row):
        if self.obj is None or self.obj.ViewObject is None:
            return
        proxy = getattr(self.obj.ViewObject, "Proxy", None)
        if proxy is not None and hasattr(proxy, "highlight"):
            proxy.highlight(row if row >= 0 else None)

    # -- dialog -----------------------------------------------------------------------------
    def getStandardButtons(self):
        return int(QtGui.QDialogButtonBox.Ok | QtGui.QDialogButtonBox.Cancel)

    def accept(self):
        self.timer.stop()
        if self.picking:
            self.toggle_pick(self.picking, False)
        if self.obj is None:
            self.note.setText("pick a trajectory and a section first (or Cancel)")
            return False
        self.doc.recompute()
        FreeCAD.closeActiveTransaction()
        self._close()
        return True

    def reject(self):
        self.timer.stop()
        if self.picking:
            self.toggle_pick(self.picking, False)
        FreeCAD.closeActiveTransaction(True)
        self.doc.recompute()
        self._close()
        return True

    def _close(self):
        """Leave edit mode (a panel opened by double-click); a panel the command opened is
        closed by FreeCAD itself once accept or reject returns True."""
        gui_doc = FreeCADGui.getDocument(self.doc.Name)
        if gui_doc is not None and gui_doc.getInEdit() is not None:
            gui_doc.resetEdit()
