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
EXAMPLES = os.path.join(ROOT, "examples")
# FreeCAD's start-up puts the user's Mod folders first on sys.path: a GenCone installed there
# (another checkout) would shadow this one, so the checkout goes first again
for path in (EXAMPLES, ROOT):
    while path in sys.path:
        sys.path.remove(path)
    sys.path.insert(0, path)


@pytest.fixture
def doc():
    d = FreeCAD.newDocument("GenConeTest")
    yield d
    FreeCAD.closeDocument(d.Name)
