#!/usr/bin/env bash
# Run every GenCone test: core (numpy only), headless FreeCAD, and the real GUI under Xvfb.
# Installs what is missing first. Extra arguments go to pytest (e.g. -k frustum).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
exec /usr/bin/python3 -m pytest -q -p no:cacheprovider tests "$@"
