"""Idempotent property creation (SheetMetal's pattern): safe on new objects and on restore."""


def ensure_property(obj, type_name, name, group, tooltip, default=None, read_only=False, hidden=False):
    """Add property ``name`` if the object lacks it, set its default, and its editor mode.

    Running it again on an object that has the property changes nothing but the editor mode,
    so it serves both object creation and ``onDocumentRestored`` migrations.
    """
    if name not in obj.PropertiesList:
        obj.addProperty(type_name, name, group, tooltip)
        if default is not None:
            setattr(obj, name, default)
    mode = 2 if hidden else (1 if read_only else 0)
    obj.setEditorMode(name, mode)


def ensure_enumeration(obj, name, group, tooltip, values, default):
    """An enumeration property whose list of values is brought up to date on every call."""
    if name not in obj.PropertiesList:
        obj.addProperty("App::PropertyEnumeration", name, group, tooltip)
        setattr(obj, name, list(values))
        setattr(obj, name, default)
        return
    current = getattr(obj, name)
    if list(obj.getEnumerationsOfProperty(name)) != list(values):
        setattr(obj, name, list(values))
        setattr(obj, name, current if current in values else default)


_MISSING = object()
#: what quiet_traceback changed, to put back: ("limit", previous sys.tracebacklimit) on 0.20,
#: ("errors", {observer: was it showing errors}) on 1.x; None when nothing is pending
_quieted = None


class _RecomputeObserver:
    """Puts the report back as it was once FreeCAD's recompute is over."""

    def slotRecomputedDocument(self, doc):
        restore_traceback_limit()


_observer = None


def restore_traceback_limit():
    """Undo :func:`quiet_traceback`, if it is pending."""
    import sys

    import FreeCAD

    global _quieted
    if _quieted is None:
        return
    (kind, previous), _quieted = _quieted, None
    if kind == "errors":
        for name, shown in previous.items():
            FreeCAD.Console.SetStatus(name, "Err", shown)
    elif sys.__dict__.get("tracebacklimit") == 0:
        if previous is _MISSING:
            del sys.tracebacklimit
        else:
            sys.tracebacklimit = previous


def quiet_traceback():
    """FreeCAD reports an exception leaving a Python feature's ``execute`` with its traceback
    (then "<class ...>: message"), and raising is the only way to mark the feature failed
    (its error overlay, "Recompute failed"): no call marks it otherwise. A bad input or a
    refused cone is the user's to fix, not a defect, so its report must be the message alone,
    once. Until this recompute is over (a document observer's slotRecomputedDocument,
    make_cone's own recompute or the next execute put things back):

    - FreeCAD 0.20 prints the exception's line and nothing else: ``sys.tracebacklimit`` 0, so
      it has no frames (another feature failing later in the same recompute loses its frames
      too, not its message);
    - FreeCAD 1.x prints that line for developers, then its own "<label>: <message>" once the
      recompute is over: the console's observers stop showing errors until then (another
      feature failing later in the same recompute keeps its "<label>: <message>" line).

    GenCone's own defects print their traceback before they are raised (:func:`report_failure`)."""
    import sys

    import FreeCAD

    global _quieted, _observer
    if _observer is None:
        _observer = _RecomputeObserver()
        FreeCAD.addDocumentObserver(_observer)
    if _quieted is not None:
        return
    if FreeCAD.GuiUp:
        # and in any case once the GUI's event loop runs again: a recompute of one object
        # (obj.recompute()) ends without slotRecomputedDocument
        from PySide import QtCore

        QtCore.QTimer.singleShot(0, restore_traceback_limit)
    if int(FreeCAD.Version()[0]) >= 1 and hasattr(FreeCAD.Console, "GetObservers"):
        names = list(FreeCAD.Console.GetObservers())
        _quieted = ("errors", {name: bool(FreeCAD.Console.GetStatus(name, "Err")) for name in names})
        for name in names:
            FreeCAD.Console.SetStatus(name, "Err", False)
        return
    _quieted = ("limit", sys.__dict__.get("tracebacklimit", _MISSING))
    sys.tracebacklimit = 0


def report_failure(obj, err):
    """A recompute failed: the error GenCone raises (a :class:`GenConeError`; anything else is
    wrapped as a GenCone defect), written to ``obj.Status``. The shape is left alone, so the
    object keeps its last good one. Raise :func:`recompute_error` of it from ``execute``."""
    import traceback

    import FreeCAD

    from ..core.errors import GenConeError

    restore_traceback_limit()  # an earlier failure in this recompute must not hide this one's report
    if not isinstance(err, GenConeError):
        # a defect: its traceback is what a bug report needs
        FreeCAD.Console.PrintError("".join(traceback.format_exception(type(err), err, err.__traceback__)))
        err = GenConeError("GenCone defect: unexpected %s (%s); the last good shape is kept, "
                           "please report it with this file" % (type(err).__name__, err))
    obj.Status = str(err)
    return err


def recompute_error(obj, err):
    """What ``execute`` raises for ``err`` (a :class:`GenConeError` from :func:`report_failure`):
    FreeCAD marks the feature failed and the report view shows one line without a traceback,
    "GenCone error: <label>: <message>" (FreeCAD 0.20) or "<label>: <message>" (1.x). ``err``
    itself (with its findings) stays for make_cone to raise to the script."""
    from ..core.errors import FeatureError

    import FreeCAD

    quiet_traceback()
    if int(FreeCAD.Version()[0]) >= 1:
        # FreeCAD 1.x reports "<label>: <message>" itself (the developers' "<class>: message"
        # line stays out of its report view)
        return FeatureError(str(err))
    return FeatureError("%s: %s" % (obj.Label, err))
