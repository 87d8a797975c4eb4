"""FreeCAD's importer for skeleton graph files (File > Open and File > Import): registered in
Init.py with ``FreeCAD.addImportType``; each file becomes a BranchedCone
(:func:`GenCone.make.import_skeleton`)."""

import os

import FreeCAD

#: the file types FreeCAD's dialogs offer for skeleton graphs
FILTER = "GenCone skeleton graph (*.skel *.skeleton)"


def open(filename):  # noqa: A001 - the name FreeCAD's importers must have
    """A new document holding the file's BranchedCone."""
    doc = FreeCAD.newDocument(os.path.splitext(os.path.basename(filename))[0] or "Skeleton")
    _read(filename, doc)
    return doc


def insert(filename, docname):
    """The file's BranchedCone added to document ``docname`` (made when it does not exist)."""
    try:
        doc = FreeCAD.getDocument(docname)
    except NameError:
        doc = FreeCAD.newDocument(docname)
    FreeCAD.setActiveDocument(doc.Name)
    _read(filename, doc)


def _read(filename, doc):
    from .make import import_skeleton

    try:
        import_skeleton(filename, doc=doc)
    except Exception as err:  # noqa: BLE001 - one clear line in the report view, nothing added
        FreeCAD.Console.PrintError("GenCone: %s: %s\n" % (os.path.basename(filename), err))
        raise
