#!/usr/bin/env bash
# GenCone demo: install what is missing, make the workbench visible to FreeCAD, build every
# example in examples/ headless and write out/<name>.FCStd, .step and a .png render of each, and
# out/zebra_tube.png (scripts/render_zebra.py: a tube with zebra stripes).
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
# a tube with zebra stripes (the README's picture of its smoothness across the faces' seams)
rm -f "$out/zebra_tube.png"
GENCONE_ZEBRA="$out/zebra_tube.png" QTWEBENGINE_DISABLE_SANDBOX=1 xvfb-run -a -s "-screen 0 1280x900x24" \
  freecad scripts/render_zebra.py 2>/dev/null | grep -a "^zebra: rendered" || true
[ -s "$out/zebra_tube.png" ] || { echo "GenCone demo: no zebra render" >&2; missing=1; }
[ "$missing" = 0 ] || exit 1
echo "GenCone demo: $(ls "$out"/*.FCStd | wc -l) examples in $out (FCStd, STEP, PNG), and zebra_tube.png"
