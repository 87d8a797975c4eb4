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
