#!/usr/bin/env bash
# Install what GenCone needs to build and test, if it is missing: FreeCAD (Debian's
# freecad-python3 and freecad), pytest, hypothesis, Xvfb, PySide2's QtTest (the GUI tests drive
# the panel with it). Idempotent: does nothing when all is there.
set -euo pipefail
PY=/usr/bin/python3
missing=()
"$PY" - <<'PYEOF' 2>/dev/null || missing+=(freecad-python3)
import sys
sys.path.append("/usr/lib/freecad-python3/lib")
import FreeCAD, Part
PYEOF
"$PY" -c "import pytest" 2>/dev/null || missing+=(python3-pytest)
"$PY" -c "import hypothesis" 2>/dev/null || missing+=(python3-hypothesis)
command -v freecad >/dev/null || missing+=(freecad)
"$PY" -c "from PySide2 import QtTest" 2>/dev/null || missing+=(python3-pyside2.qttest)  # the GUI tests' QTest
command -v xvfb-run >/dev/null || missing+=(xvfb)
command -v xauth >/dev/null || missing+=(xauth)
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "GenCone: installing ${missing[*]}"
if [ "$(id -u)" != 0 ]; then
  echo "GenCone: run as root, or install these Debian packages first: ${missing[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq "${missing[@]}" >/dev/null
