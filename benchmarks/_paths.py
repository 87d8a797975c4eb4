"""sys.path for the benchmarks, imported first by each: FreeCAD's Python libraries (Debian's
freecad-python3, or a FreeCAD 1.0 build's), FreeCAD itself (before Part, else Part segfaults),
then this checkout first and the tests' OCC-only judges (tests/freecad: seams, fuzz_judge).

FreeCAD's start-up puts the user's Mod folders first on sys.path, so the checkout goes first
again after it: a GenCone linked there (scripts/install_addon.sh from another clone) must not
stand in for the code measured here."""

import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TESTS = os.path.join(ROOT, "tests", "freecad")

for _lib in ("/usr/lib/freecad-python3/lib", "/usr/lib/freecad/lib"):
    if os.path.isdir(_lib) and _lib not in sys.path:
        sys.path.append(_lib)

import FreeCAD  # noqa: E402,F401

while ROOT in sys.path:
    sys.path.remove(ROOT)
sys.path.insert(0, ROOT)
if TESTS not in sys.path:
    sys.path.insert(1, TESTS)
