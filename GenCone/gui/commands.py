"""The GenCone commands. Each one runs inside a transaction (undo works) and goes through
``Gui.doCommand`` so macro recording writes the same ``GenCone.make_cone`` call a user would."""

import FreeCAD
import Part
import FreeCADGui

from .. import resources

#: the objects the exact view ray-traces (GenCone.make.RAY_TYPES)
RAY_TYPES = ("GeneralizedCone", "BranchedCone")


def _ref(obj):
    return "App.getDocument(%r).getObject(%r)" % (obj.Document.Name, obj.Name)


def _link_ref(link):
    if isinstance(link, tuple):
        base, subs = link
        subs = [s for s in subs if s]
        return "(%s, %r)" % (_ref(base), subs) if subs else _ref(base)
    return _ref(link)


def run_make_cone(doc, trajectory, section, profile=None, morph=()):
    """Make a cone through ``Gui.doCommand`` (macro recording writes the very call) with the
    preferences' defaults; returns the new object's name. Raises what make_cone raises."""
    from . import preferences

    args = [_link_ref(trajectory), _ref(section)]
    if profile is not None:
        args.append("profile=%s" % _ref(profile))
    if morph:
        n = len(morph)
        args.append("sections=[%s]" % ", ".join("(%r, %s)" % ((i + 1.0) / n, _ref(m)) for i, m in enumerate(morph)))
    args += ["tolerance=%r" % preferences.tolerance(), "angular_tolerance=%r" % preferences.angular_tolerance()]
    if preferences.frame_mode() != "Frenet":
        args.append("frame=%r" % preferences.frame_mode())
    before = {o.Name for o in doc.Objects}
    FreeCADGui.addModule("GenCone")
    FreeCADGui.doCommand("cone = GenCone.make_cone(%s)" % ", ".join(args))
    made = [o for o in doc.Objects
            if o.Name not in before and getattr(getattr(o, "Proxy", None), "Type", "") == "GeneralizedCone"]
    if not made:
        raise RuntimeError("the cone was not made (see the report view)")
    return made[0].Name


class CommandGeneralizedCone:
    def GetResources(self):
        return {
            "Pixmap": resources.icon("GenCone_Cone"),
            "MenuText": "Generalized cone",
            "ToolTip": "Sweep a section along a trajectory, scaled by a profile and turned by a twist.\n"
                       "Select the trajectory, the section (a closed sketch) and optionally a profile sketch, in any\n"
                       "order, or nothing and pick them in the task panel.",
        }

    def IsActive(self):
        if FreeCAD.ActiveDocument is None:
            return False
        from .selection import usable

        selection = FreeCADGui.Selection.getSelectionEx()
        return not selection or usable(selection)

    def Activated(self):
        from .selection import classify
        from .task_cone import TaskPanelCone

        doc = FreeCAD.ActiveDocument
        selection = FreeCADGui.Selection.getSelectionEx()
        roles = classify(selection) if selection else None
        if roles is not None and roles["question"] is None and not roles["morph"]:
            doc.openTransaction("Generalized cone")
            try:
                run_make_cone(doc, roles["trajectory"].link(), roles["section"].obj,
                              roles["profile"].obj if roles["profile"] else None)
                doc.commitTransaction()
                return
            except Exception as err:  # noqa: BLE001 - the panel shows it, with the inputs to change
                doc.abortTransaction()
                roles["question"] = str(err)
        if FreeCADGui.Control.activeDialog():
            report("Generalized cone", "close the open task panel first")
            return
        FreeCADGui.Control.showDialog(TaskPanelCone(None, roles, doc))


class CommandConeJunction:
    def GetResources(self):
        return {
            "Pixmap": resources.icon("GenCone_Junction"),
            "MenuText": "Cone junction",
            "ToolTip": "Join the end of one generalized cone to the start of another in one smooth (C2) surface.\n"
                       "Select the two cones, the first one first.",
        }

    def IsActive(self):
        return FreeCAD.ActiveDocument is not None

    def Activated(self):
        doc = FreeCAD.ActiveDocument
        selection = FreeCADGui.Selection.getSelection()
        cones = [o for o in selection if getattr(getattr(o, "Proxy", None), "Type", None) == "GeneralizedCone"]
        if len(selection) != 2 or len(cones) != 2:
            report("Cone junction", "select two generalized cones, the one to continue first (%d object(s) selected)"
                   % len(selection))
            return
        ref = "App.getDocument(%r).getObject(%%r)" % doc.Name
        doc.openTransaction("Cone junction")
        try:
            FreeCADGui.addModule("GenCone")
            FreeCADGui.doCommand("junction = GenCone.make_junction(%s, %s)" % (ref % cones[0].Name, ref % cones[1].Name))
            doc.commitTransaction()
        except Exception as err:
            doc.abortTransaction()
            report("Cone junction", str(err))


def _closed_section(sel):
    """True when a selected object (no edges picked in it) is one closed wire: a section."""
    if any(n.startswith("Edge") for n in sel.SubElementNames):
        return False
    shape = getattr(sel.Object, "Shape", None)
    if shape is None or shape.isNull() or not shape.Edges:
        return False
    try:
        wire = Part.Wire(Part.__sortEdges__(shape.Edges))  # (a circle's shape is one edge, no wire)
    except Exception:  # noqa: BLE001 - edges that make no single wire: not a section
        return False
    return wire.isClosed() and len(wire.Edges) == len(shape.Edges)


def branched_inputs(selection):
    """(branches, sections) Python expressions from a Gui.Selection.getSelectionEx() list: the
    sections are the closed wires selected after the branches (one for all, or one per branch in
    the branches' order), the branches every object before them (with their selected edges, if
    any)."""
    if len(selection) < 2:
        raise ValueError("select the branches (edges, wires or a sketch of the tree), then the section last "
                         "(%d object(s) selected)" % len(selection))
    doc = "App.getDocument(%r)" % selection[0].Object.Document.Name

    def ref(sel):
        return "%s.getObject(%r)" % (doc, sel.Object.Name)

    count = 1
    while count < len(selection) - 1 and _closed_section(selection[-count - 1]):
        count += 1
    branches = selection[:-count]
    sections = selection[-count:]
    if count > 1 and count != len(branches):
        raise ValueError("select one section for all branches or one per branch, after the branches: %d branches, "
                         "%d sections" % (len(branches), count))
    items = []
    for sel in branches:
        edges = [s for s in sel.SubElementNames if s.startswith("Edge")]
        items.append("(%s, %r)" % (ref(sel), edges) if edges else ref(sel))
    section = ref(sections[0]) if count == 1 else "[%s]" % ", ".join(ref(s) for s in sections)
    return "[%s]" % ", ".join(items), section


class CommandBranchedCone:
    def GetResources(self):
        return {
            "Pixmap": resources.icon("GenCone_Branched"),
            "MenuText": "Branched cone",
            "ToolTip": "Sweep a section along every branch of a tree of trajectories, the Y junctions closed by\n"
                       "patches joined G1 to the branches. Select the branches (edges, wires or one sketch of the\n"
                       "tree), then the section (a closed sketch or circle) last, or one section per branch in\n"
                       "the branches' order.",
        }

    def IsActive(self):
        return FreeCAD.ActiveDocument is not None

    def Activated(self):
        doc = FreeCAD.ActiveDocument
        try:
            branches, section = branched_inputs(FreeCADGui.Selection.getSelectionEx())
        except ValueError as err:
            report("Branched cone", str(err))
            return
        doc.openTransaction("Branched cone")
        try:
            FreeCADGui.addModule("GenCone")
            FreeCADGui.doCommand("tree = GenCone.make_branched_cone(%s, %s)" % (branches, section))
            doc.commitTransaction()
        except Exception as err:
            doc.abortTransaction()
            report("Branched cone", str(err))


class CommandImportSkeleton:
    """A skeleton graph file (nodes, edges, radii) as a BranchedCone, from a file dialog."""

    def GetResources(self):
        return {
            "Pixmap": resources.icon("GenCone_Branched"),
            "MenuText": "Import skeleton…",
            "ToolTip": "Read a skeleton graph file (a 'nodes' block of x y z lines, an 'edges' block of i j node\n"
                       "indices from 0, a 'radii' block of one radius per node) as a branched cone: each chain of\n"
                       "nodes a branch, the radii its profile, the nodes where three branches meet junctions.",
        }

    def IsActive(self):
        return True

    def Activated(self):
        from PySide import QtGui

        from ..importer import FILTER

        path, _ = QtGui.QFileDialog.getOpenFileName(FreeCADGui.getMainWindow(), "Import skeleton", "",
                                                    FILTER + ";;All files (*)")
        if not path:
            return
        doc = FreeCAD.ActiveDocument or FreeCAD.newDocument()
        doc.openTransaction("Import skeleton")
        try:
            FreeCADGui.addModule("GenCone")
            FreeCADGui.doCommand("tree = GenCone.import_skeleton(%r, doc=App.getDocument(%r))" % (str(path), doc.Name))
            doc.commitTransaction()
        except Exception as err:
            doc.abortTransaction()
            report("Import skeleton", str(err))


def gencone_objects(selection):
    """The GeneralizedCone, ConeJunction and BranchedCone objects among selected objects."""
    return [o for o in selection if getattr(getattr(o, "Proxy", None), "Type", None)
            in ("GeneralizedCone", "ConeJunction", "BranchedCone")]


class CommandCheckWithOCC:
    """OCC's full check of the selected cones, on demand: a recompute trusts GenCone's validity
    check and construction and runs only BRepCheck, so this is where a user (or a STEP export
    about to happen) gets OCC's boolean check, as Part's Check geometry runs it."""

    def GetResources(self):
        return {
            "Pixmap": resources.icon("GenCone_CheckOCC"),
            "MenuText": "Check with OCC",
            "ToolTip": "Run OCC's own checks (BRepCheck and the boolean operations' check) on the selected\n"
                       "generalized cones and junctions, with GenCone's validity check; a recompute does not\n"
                       "run OCC's boolean check (it takes 0.2-3 s). Select one or more cones.",
        }

    def IsActive(self):
        return bool(gencone_objects(FreeCADGui.Selection.getSelection()))

    def Activated(self):
        from PySide import QtGui

        import GenCone

        lines = []
        for obj in gencone_objects(FreeCADGui.Selection.getSelection()):
            findings = GenCone.check(obj, occ=True)
            for f in findings:
                FreeCAD.Console.PrintWarning("%s: %s\n" % (obj.Label, f))
            if findings:
                lines.append("%s: %d problem(s)\n%s" % (obj.Label, len(findings), "\n".join("  " + str(f) for f in findings)))
            else:
                FreeCAD.Console.PrintMessage("%s: OCC's checks and GenCone's validity check pass\n" % obj.Label)
                lines.append("%s: OCC's checks and GenCone's validity check pass" % obj.Label)
        QtGui.QMessageBox.information(FreeCADGui.getMainWindow(), "Check with OCC", "\n\n".join(lines))


class CommandRenderExactView:
    """Ray-trace the selected generalized and branched cones (all of the document's when none is
    selected) from the 3D view's camera on their exact surfaces, not their tessellation (thesis V), and
    show the image; the PNG is kept beside the document (or in the temporary folder)."""

    def GetResources(self):
        return {
            "Pixmap": resources.icon("GenCone_RenderExact"),
            "MenuText": "Render exact view",
            "ToolTip": "Ray-trace the selected generalized or branched cones (or all of the document's) from the current\n"
                       "camera on their exact surfaces, with Lambert and specular shading and optional\n"
                       "shadows: the cone itself rather than its tessellation. Saved as a PNG and shown.",
        }

    def IsActive(self):
        doc = FreeCAD.ActiveDocument
        gui_doc = FreeCADGui.ActiveDocument
        if doc is None or gui_doc is None or not hasattr(gui_doc.ActiveView, "getCameraNode"):
            return False
        return any(getattr(getattr(o, "Proxy", None), "Type", None) in RAY_TYPES for o in doc.Objects)

    def Activated(self):
        import os
        import tempfile

        doc = FreeCAD.ActiveDocument
        folder = os.path.dirname(doc.FileName) if doc.FileName else tempfile.gettempdir()
        path = os.path.join(folder, "%s_exact_view.png" % doc.Name)
        names = [o.Name for o in FreeCADGui.Selection.getSelection()
                 if getattr(getattr(o, "Proxy", None), "Type", None) in RAY_TYPES]
        if render_view(doc, names, path, shadows=False):
            show_image(doc, names, path)


def render_view(doc, names, path, shadows):
    """Render through ``Gui.doCommand`` (a macro records the call); False, the user told why,
    when it fails. ``names``: the cones (none: the document's), kept so that a second render
    (with shadows) draws the same ones even when the selection has changed."""
    objects = "[%s]" % ", ".join("App.getDocument(%r).getObject(%r)" % (doc.Name, n) for n in names) if names else "None"
    size = ""
    gui_doc = FreeCADGui.getDocument(doc.Name)
    view = gui_doc.ActiveView if gui_doc is not None else None
    if view is not None and hasattr(view, "getSize"):
        size = ", size=%r" % (tuple(view.getSize()),)
    try:
        FreeCADGui.addModule("GenCone")
        FreeCADGui.doCommand("GenCone.render_exact_view(%s, path=%r%s%s)" % (
            objects, path, size, ", shadows=True" if shadows else ""))
    except Exception as err:  # noqa: BLE001 - every failure is the user's to read
        report("Render exact view", str(err))
        return False
    return True


#: the open image windows (kept so that they stay open)
VIEWS = []


def show_image(doc, names, path):
    """A window with the rendered PNG, its path and a Shadows box that renders it again with
    (or without) shadows from the same camera; not modal."""
    from PySide import QtCore, QtGui

    dialog = QtGui.QDialog(FreeCADGui.getMainWindow())
    dialog.setObjectName("GenConeExactView")
    dialog.setWindowTitle("GenCone: exact view")
    layout = QtGui.QVBoxLayout(dialog)
    picture = QtGui.QLabel()
    picture.setObjectName("exactViewImage")
    picture.setPixmap(QtGui.QPixmap(path))
    layout.addWidget(picture)
    caption = QtGui.QLabel("Ray-traced on the exact surfaces, saved as %s" % path)
    caption.setTextInteractionFlags(QtCore.Qt.TextSelectableByMouse)
    layout.addWidget(caption)
    shadows = QtGui.QCheckBox("Shadows (a ray from each point toward the light; slower)")
    shadows.setObjectName("exactViewShadows")
    layout.addWidget(shadows)

    def again(state):
        QtGui.QApplication.setOverrideCursor(QtCore.Qt.WaitCursor)
        try:
            if render_view(doc, names, path, shadows.isChecked()):
                picture.setPixmap(QtGui.QPixmap(path))
        finally:
            QtGui.QApplication.restoreOverrideCursor()

    shadows.stateChanged.connect(again)
    buttons = QtGui.QDialogButtonBox(QtGui.QDialogButtonBox.Close)
    buttons.rejected.connect(dialog.close)
    layout.addWidget(buttons)
    dialog.setAttribute(QtCore.Qt.WA_DeleteOnClose)
    dialog.destroyed.connect(lambda *_: VIEWS.remove(dialog) if dialog in VIEWS else None)
    VIEWS.append(dialog)
    dialog.show()
    return dialog


def report(title, message):
    """Tell the user in the report view and in a message box."""
    FreeCAD.Console.PrintError("%s: %s\n" % (title, message))
    from PySide import QtGui

    QtGui.QMessageBox.warning(FreeCADGui.getMainWindow(), title, message)


FreeCADGui.addCommand("GenCone_GeneralizedCone", CommandGeneralizedCone())
FreeCADGui.addCommand("GenCone_ConeJunction", CommandConeJunction())
FreeCADGui.addCommand("GenCone_BranchedCone", CommandBranchedCone())
FreeCADGui.addCommand("GenCone_CheckWithOCC", CommandCheckWithOCC())
FreeCADGui.addCommand("GenCone_ImportSkeleton", CommandImportSkeleton())
FreeCADGui.addCommand("GenCone_RenderExactView", CommandRenderExactView())

COMMANDS = ["GenCone_GeneralizedCone", "GenCone_ConeJunction", "GenCone_BranchedCone", "GenCone_ImportSkeleton",
            "GenCone_CheckWithOCC", "GenCone_RenderExactView"]
