#!/usr/bin/env bash
# Install what is missing, build, run the whole test suite: headless tests
# directly, GUI tests (label gui) in a real X server (xvfb-run, Mesa llvmpipe);
# then the sanitizer and fuzzing runs (scripts/sanitize.sh, scripts/fuzz.sh).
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
cd "$OLDPWD"  # back to the checkout
# Then the checking builds, each in its own folder (docs/formats.md,
# "Fuzzing and sanitizers"): the non-GUI tests under ASan + UBSan
# (build-asan/), and every file reader fuzzed for FUZZ_SECONDS (default 30)
# per target (build-fuzz/). TRUSMESH_CHECKS=0 skips both (a quick local run).
if [ "${TRUSMESH_CHECKS:-1}" != 0 ]; then
  bash scripts/sanitize.sh || status=1
  bash scripts/fuzz.sh || status=1
fi
exit $status
