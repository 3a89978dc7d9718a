#!/usr/bin/env bash
# Install what is missing, build, run the whole test suite: headless tests
# directly, GUI tests (label gui) in a real X server (xvfb-run, Mesa llvmpipe);
# then the sanitizer and fuzzing runs (scripts/sanitize.sh, scripts/fuzz.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
# Each step's wall time is printed at the end ("time: ..."), so that a CI
# log shows where the 30-minute budget goes (docs/formats.md, "Time").
t0=$(date +%s)
bash scripts/build.sh
t_build=$(date +%s)
BUILD_DIR=${BUILD_DIR:-build}
cd "$BUILD_DIR"
status=0
ctest --output-on-failure -j "${JOBS:-$(nproc)}" -LE gui || status=$?
t_tests=$(date +%s)
# GUI tests in parallel: each studio test program starts an X server of its
# own (TRUSMESH_TEST_XVFB=1, tests/support/private_display.h), as windows of
# two programs on one display take each other's input focus; xvfb-run's
# display is for the others (VTK offscreen pictures). GUI_JOBS=1: one at a time.
if ctest -N -L gui | grep -q "Total Tests: [1-9]"; then
  LIBGL_ALWAYS_SOFTWARE=1 TRUSMESH_TEST_XVFB=1 xvfb-run -a -s "-screen 0 1920x1200x24" \
    ctest --output-on-failure -L gui -j "${GUI_JOBS:-${JOBS:-$(nproc)}}" || status=$?
fi
t_gui=$(date +%s)
cd "$OLDPWD"  # back to the checkout
# Then the checking builds, each in its own folder (docs/formats.md,
# "Fuzzing and sanitizers"): the non-GUI tests under ASan + UBSan
# (build-asan/), and every file reader fuzzed deterministically (fixed seed
# and number of inputs per target; build-fuzz/). TRUSMESH_CHECKS=0 skips both
# (a quick local run).
t_asan=$t_gui t_fuzz=$t_gui
if [ "${TRUSMESH_CHECKS:-1}" != 0 ]; then
  bash scripts/sanitize.sh || status=1
  t_asan=$(date +%s)
  bash scripts/fuzz.sh || status=1
  t_fuzz=$(date +%s)
fi
echo "time: build $((t_build - t0)) s, tests $((t_tests - t_build)) s, GUI tests $((t_gui - t_tests)) s," \
     "sanitize $((t_asan - t_gui)) s, fuzz $((t_fuzz - t_asan)) s; total $((t_fuzz - t0)) s"
exit $status
