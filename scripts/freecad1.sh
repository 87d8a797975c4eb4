#!/usr/bin/env bash
# (A copy of ../shared/tools/freecad1.sh kept in the repository so a fresh clone runs CI on its own.)
# Run a command under FreeCAD 1.0 (Debian 13 "trixie": FreeCAD 1.0.0, Python 3.13, numpy 2.x),
# in a chroot built once with debootstrap and cached on this machine.
#
#   bash scripts/freecad1.sh                   # build the chroot only
#   bash scripts/freecad1.sh -- CMD [ARGS...]     # run CMD inside, in this repository
#
# The current directory is bind-mounted at /src inside the chroot and CMD runs there, so
#   bash scripts/freecad1.sh -- /usr/bin/python3 -m pytest -q tests
# runs the test suite with FreeCAD 1.0's interpreter. FreeCAD's modules are under
# /usr/lib/freecad-python3/lib there too. Needs root (as every session here is).
# First build: about 2 minutes and 2.5 GB. Set GENCONE_FC1_ROOT to move the cache.
set -euo pipefail
ROOT="${GENCONE_FC1_ROOT:-/var/cache/gencone-freecad1}"
PKGS="freecad-python3 python3-pytest python3-numpy python3-hypothesis xvfb xauth"
unmount_all() {  # every mount under $ROOT, deepest first (a killed build can leave /proc mounted)
  local m
  for m in $(awk -v r="$ROOT/" 'index($2, r) == 1 {print $2}' /proc/mounts | sort -r); do umount -l "$m" 2>/dev/null || true; done
}
mkdir -p "$(dirname "$ROOT")"
exec 9>"$ROOT.lock"
flock 9  # one run at a time: a second build or run waits here, then uses the finished chroot
if [ ! -e "$ROOT/.ready" ]; then
  command -v debootstrap >/dev/null || { apt-get update -qq; DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap >/dev/null; }
  unmount_all
  rm -rf --one-file-system "$ROOT"; mkdir -p "$ROOT"
  debootstrap --variant=minbase trixie "$ROOT" http://deb.debian.org/debian >/dev/null
  cp /etc/resolv.conf "$ROOT/etc/resolv.conf" 2>/dev/null || true
  chroot "$ROOT" bash -c "apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $PKGS >/dev/null"
  unmount_all
  touch "$ROOT/.ready"
fi
# the lock is held to the end: runs share one /src mount point, so they take turns
[ "${1:-}" = "--" ] || exit 0
shift
SRC="$(pwd)"
mkdir -p "$ROOT/src" "$ROOT/shared"
cleanup() { umount "$ROOT/shared" 2>/dev/null || true; umount "$ROOT/src" 2>/dev/null || true; umount "$ROOT/proc" 2>/dev/null || true; umount "$ROOT/dev" 2>/dev/null || true; }
trap cleanup EXIT
mount --bind /proc "$ROOT/proc"
mount --bind /dev "$ROOT/dev"
mount --bind "$SRC" "$ROOT/src"
[ -d "$SRC/../shared" ] && mount --bind "$SRC/../shared" "$ROOT/shared"
chroot "$ROOT" /usr/bin/env -i HOME=/root PATH=/usr/sbin:/usr/bin:/sbin:/bin LANG=C.UTF-8 CI="${CI:-}" bash -c 'cd /src && "$@"' bash "$@"
