#!/usr/bin/env bash
# Builds the Windows test host and the test-only bcryptprimitives.dll stub
# with mingw-w64 into DIR (default: <target>/win64): DIR/fmuhost.exe and
# DIR/bcryptprimitives.dll, side by side (Windows looks for a DLL's imports in
# the directory of the .exe first). Prints DIR.
set -euo pipefail
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
OUT=${1:-${CARGO_TARGET_DIR:-$ROOT/target}/win64}
CC=${MINGW_CC:-x86_64-w64-mingw32-gcc}
mkdir -p "$OUT"
FLAGS=(-O2 -Wall -Wextra -Werror -std=c11)
"$CC" "${FLAGS[@]}" -o "$OUT/fmuhost.exe" "$HERE/fmuhost.c"
"$CC" "${FLAGS[@]}" -shared -o "$OUT/bcryptprimitives.dll" "$HERE/bcryptprimitives.c" -ladvapi32
echo "$OUT"
