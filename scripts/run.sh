#!/usr/bin/env bash
# The main job: install what is missing, build, then fit the embedded demo
# session (a synthetic prostate, 15 partial contours) and check the result.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
BUILD_DIR=${BUILD_DIR:-build}
OUT=${OUT:-$BUILD_DIR/demo}
mkdir -p "$OUT"
"$BUILD_DIR/app/trusmesh" fit data/synthetic/demo-session.json -o "$OUT/demo-surface.stl" --report "$OUT/demo-report.json"
"$BUILD_DIR/app/trusmesh" check "$OUT/demo-surface.stl"
echo "surface: $OUT/demo-surface.stl   report: $OUT/demo-report.json"
