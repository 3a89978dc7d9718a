#!/usr/bin/env bash
# The non-GUI tests under AddressSanitizer + UndefinedBehaviorSanitizer:
# installs what is missing (deps.sh checks), builds everything but the
# studio and the benchmarks with GCC and -fsanitize=address,undefined (-O1,
# asserts on, -g1) into
# build-asan/, and runs `ctest -LE gui` there. Any sanitizer report fails its
# test (halt_on_error; UBSan does not recover). Leaks inside third-party
# libraries are suppressed narrowly by tests/sanitizers/lsan.supp.
# GCC, not Clang: Debian's ITK 5.2 headers were generated for GCC only
# (itk_compiler_detection.h: "#error Unsupported compiler" under Clang); the
# runtimes (libasan8, libubsan1) come with g++.
# Left out of the sanitized run, where they would take most of its time only
# to repeat, many times over, code that shorter tests already run under ASan:
#  - test programs marked NOT_SANITIZED in tests/CMakeLists.txt, not even
#    built here: the studies and accuracy sweeps and their CLI runs (the
#    fit and study loop of deform_test, study_test and uncertainty_cli_test,
#    hundreds of times), the phantom's image statistics (the generator that
#    phantom_visibility_test runs), the shipped model's rebuild;
#  - SANITIZE_EXCLUDE (a ctest -E regex; "" runs everything): the cases
#    that take 20-40 s each under ASan to repeat what their neighbours run
#    once: the two shape-prior sweeps (leave-one-out over 16 glands; 4
#    shapes x 20 contours), two study-runner sweeps (every noise condition,
#    every pair of users), two phantom-visibility statistics (8 seeds x 4
#    presets; rendered images), two contour-sampling sweeps (every seed and
#    scheme; a sphere's cuts), the assist loop's end-to-end sweep (3 seeds x
#    2 detector settings x 8 planes: 101 s under ASan; the loop itself stays
#    in, Assist.AcceptedPointsLieOnTheVisibleBoundary) and the clicks-prior
#    sweep (5 seeds x 7 planes: 45 s; the detector stays in,
#    BoundaryDetectorPhantom.*), and the command-line bad-input tables of
#    the mesh, session and markups readers (33, 23 and 16 s: those readers
#    are fuzzed under ASan + UBSan, scripts/fuzz.sh, on thousands of bad
#    inputs; their error messages are checked in the normal run; the image
#    table stays in, images are
#    not fuzzed).
# They all still run, unsanitized, in the normal suite (docs/formats.md,
# "Time", has what this saves).
#   ASAN_BUILD_DIR=...  another build folder   JOBS=N  parallel jobs (default: cores)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh checks
ROOT=$PWD
BUILD_DIR=${ASAN_BUILD_DIR:-build-asan}
JOBS=${JOBS:-$(nproc)}
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache); fi

# Also during the build: gtest_discover_tests runs each test binary.
# allocator_may_return_null: an impossible allocation fails as it does
# outside ASan (malloc returns null) instead of aborting: VTK's XML reader
# asks for what a damaged file's cell offsets claim (docs/formats.md,
# fuzzing finding 3; tests/fuzz_findings_test.cpp replays it).
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=0:detect_leaks=1:allocator_may_return_null=1:check_initialization_order=1:strict_init_order=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$ROOT/tests/sanitizers/lsan.supp:print_suppressions=0"
if command -v llvm-symbolizer >/dev/null; then export ASAN_SYMBOLIZER_PATH=$(command -v llvm-symbolizer); fi

source scripts/cmake_lib.sh
start=$(date +%s)
CC=gcc CXX=g++ cmake -S . -B "$BUILD_DIR" $(generator_args "$BUILD_DIR") -DTRUSMESH_SANITIZE=ON \
  -DTRUSMESH_BUILD_STUDIO=OFF -DTRUSMESH_BUILD_BENCH=OFF \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" \
  "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1" "${launcher[@]}" ${CMAKE_ARGS:-} \
  > "$BUILD_DIR.configure.log" 2>&1 \
  || { cat "$BUILD_DIR.configure.log"; echo "error: cmake configure failed (log above)" >&2; exit 1; }
cmake --build "$BUILD_DIR" -j "$JOBS"
built=$(date +%s)
status=0
EXCLUDE=${SANITIZE_EXCLUDE-'^(BadInput\.(Meshes|Sessions|Markups)|Assist\.EndToEndFromTwoHandContoursAndEightPlanes|BoundaryDetectorPhantom\.ThreeClicksOnTheBoundaryAtClinicalOverSeeds|PriorFit\.(LeaveOneOutGainOnRealGlands|ShapesThatAreNotProstatesAreNotPulledWithTwentyContours)|StudyRunner\.(NoiseConditionsInOrderAndTheSameRowsForAnyThreadCount|RepeatabilityComparesEveryOrderedPairOfUsers)|PhantomVisibility\.(InvisibleFractionOrderedEasyClinicalHard|ImageHasContrastWhereVisibleAndNoneWhereNot)|Shapes\.(DeterministicPerSeed|SphereCutIsACircle))$'}
exclude=()
if [ -n "$EXCLUDE" ]; then exclude=(-E "$EXCLUDE"); fi
(cd "$BUILD_DIR" && ctest --output-on-failure -j "$JOBS" -LE gui "${exclude[@]}") || status=$?
echo "sanitize: build $((built - start)) s, tests $(($(date +%s) - built)) s (ASan + UBSan, $BUILD_DIR)"
exit $status
