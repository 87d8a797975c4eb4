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


def report_failure(obj, err):
    """A recompute failed: the error GenCone raises (a :class:`GenConeError`; anything else is
    wrapped as a GenCone defect), written to ``obj.Status`` and the report view. The shape is
    left alone, so the object keeps its last good one."""
    import FreeCAD

    from ..core.errors import GenConeError

    if not isinstance(err, GenConeError):
        err = GenConeError("GenCone defect: unexpected %s (%s); the last good shape is kept, "
                           "please report it with this file" % (type(err).__name__, err))
    obj.Status = str(err)
    FreeCAD.Console.PrintError("%s: %s\n" % (obj.Label, err))
    return err
