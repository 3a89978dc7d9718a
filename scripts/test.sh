#!/usr/bin/env bash
# Install what is missing, build, run the whole test suite: headless tests
# directly, GUI tests (label gui) in a real X server (xvfb-run, Mesa llvmpipe).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
BUILD_DIR=${BUILD_DIR:-build}
cd "$BUILD_DIR"
status=0
ctest --output-on-failure -j "${JOBS:-$(nproc)}" -LE gui || status=$?
if ctest -N -L gui | grep -q "Total Tests: [1-9]"; then
  LIBGL_ALWAYS_SOFTWARE=1 xvfb-run -a -s "-screen 0 1920x1200x24" ctest --output-on-failure -L gui || status=$?
fi
exit $status
