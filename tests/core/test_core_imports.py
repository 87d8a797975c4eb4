"""GenCone.core is the pure-numpy kernel: it must never import FreeCAD, Part or PySide.

Checked twice: dynamically (a fresh interpreter imports every module of GenCone.core and lists
what ended up in sys.modules) and statically (no import statement under GenCone/core names
those packages, even in a branch that the dynamic import would not run).
"""

import ast
import json
import os
import pkgutil
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORE = os.path.join(ROOT, "GenCone", "core")
FORBIDDEN = ("FreeCAD", "FreeCADGui", "Part", "PySide", "PySide2", "PySide6", "shiboken2", "shiboken6")


def core_modules():
    names = sorted(m.name for m in pkgutil.iter_modules([CORE]))
    assert names, "no module found under %s" % CORE
    return ["GenCone.core"] + ["GenCone.core." + n for n in names]


def is_forbidden(name):
    top = name.split(".")[0]
    return top in FORBIDDEN or top.startswith("PySide")


def test_expected_core_modules_exist():
    """The modules this suite tests are all there (a renamed module must be noticed)."""
    mods = set(core_modules())
    for name in ["bspline", "linalg", "path", "frames", "laws", "sampling", "cone", "errors"]:
        assert "GenCone.core." + name in mods


def test_importing_core_pulls_in_no_freecad_or_qt():
    """In a fresh interpreter (same executable, repo root on sys.path, FreeCAD's library
    directories NOT added), import every GenCone.core module and report sys.modules."""
    code = (
        "import importlib, json, sys\n"
        "sys.path.insert(0, %r)\n"
        "mods = json.loads(sys.argv[1])\n"
        "for m in mods:\n"
        "    importlib.import_module(m)\n"
        "print(json.dumps(sorted(sys.modules)))\n" % ROOT
    )
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    proc = subprocess.run(
        [sys.executable, "-c", code, json.dumps(core_modules())],
        capture_output=True, text=True, timeout=120, env=env, cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr
    loaded = json.loads(proc.stdout.strip().splitlines()[-1])
    for m in core_modules():
        assert m in loaded
    bad = sorted(m for m in loaded if is_forbidden(m))
    assert not bad, "GenCone.core imported %s" % bad
    assert "numpy" in loaded


def imported_names(path):
    """Top-level package names of every import statement in a file (any nesting level)."""
    with open(path, encoding="utf-8") as fh:
        tree = ast.parse(fh.read(), filename=path)
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names += [(a.name, node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.append((node.module, node.lineno))
        elif isinstance(node, ast.Call) and getattr(node.func, "attr", getattr(node.func, "id", None)) in (
            "import_module",
            "__import__",
        ):
            if node.args and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str):
                names.append((node.args[0].value, node.lineno))
    return names


def core_files():
    out = []
    for dirpath, _, files in os.walk(CORE):
        out += [os.path.join(dirpath, f) for f in files if f.endswith(".py")]
    return sorted(out)


def test_no_source_file_under_core_imports_freecad_part_or_pyside():
    """Static check over every .py file under GenCone/core (also imports inside functions)."""
    files = core_files()
    assert len(files) >= 8
    offenders = []
    for path in files:
        for name, line in imported_names(path):
            if is_forbidden(name):
                offenders.append("%s:%d imports %s" % (os.path.relpath(path, ROOT), line, name))
    assert not offenders, "\n".join(offenders)


@pytest.mark.parametrize(
    "source, caught",
    [
        ("import FreeCAD\n", True),
        ("def f():\n    import Part\n", True),
        ("from PySide2 import QtCore\n", True),
        ("from PySide6.QtWidgets import QWidget\n", True),
        ("import importlib\nimportlib.import_module('FreeCADGui')\n", True),
        ("import numpy as np\nfrom .bspline import Nurbs\n", False),
        ("# import FreeCAD in a comment\nx = 'import Part'\n", False),
    ],
)
def test_static_check_can_fail(tmp_path, source, caught):
    """The static scanner itself finds forbidden imports (and only real ones)."""
    f = tmp_path / "mod.py"
    f.write_text(source)
    found = [n for n, _ in imported_names(str(f)) if is_forbidden(n)]
    assert bool(found) == caught
