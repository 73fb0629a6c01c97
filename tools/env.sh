#!/usr/bin/env bash
# Prepares a machine for the demo and the tests: Debian packages the masters
# need, and the Python virtualenv in .venv with the pinned packages of
# tests/requirements.txt. Safe to run again; does nothing that is done.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

# ecospy links against oneTBB (Debian: libtbb12).
missing=()
for pkg in libtbb12 python3-venv; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
# win64 binaries: mingw-w64 links the cross-compiled DLLs (.cargo/config.toml);
# wine runs the Windows test host (tests/test_win64.py); ffmpeg encodes the
# rover animations as MP4 (roverfmu.animate). No recommends: wine's pull in
# fonts and 32-bit pieces the console host does not need.
missing_win=()
for pkg in gcc-mingw-w64-x86-64 wine wine64 ffmpeg; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing_win+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ] || [ ${#missing_win[@]} -gt 0 ]; then
  echo "env: installing Debian packages: ${missing[*]} ${missing_win[*]}"
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  [ ${#missing[@]} -eq 0 ] || DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}"
  [ ${#missing_win[@]} -eq 0 ] || DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing_win[@]}"
fi
# The Rust standard library for the win64 cross build.
if ! rustup target list --installed | grep -qx x86_64-pc-windows-gnu; then
  echo "env: adding the Rust target x86_64-pc-windows-gnu"
  rustup target add x86_64-pc-windows-gnu
fi

VENV="$ROOT/.venv"
if [ ! -x "$VENV/bin/python" ]; then
  echo "env: creating $VENV"
  python3 -m venv "$VENV"
fi
stamp="$VENV/.requirements.sha"
want=$(sha256sum "$ROOT/tests/requirements.txt" | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "env: installing Python packages (tests/requirements.txt)"
  "$VENV/bin/pip" install -q --disable-pip-version-check -r "$ROOT/tests/requirements.txt"
  echo "$want" > "$stamp"
fi
# The project's own Python package (tools/python: roverfmu — typed helpers
# over fmpy, sweeps on Dask, animations and reports), installed editable so
# the tests and the demo use the working tree; again only when its
# pyproject.toml changes.
pkg_stamp="$VENV/.roverfmu.sha"
pkg_want=$(sha256sum "$ROOT/tools/python/pyproject.toml" | cut -d' ' -f1)
if [ ! -f "$pkg_stamp" ] || [ "$(cat "$pkg_stamp")" != "$pkg_want" ] \
   || ! "$VENV/bin/python" -c "import roverfmu" 2>/dev/null; then
  echo "env: installing the roverfmu package (tools/python)"
  "$VENV/bin/pip" install -q --disable-pip-version-check -e "$ROOT/tools/python[sweep,viz]"
  echo "$pkg_want" > "$pkg_stamp"
fi
