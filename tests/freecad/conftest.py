"""Headless FreeCAD tests: FreeCAD's modules from Debian's freecad-python3, imported in-process."""

import os
import sys

import pytest

for lib in ("/usr/lib/freecad-python3/lib", "/usr/lib/freecad/lib"):
    if os.path.isdir(lib) and lib not in sys.path:
        sys.path.append(lib)

import FreeCAD  # noqa: E402,F401  (must come before Part)
import Part  # noqa: E402,F401

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
if ROOT not in sys.path:  # FreeCAD's start-up rewrites sys.path
    sys.path.insert(0, ROOT)

EXAMPLES = os.path.join(ROOT, "examples")
if EXAMPLES not in sys.path:
    sys.path.insert(0, EXAMPLES)


@pytest.fixture
def doc():
    d = FreeCAD.newDocument("GenConeTest")
    yield d
    FreeCAD.closeDocument(d.Name)
