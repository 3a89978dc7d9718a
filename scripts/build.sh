#!/usr/bin/env bash
# Installs what is missing, configures (Release) and builds into build/.
#   BUILD_DIR=...  another build folder      JOBS=N  parallel jobs (default: cores)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-} > "$BUILD_DIR.configure.log" 2>&1 \
  || { cat "$BUILD_DIR.configure.log"; echo "error: cmake configure failed (log above)" >&2; exit 1; }
cmake --build "$BUILD_DIR" -j "$JOBS"
