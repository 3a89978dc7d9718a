#!/usr/bin/env bash
# Installs what is missing, configures (Release) and builds into build/.
#   BUILD_DIR=...  another build folder      JOBS=N  parallel jobs (default: cores)
#   BUILD_TARGETS="a b"  build only these targets (those this configuration has)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
source scripts/cmake_lib.sh
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
cmake -S . -B "$BUILD_DIR" $(generator_args "$BUILD_DIR") -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-} > "$BUILD_DIR.configure.log" 2>&1 \
  || { cat "$BUILD_DIR.configure.log"; echo "error: cmake configure failed (log above)" >&2; exit 1; }
if [ -n "${BUILD_TARGETS:-}" ]; then
  have=$(build_targets "$BUILD_DIR")
  targets=()
  for t in $BUILD_TARGETS; do
    if grep -qx "$t" <<<"$have"; then targets+=(--target "$t"); fi
  done
  cmake --build "$BUILD_DIR" -j "$JOBS" "${targets[@]}"
else
  cmake --build "$BUILD_DIR" -j "$JOBS"
fi
