"""The law editor of the cone's task panel: a selector of the law (profile, twist, second and
third profiles, orientation keys about N, B and TG), its plot (:class:`LawPlot`) and a table of
its points, all bound to the cone's own properties (ProfilePoints, TwistPoints, Profile2Points,
Profile3Points, OrientationKeys): what the editor writes is what a user would type in the
property editor, inside the panel's transaction (Cancel restores it, OK is one undo step).

:func:`read_law` and :func:`write_law` are the binding, kept apart from the widgets.
"""

import numpy as np
from PySide import QtCore, QtGui

from .law_plot import LawPlot

LAWS = ("Profile", "Twist", "Profile 2", "Profile 3", "Orientation about N", "Orientation about B",
        "Orientation about TG")


def trajectory_length(obj):
    """The length of the cone's trajectory (its picked edges, or the whole object), 1 if none."""
    from ..occ.inputs import trajectory_length as length_of

    if obj.Trajectory is None:
        return 1.0
    base, subs = obj.Trajectory
    return length_of((base, list(subs))) or 1.0


def _xy(vectors):
    return [(float(v.x), float(v.y)) for v in vectors]


def _vectors(points):
    import FreeCAD

    return [FreeCAD.Vector(float(x), float(y), 0.0) for x, y in points]


def _curve_of(link):
    """A profile curve's (x, y) samples as drawn, or None."""
    try:
        from ..core.laws import CurveProfile
        from ..occ.convert import planar_local_curves

        x, y = CurveProfile(planar_local_curves(link, "profile")).evaluate(np.linspace(0.0, 1.0, 200))
        return x, y
    except Exception:  # noqa: BLE001 - the recompute reports a bad curve
        return None


def _keys(obj):
    from ..objects.cone import orientation_keys

    try:
        keys = [list(k) for k in orientation_keys(obj.OrientationKeys)]
    except Exception:  # noqa: BLE001 - bad lines: the recompute names them
        keys = []
    return keys if len(keys) >= 2 else [[0.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]]


def read_law(obj, law):
    """What the editor shows of ``law`` (one of :data:`LAWS`): dict(kind, points, editable,
    x_label, y_label, curve, note)."""
    length = trajectory_length(obj) if obj.ProfileUnits == "Length" else 1.0
    x_label = "x (mm along the trajectory)" if obj.ProfileUnits == "Length" else "x (fraction of the trajectory)"
    out = dict(kind="profile", editable=True, x_label=x_label, y_label="scale", curve=None, note="",
               x_range=(0.0, length))
    if law == "Profile":
        if obj.Profile is not None:
            out.update(points=[], editable=False, curve=_curve_of(obj.Profile),
                       note="The profile is the curve %s: edit it there, or clear it in Inputs to edit points here."
                       % obj.Profile.Label)
        elif len(obj.ProfilePoints):
            out.update(points=_xy(obj.ProfilePoints))
        else:
            out.update(points=[(0.0, obj.ProfileScale), (length, obj.ProfileScale)],
                       note="A constant scale: move or add a point to give the cone a profile.")
        return out
    if law == "Twist":
        points = _xy(obj.TwistPoints) if len(obj.TwistPoints) else [(0.0, 0.0), (1.0, float(obj.Twist.Value))]
        along = "p" if obj.TwistAlong == "Profile" else "x (fraction of the trajectory)"
        out.update(kind="twist", points=points, x_label=along, y_label="degrees", x_range=(0.0, 1.0))
        return out
    if law in ("Profile 2", "Profile 3"):
        n = int(law[-1])
        mode = getattr(obj, "Profile%dMode" % n)
        out["y_label"] = "scale of the section's %s" % ("y" if n == 2 else "z")
        if mode == "Points":
            out.update(points=_xy(getattr(obj, "Profile%dPoints" % n)))
        elif mode == "Curve":
            link = getattr(obj, "Profile%d" % n)
            out.update(points=[], editable=False, curve=None if link is None else _curve_of(link),
                       note="Profile %d is a curve: edit it there, or set Profile%dMode to Points." % (n, n))
        elif mode == "Scale":
            s = getattr(obj, "Profile%dScale" % n)
            out.update(points=[(0.0, s), (length, s)], note="A constant scale: move or add a point to make it a law.")
        else:
            base = read_law(obj, "Profile")
            points = base["points"] or [(0.0, 1.0), (length, 1.0)]
            out.update(points=points, note="%s: move or add a point to give profile %d its own law."
                       % ("The same as the profile" if n == 2 else "None", n))
        return out
    component = LAWS.index(law) - 3  # 1, 2, 3: about N, B, TG
    keys = _keys(obj)
    out.update(kind="orientation", points=[(k[0], k[component]) for k in keys], x_label="x (as for the twist)",
               y_label="degrees about %s" % law.split()[-1], x_range=(0.0, 1.0))
    return out


def write_law(obj, law, points, set_property):
    """Write ``points`` of ``law`` to the cone through ``set_property(name, value)``."""
    if law == "Profile":
        set_property("ProfilePoints", _vectors(points))
        return
    if law == "Twist":
        set_property("TwistPoints", _vectors(points))
        return
    if law in ("Profile 2", "Profile 3"):
        n = int(law[-1])
        set_property("Profile%dPoints" % n, _vectors(points))
        set_property("Profile%dMode" % n, "Points")
        return
    component = LAWS.index(law) - 3
    keys = _keys(obj)
    old_x = np.array([k[0] for k in keys])
    new = []
    for x, value in points:
        # the other two angles of a key at a new x: read off the old keys (straight lines between)
        key = [float(x)] + [float(np.interp(x, old_x, [k[c] for k in keys])) for c in (1, 2, 3)]
        key[component] = float(value)
        new.append(key)
    set_property("OrientationKeys", ["%.12g, %.12g, %.12g, %.12g" % tuple(v + 0.0 for v in k) for k in new])


class LawEditor(QtGui.QWidget):
    """Selector, plot and table of one law at a time, bound to ``panel.obj``."""

    def __init__(self, panel, parent=None):
        super().__init__(parent)
        self.panel = panel
        self.setObjectName("GenConeLaws")
        self.setWindowTitle("Sweep laws")
        layout = QtGui.QVBoxLayout(self)
        self.selector = QtGui.QComboBox()
        self.selector.setObjectName("lawSelector")
        self.selector.addItems(list(LAWS))
        self.selector.setToolTip("The law shown and edited below")
        layout.addWidget(self.selector)
        self.plot = LawPlot()
        layout.addWidget(self.plot)
        self.note = QtGui.QLabel()
        self.note.setWordWrap(True)
        self.note.setObjectName("lawNote")
        layout.addWidget(self.note)
        self.table = QtGui.QTableWidget(0, 2)
        self.table.setObjectName("lawTable")
        self.table.setMaximumHeight(150)
        self.table.setWhatsThis("The law's points as numbers: edit a cell to move a point.")
        layout.addWidget(self.table)
        row = QtGui.QHBoxLayout()
        self.add_button = QtGui.QPushButton("Add point")
        self.add_button.setObjectName("addPoint")
        self.add_button.setToolTip("Add a point halfway between the selected point and the next one")
        self.remove_button = QtGui.QPushButton("Remove point")
        self.remove_button.setObjectName("removePoint")
        self.remove_button.setToolTip("Remove the selected point (a law keeps at least two)")
        row.addWidget(self.add_button)
        row.addWidget(self.remove_button)
        layout.addLayout(row)
        self.law = LAWS[0]
        self._filling = False
        self.selector.currentTextChanged.connect(self.show_law)
        self.plot.changed.connect(self.fill_table)
        self.plot.finished.connect(self.store)
        self.table.cellChanged.connect(self.table_edited)
        self.table.currentCellChanged.connect(self.table_selected)
        self.add_button.clicked.connect(self.add_after_selected)
        self.remove_button.clicked.connect(lambda: self.plot.remove_point())

    def show_law(self, law=None):
        obj = self.panel.obj
        if obj is None:
            self.setEnabled(False)
            return
        self.setEnabled(True)
        self.law = str(law or self.selector.currentText())
        shown = read_law(obj, self.law)
        self.plot.set_law(shown["kind"], shown["points"], shown["editable"], shown["x_label"], shown["y_label"],
                          shown["curve"], shown["x_range"])
        self.note.setText(shown["note"])
        self.note.setVisible(bool(shown["note"]))
        for w in (self.table, self.add_button, self.remove_button):
            w.setEnabled(shown["editable"])
        self.table.setHorizontalHeaderLabels([shown["x_label"].split(" (")[0], shown["y_label"]])
        self.fill_table()

    def fill_table(self):
        self._filling = True
        try:
            self.table.setRowCount(len(self.plot.points))
            for i, (x, y) in enumerate(self.plot.points):
                for j, v in enumerate((x, y)):
                    item = QtGui.QTableWidgetItem("%.6g" % v)
                    self.table.setItem(i, j, item)
            if self.plot.selected is not None:
                self.table.selectRow(self.plot.selected)
        finally:
            self._filling = False

    def table_edited(self, row, column):
        if self._filling:
            return
        try:
            value = float(self.table.item(row, column).text().replace(",", "."))
        except (AttributeError, ValueError):
            self.fill_table()
            return
        x, y = self.plot.points[row]
        self.plot.points[row] = (value, y) if column == 0 else (x, value)
        self.plot.fit()
        self.plot.update()
        self.store()

    def table_selected(self, row, column, *_):
        if not self._filling and 0 <= row < len(self.plot.points):
            self.plot.selected = row
            self.plot.update()

    def add_after_selected(self):
        pts = self.plot.points
        i = self.plot.selected if self.plot.selected is not None else len(pts) - 2
        i = max(0, min(i, len(pts) - 2))
        (x0, y0), (x1, y1) = pts[i], pts[i + 1]
        self.plot.points.insert(i + 1, (0.5 * (x0 + x1), 0.5 * (y0 + y1)))
        self.plot.selected = i + 1
        self.plot.fit()
        self.plot.update()
        self.fill_table()
        self.store()

    def store(self):
        """The plot's points into the cone's properties (recomputed after a pause)."""
        if self.panel.obj is None or not self.plot.editable:
            return
        self.fill_table()
        write_law(self.panel.obj, self.law, list(self.plot.points), self.panel.set_property)
