#!/usr/bin/env bash
# GenCone demo: install what is missing, make the workbench visible to FreeCAD, build every
# example in examples/ headless and write out/<name>.FCStd, .step and a .png render of each.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/install_addon.sh
out="$(pwd)/out"
mkdir -p "$out"
/usr/bin/python3 scripts/build_examples.py "$out"
GENCONE_OUT="$out" QTWEBENGINE_DISABLE_SANDBOX=1 xvfb-run -a -s "-screen 0 1280x900x24" \
  freecad scripts/render_examples.py 2>/dev/null | grep -a "^rendered" || true
missing=0
for f in "$out"/*.FCStd; do
  png="${f%.FCStd}.png"
  [ -s "$png" ] || { echo "GenCone demo: no render for $(basename "$f")" >&2; missing=1; }
done
[ "$missing" = 0 ] || exit 1
echo "GenCone demo: $(ls "$out"/*.FCStd | wc -l) examples in $out (FCStd, STEP, PNG)"
