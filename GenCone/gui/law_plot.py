"""The law editor's plot: a law's points (x, y) and the curve through them, drawn with Qt's
painter (FreeCAD's PySide shim, no other dependency). Points are dragged with the mouse, added
by a double click (between the two points nearest the click) and removed with the Delete key
or the context menu; the owner hears of every change through ``changed`` (while dragging too)
and ``finished`` (mouse released, point added or removed).

The curve of a profile is the path of (x(p), y(p)): a profile that goes back and forth in x is
drawn going back and forth. It is sampled from the same interpolation the cone uses
(:mod:`GenCone.core.bspline`, :mod:`GenCone.core.laws`), so the plot shows the law the cone gets.
"""

import numpy as np
from PySide import QtCore, QtGui

from ..core.bspline import interpolate_uniform

#: how near (pixels) the mouse must be to a point to pick it
PICK_PIXELS = 8
MARGIN = 46


def curve_through(kind, points, samples=200):
    """(x, y) arrays of the law through ``points`` as the cone reads it: a profile's cubic
    B-spline through its points in order (natural ends), a twist's spline in x (degrees), the
    straight lines between orientation keys; None where the points make no such law (the plot
    then joins them by straight lines)."""
    pts = np.asarray(points, dtype=float)
    if len(pts) < 2:
        return None
    try:
        if kind == "profile":
            if len(pts) == 2 or np.any(np.all(np.abs(np.diff(pts, axis=0)) <= 1e-12, axis=1)):
                return pts[:, 0], pts[:, 1]
            curve = interpolate_uniform(pts)
            xy = curve(np.linspace(curve.domain[0], curve.domain[1], samples))
            return xy[:, 0], xy[:, 1]
        if kind == "twist":
            from ..core.laws import PointsTwist

            x = np.linspace(pts[0, 0], pts[-1, 0], samples)
            return x, np.degrees(PointsTwist(pts).evaluate(x))
    except Exception:  # noqa: BLE001 - points the law refuses: the recompute names the problem
        return None
    return pts[:, 0], pts[:, 1]


class LawPlot(QtGui.QWidget):
    """A plot of one law's points; editable unless ``set_law(..., editable=False)``."""

    changed = QtCore.Signal()
    finished = QtCore.Signal()

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setObjectName("lawPlot")
        self.setMinimumSize(260, 220)
        self.setFocusPolicy(QtCore.Qt.StrongFocus)
        self.setMouseTracking(True)  # the cursor shows when it is over a point
        self.setContextMenuPolicy(QtCore.Qt.DefaultContextMenu)
        self.setWhatsThis("The law as a plot: drag a point to move it, double-click to add one between its "
                          "neighbours, select one and press Delete (or right-click) to remove it.")
        self.kind = "profile"
        self.points = []
        self.editable = True
        self.selected = None
        self.dragging = False
        self.x_label, self.y_label = "x", "y"
        self.extra = None  # a read-only curve (x, y) drawn instead of the points' curve
        self.x_range = None  # (lo, hi) the points' x stay in, or None
        self._bounds = (0.0, 1.0, 0.0, 1.0)

    # -- data -------------------------------------------------------------------------------
    def set_law(self, kind, points, editable=True, x_label="x", y_label="y", curve=None, x_range=None):
        self.kind = kind
        self.x_range = x_range
        self.points = [tuple(map(float, p)) for p in points]
        self.editable = editable
        self.x_label, self.y_label = x_label, y_label
        self.extra = curve
        if self.selected is not None and self.selected >= len(self.points):
            self.selected = None
        self.fit()
        self.update()

    def fit(self):
        """Bounds that hold the points and the curve, with a margin (kept while dragging, so the
        plot does not move under the mouse)."""
        xs, ys = [p[0] for p in self.points], [p[1] for p in self.points]
        curve = self.extra if self.extra is not None else curve_through(self.kind, self.points)
        if curve is not None:
            xs += list(np.asarray(curve[0]).tolist())
            ys += list(np.asarray(curve[1]).tolist())
        if not xs:
            xs, ys = [0.0, 1.0], [0.0, 1.0]
        x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
        if self.kind == "profile":
            x0, y0 = min(x0, 0.0), min(y0, 0.0)
        if x1 - x0 < 1e-9:
            x0, x1 = x0 - 0.5, x1 + 0.5
        if y1 - y0 < 1e-9:
            y0, y1 = y0 - 0.5, y1 + 0.5
        dx, dy = 0.06 * (x1 - x0), 0.08 * (y1 - y0)
        self._bounds = (x0 - dx, x1 + dx, y0 - dy, y1 + dy)

    # -- mapping ----------------------------------------------------------------------------
    def to_screen(self, x, y):
        x0, x1, y0, y1 = self._bounds
        w, h = self.width() - MARGIN - 10, self.height() - MARGIN - 10
        return QtCore.QPointF(MARGIN + (x - x0) / (x1 - x0) * w, 10 + (y1 - y) / (y1 - y0) * h)

    def to_data(self, pos):
        x0, x1, y0, y1 = self._bounds
        w, h = self.width() - MARGIN - 10, self.height() - MARGIN - 10
        return (x0 + (pos.x() - MARGIN) / w * (x1 - x0), y1 - (pos.y() - 10) / h * (y1 - y0))

    def snapped(self, x, y):
        """A point under the mouse on the plot's grid (a hundredth of the plot or so: 1, 0.5 and
        0.01 are reached exactly), x kept in ``x_range``, a profile's y >= 0."""
        x0, x1, y0, y1 = self._bounds

        def grid(v, span):
            step = 10.0 ** np.floor(np.log10(span / 50.0))
            return float(np.round(v / step) * step)

        x, y = grid(x, x1 - x0), grid(y, y1 - y0)
        if self.x_range is not None:
            x = min(max(x, self.x_range[0]), self.x_range[1])
        if self.kind == "profile":
            y = max(y, 0.0)
        return x, y

    def point_at(self, pos):
        best, index = PICK_PIXELS, None
        for i, (x, y) in enumerate(self.points):
            q = self.to_screen(x, y)
            d = ((q.x() - pos.x()) ** 2 + (q.y() - pos.y()) ** 2) ** 0.5
            if d <= best:
                best, index = d, i
        return index

    def screen_position(self, index):
        """Where point ``index`` is drawn (for tests that drag it)."""
        q = self.to_screen(*self.points[index])
        return QtCore.QPoint(int(round(q.x())), int(round(q.y())))

    # -- editing ----------------------------------------------------------------------------
    def insert_index(self, x, y):
        """Where a point added at (x, y) goes: between the two consecutive points whose segment
        is nearest (in screen terms), or before the first / after the last."""
        if len(self.points) < 2:
            return len(self.points)
        p = self.to_screen(x, y)
        best, where = None, len(self.points)
        for i in range(len(self.points) - 1):
            a, b = self.to_screen(*self.points[i]), self.to_screen(*self.points[i + 1])
            ab = np.array([b.x() - a.x(), b.y() - a.y()])
            ap = np.array([p.x() - a.x(), p.y() - a.y()])
            t = float(np.clip(ap @ ab / max(ab @ ab, 1e-12), 0.0, 1.0))
            d = float(np.linalg.norm(ap - t * ab))
            if t == 0.0 and i == 0:
                candidate = 0
            elif t == 1.0 and i == len(self.points) - 2:
                candidate = len(self.points)
            else:
                candidate = i + 1
            if best is None or d < best - 1e-9:
                best, where = d, candidate
        return where

    def add_point(self, x, y):
        i = self.insert_index(x, y)
        self.points.insert(i, (float(x), float(y)))
        self.selected = i
        self.fit()
        self.update()
        self.changed.emit()
        self.finished.emit()
        return i

    def remove_point(self, index=None):
        index = self.selected if index is None else index
        if index is None or len(self.points) <= 2:
            return False
        del self.points[index]
        self.selected = None
        self.fit()
        self.update()
        self.changed.emit()
        self.finished.emit()
        return True

    def mousePressEvent(self, event):
        self.setFocus()
        index = self.point_at(event.pos())
        self.selected = index
        self.dragging = self.editable and index is not None and event.button() == QtCore.Qt.LeftButton
        self.pinned_x = self.pinned(index) if self.dragging else None
        self.update()

    def pinned(self, index):
        """The x an end point keeps while dragged: the first and last points sitting at an end
        of ``x_range`` (a profile reaching the trajectory's ends, a twist given over all of it)
        move up and down only, so a drag cannot shorten the cone; the table still moves them."""
        if self.x_range is None or index not in (0, len(self.points) - 1):
            return None
        x = self.points[index][0]
        lo, hi = self.x_range
        tol = 1e-9 * max(1.0, abs(hi - lo))
        return x if abs(x - lo) <= tol or abs(x - hi) <= tol else None

    def mouseMoveEvent(self, event):
        if not self.dragging or self.selected is None:
            over = self.editable and self.point_at(event.pos()) is not None
            self.setCursor(QtCore.Qt.SizeAllCursor if over else QtCore.Qt.ArrowCursor)
            return
        x, y = self.snapped(*self.to_data(event.pos()))
        if getattr(self, "pinned_x", None) is not None:
            x = self.pinned_x
        self.points[self.selected] = (x, y)
        self.update()
        self.changed.emit()

    def mouseReleaseEvent(self, event):
        if self.dragging:
            self.dragging = False
            self.fit()
            self.update()
            self.finished.emit()

    def mouseDoubleClickEvent(self, event):
        if self.editable and self.point_at(event.pos()) is None:
            self.add_point(*self.snapped(*self.to_data(event.pos())))

    def event(self, event):
        # Delete is FreeCAD's shortcut for deleting the selected objects: over the plot it removes
        # the selected point instead (the shortcut is overridden while the plot has the focus)
        if (event.type() == QtCore.QEvent.ShortcutOverride and self.editable
                and event.key() in (QtCore.Qt.Key_Delete, QtCore.Qt.Key_Backspace)):
            event.accept()
            return True
        return super().event(event)

    def keyPressEvent(self, event):
        if self.editable and event.key() in (QtCore.Qt.Key_Delete, QtCore.Qt.Key_Backspace):
            self.remove_point()
        else:
            super().keyPressEvent(event)

    def contextMenuEvent(self, event):
        index = self.point_at(event.pos())
        if not self.editable or index is None:
            return
        menu = QtGui.QMenu(self)
        action = menu.addAction("Remove point %d" % (index + 1))
        action.setEnabled(len(self.points) > 2)
        run = getattr(menu, "exec", None) or menu.exec_  # PySide6 (FreeCAD 1.x) and PySide2
        if run(event.globalPos()) is action:
            self.remove_point(index)

    # -- drawing ----------------------------------------------------------------------------
    def paintEvent(self, event):
        painter = QtGui.QPainter(self)
        painter.setRenderHint(QtGui.QPainter.Antialiasing)
        painter.fillRect(self.rect(), QtGui.QColor("white"))
        x0, x1, y0, y1 = self._bounds
        frame = QtCore.QRectF(self.to_screen(x0, y1), self.to_screen(x1, y0))
        painter.setPen(QtGui.QPen(QtGui.QColor("#c8c8c8"), 1))
        font = painter.font()
        font.setPointSizeF(max(6.0, font.pointSizeF() * 0.8))
        painter.setFont(font)
        for t in np.linspace(0.0, 1.0, 5):
            gx = x0 + t * (x1 - x0)
            gy = y0 + t * (y1 - y0)
            a, b = self.to_screen(gx, y0), self.to_screen(gx, y1)
            painter.setPen(QtGui.QPen(QtGui.QColor("#e4e4e4"), 1))
            painter.drawLine(a, b)
            c, d = self.to_screen(x0, gy), self.to_screen(x1, gy)
            painter.drawLine(c, d)
            painter.setPen(QtGui.QColor("#606060"))
            painter.drawText(QtCore.QPointF(a.x() - 12, a.y() + 13), "%.3g" % gx)
            painter.drawText(QtCore.QRectF(0, c.y() - 8, MARGIN - 4, 16), int(QtCore.Qt.AlignRight | QtCore.Qt.AlignVCenter),
                             "%.3g" % gy)
        painter.setPen(QtGui.QPen(QtGui.QColor("#909090"), 1))
        painter.drawRect(frame)
        painter.setPen(QtGui.QColor("#404040"))
        metrics = painter.fontMetrics()
        painter.drawText(QtCore.QPointF(frame.right() - metrics.horizontalAdvance(self.x_label)
                                        if hasattr(metrics, "horizontalAdvance") else frame.right() - metrics.width(self.x_label),
                                        frame.bottom() + 26), self.x_label)
        painter.drawText(QtCore.QPointF(MARGIN + 4, 22), self.y_label)
        curve = self.extra if self.extra is not None else curve_through(self.kind, self.points)
        if curve is not None and len(curve[0]) > 1:
            path = QtGui.QPainterPath(self.to_screen(curve[0][0], curve[1][0]))
            for x, y in zip(curve[0][1:], curve[1][1:]):
                path.lineTo(self.to_screen(x, y))
            painter.setPen(QtGui.QPen(QtGui.QColor("#1f6fd1" if self.editable else "#808080"), 2))
            painter.drawPath(path)
        if self.extra is None:
            for i, (x, y) in enumerate(self.points):
                q = self.to_screen(x, y)
                chosen = i == self.selected
                painter.setPen(QtGui.QPen(QtGui.QColor("#b00020" if chosen else "#1f3f7f"), 1.5))
                painter.setBrush(QtGui.QColor("#ff6060" if chosen else "white"))
                painter.drawEllipse(q, 5.0, 5.0)
        painter.end()
