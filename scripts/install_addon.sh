#!/usr/bin/env bash
# Make GenCone visible to FreeCAD: link this checkout into the user's Mod folder as "GenCone".
# FreeCAD 0.20 and 1.0 read ~/.local/share/FreeCAD/Mod; 1.1 and later a versioned folder
# (~/.local/share/FreeCAD/v1-1/Mod), which is linked too when FreeCAD >= 1.1 is installed.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
base="${XDG_DATA_HOME:-$HOME/.local/share}/FreeCAD"
dirs=("$base/Mod")
version=$(freecadcmd -c "import FreeCAD; print('GENCONE-VERSION', '.'.join(FreeCAD.Version()[:2]))" 2>/dev/null \
  | grep -a -o 'GENCONE-VERSION [0-9.]*' | cut -d' ' -f2 || true)
case "$version" in
  0.*|1.0|"") ;;
  *) dirs+=("$base/v${version/./-}/Mod") ;;
esac
for mod in "${dirs[@]}"; do
  mkdir -p "$mod"
  target="$mod/GenCone"
  if [ -e "$target" ] && [ ! -L "$target" ]; then
    echo "GenCone: $target exists and is not a link; leaving it alone (remove it to use this checkout)" >&2
    continue
  fi
  ln -sfn "$repo" "$target"
  echo "GenCone: linked $target -> $repo"
done
