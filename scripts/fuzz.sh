#!/usr/bin/env bash
# Fuzzes the file readers with libFuzzer (tests/fuzz/): installs what is
# missing (deps.sh checks: Clang, libFuzzer, ASan/UBSan runtimes), builds
# the fuzzers into build-fuzz/ (Clang, -fsanitize=fuzzer,address,undefined),
# replays every seed in tests/fuzz/corpus/<target>/ (which also holds the
# inputs of past findings, finding-*), then fuzzes each target.
#
# Two modes (docs/formats.md, "Fuzzing and sanitizers"):
#   bash scripts/fuzz.sh            CI: deterministic. A fixed seed (-seed=1)
#       and a fixed number of inputs per target (RUNS below, ~30-60 s each on
#       this 2-core VM), into a fresh scratch corpus; the same commit gives
#       the same inputs, the same coverage and the same result every time.
#   bash scripts/fuzz.sh --explore  bug hunting: a random seed, FUZZ_SECONDS
#       (default 300) per target, into build-fuzz/explore/<target>/ (kept
#       between runs, so each run goes on from the last). Its findings are
#       to be fixed and their inputs added to tests/fuzz/corpus/<target>/
#       as finding-*.<ext>, where the CI mode and fuzz_findings_test replay
#       them.
# Fails on any finding: a crash, a sanitizer report, a broken round-trip
# property, a leak, an input slower than 10 s or using more than 2 GB; the
# input is saved as build-fuzz/findings/<target>/crash-... (or leak-,
# timeout-, oom-) — replay it with build-fuzz/tests/fuzz/fuzz_<target> FILE.
#
# What made two CI runs of one commit differ, and what removes it:
#  - ASLR: libstdc++'s string code (inlined into the instrumented readers)
#    branches on where its source lies relative to its own buffer, so the
#    same input covered different edges from run to run (seen as
#    "INITED cov:" varying between 1179 and 1183 on the same seeds). The
#    fuzzers run under `setarch -R` (no address randomisation).
#  - a temporary file name of random length in the mesh harness's round
#    trip (write_mesh(path)), which moved the heap layout: the round trip
#    now goes through the stream forms (tests/fuzz/fuzz_mesh.cpp).
#  - a time limit (-max_total_time) instead of a number of inputs; a
#    scratch corpus kept from the last run (libFuzzer writes new inputs into
#    the first corpus folder and starts from what it holds); -reload
#    (periodic re-reading of the corpus): -runs=N, a fresh folder, -reload=0.
#  - VTK's SMP backend runs sequentially (VTK_SMP_BACKEND_IN_USE).
#  - the checkout's path: the corpus and suppression paths the fuzzer was
#    given (strings on its heap) and the caller's environment (on its stack)
#    had the checkout's length, so two clones at paths of different lengths
#    drifted apart. The fuzzers run from a stage folder of fixed-length name
#    with relative paths only, in a clean environment (fuzz_in_stage below).
#
#   FUZZ_TARGETS="session markups mesh_stl mesh_obj mesh_ply mesh_vtp"  (default: all)
#   FUZZ_RUNS=N      CI mode: inputs per target (default: per target, RUNS below)
#   FUZZ_SECONDS=N   --explore: seconds per target (default 300)
#   FUZZ_BUILD_DIR=...   JOBS=N  targets fuzzed at once (default: cores)
#   FUZZ_NO_BUILD=1  use the fuzzers already in FUZZ_BUILD_DIR (no configure/build)
set -euo pipefail
cd "$(dirname "$0")/.."
MODE=ci
case "${1:-}" in
  "") ;;
  --explore) MODE=explore ;;
  *) echo "usage: bash scripts/fuzz.sh [--explore]" >&2; exit 2 ;;
esac
bash scripts/deps.sh checks
ROOT=$PWD
BUILD_DIR=$(mkdir -p "${FUZZ_BUILD_DIR:-build-fuzz}" && cd "${FUZZ_BUILD_DIR:-build-fuzz}" && pwd)
TARGETS=(${FUZZ_TARGETS:-session markups mesh_stl mesh_obj mesh_ply mesh_vtp})
JOBS=${JOBS:-$(nproc)}
# Inputs per target in CI mode: ~20-40 s each on an idle 2-core VM, two
# targets at once (measured: docs/formats.md).
declare -A RUNS=([session]=35000 [markups]=15000 [mesh_stl]=30000 [mesh_obj]=45000 [mesh_ply]=50000 [mesh_vtp]=20000)
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi

# The fuzzers are built from paths of one length in every checkout: the
# compiler sees the sources as /tmp/trusmesh-src-<8 hex>/... and the build
# folder as /tmp/trusmesh-bld-<8 hex> (links to this checkout and its
# build folder; the digits: of the build folder's path). ASan records each
# source file's path in the binary's read-only data, so a checkout path of
# another length moved every global's address, and libFuzzer, which feeds
# the operands of compared addresses back into its mutations, then made
# other inputs (two clones at paths of different lengths gave different
# figures). With the links the binaries of two checkouts differ only in
# those digits. The build folder's generated files name the links: build
# it through this script (it remakes them), not with cmake --build directly.
ID=$(printf '%s' "$BUILD_DIR" | sha1sum | cut -c1-8)
SRC_LINK=/tmp/trusmesh-src-$ID BLD_LINK=/tmp/trusmesh-bld-$ID
start=$(date +%s)
if [ "${FUZZ_NO_BUILD:-0}" != 1 ]; then
  source scripts/cmake_lib.sh
  ln -sfn "$ROOT" "$SRC_LINK"
  ln -sfn "$BUILD_DIR" "$BLD_LINK"
  # A folder configured from another path (before these links) starts over.
  if [ -f "$BUILD_DIR/CMakeCache.txt" ] && ! grep -qx "CMAKE_HOME_DIRECTORY:INTERNAL=$SRC_LINK" "$BUILD_DIR/CMakeCache.txt"; then
    echo "fuzz: $BUILD_DIR was configured from another path; configuring it again from $SRC_LINK"
    rm -rf "$BUILD_DIR/CMakeCache.txt" "$BUILD_DIR/CMakeFiles"
  fi
  CC=clang CXX=clang++ cmake -S "$SRC_LINK" -B "$BLD_LINK" $(generator_args "$BUILD_DIR") -DTRUSMESH_FUZZ=ON \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only" "${launcher[@]}" \
    > "$BUILD_DIR.configure.log" 2>&1 \
    || { cat "$BUILD_DIR.configure.log"; echo "error: cmake configure failed (log above)" >&2; exit 1; }
  cmake --build "$BLD_LINK" -j "$JOBS"
fi
built=$(date +%s)

# allocator_may_return_null + a high -malloc_limit_mb: VTK's XML reader
# reserves what a file's cell offsets claim before reading the data (see
# docs/formats.md); an impossible reservation fails like it does outside the
# fuzzer (malloc returns null, VTK reports an error). Memory really used is
# still capped by -rss_limit_mb.
# The fuzzers run in a clean environment (env -i) holding only these, so
# that nothing of the caller's (its PWD, paths of its own length) reaches
# them: see "the checkout's path" above.
fuzz_env=(PATH=/usr/local/bin:/usr/bin:/bin
  ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:allocator_may_return_null=1"
  UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
  LSAN_OPTIONS="suppressions=lsan.supp:print_suppressions=0"
  VTK_SMP_BACKEND_IN_USE=Sequential VTK_SMP_MAX_THREADS=1)
if command -v llvm-symbolizer >/dev/null; then fuzz_env+=(ASAN_SYMBOLIZER_PATH="$(command -v llvm-symbolizer)"); fi
# No address randomisation where the kernel lets us (see above); without it
# the CI mode still runs, but two runs may then differ by a few inputs.
norandom=()
if setarch "$(uname -m)" -R true 2>/dev/null; then
  norandom=(setarch "$(uname -m)" -R)
else
  echo "fuzz: warning: setarch -R is not permitted here; address randomisation stays on (results may vary slightly)"
fi
common=(-timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1048576 -max_len=65536 -print_final_stats=1)

# One target: replay the seeds, then fuzz into a scratch corpus in the
# build folder (the seeds in the source tree are never written to).
# Every path the fuzzer sees is one of the same length in every checkout:
# it runs in a stage folder, /tmp/trusmesh-fuzz-<8 hex digits of the build
# folder's path>/<target>/ (one per checkout, so two checkouts can fuzz at
# once), whose links name the fuzzer (./fuzzer), the seeds (seeds/), the
# scratch corpus (scratch/), the findings (findings/) and the leak
# suppressions (lsan.supp) by relative paths.
STAGE=/tmp/trusmesh-fuzz-$ID
fuzz_in_stage() {  # fuzz_in_stage TARGET ARGS...: ./fuzzer ARGS in the target's stage folder
  local t=$1; shift
  (cd "$STAGE/$t" && env -i "${fuzz_env[@]}" "${norandom[@]}" ./fuzzer "$@")
}
run_target() {
  local t=$1 bin="$BUILD_DIR/tests/fuzz/fuzz_$t" seeds="$ROOT/tests/fuzz/corpus/$t"
  local findings="$BUILD_DIR/findings/$t" log="$BUILD_DIR/fuzz-$t.log" work
  [ -x "$bin" ] || { echo "error: fuzz.sh: no fuzzer $bin (targets: session markups mesh_stl mesh_obj mesh_ply mesh_vtp)" >&2; return 2; }
  [ -d "$seeds" ] || { echo "error: fuzz.sh: no seed corpus $seeds" >&2; return 2; }
  mkdir -p "$findings"
  if [ "$MODE" = ci ]; then
    work="$BUILD_DIR/corpus/$t"
    rm -rf "$work"  # fresh: libFuzzer starts from what the first corpus folder holds
  else
    work="$BUILD_DIR/explore/$t"
  fi
  mkdir -p "$work"
  rm -rf "$STAGE/$t" && mkdir -p "$STAGE/$t"
  ln -s "$bin" "$STAGE/$t/fuzzer"
  ln -s "$seeds" "$STAGE/$t/seeds"
  ln -s "$work" "$STAGE/$t/scratch"
  ln -s "$findings" "$STAGE/$t/findings"
  ln -s "$ROOT/tests/sanitizers/lsan.supp" "$STAGE/$t/lsan.supp"
  if ! fuzz_in_stage "$t" -runs=0 -rss_limit_mb=2048 -malloc_limit_mb=1048576 -artifact_prefix=findings/ seeds > "$log" 2>&1; then
    echo "fuzz: $t: FAILED on a seed (tests/fuzz/corpus/$t); log: $log"; tail -n 40 "$log"; return 1
  fi
  local how
  if [ "$MODE" = ci ]; then
    local runs=${FUZZ_RUNS:-${RUNS[$t]:-20000}}
    how=(-seed=1 -runs="$runs" -reload=0)
  else
    how=(-seed=0 -max_total_time="${FUZZ_SECONDS:-300}")
  fi
  local t0; t0=$(date +%s)
  if ! fuzz_in_stage "$t" "${how[@]}" "${common[@]}" -artifact_prefix=findings/ scratch seeds >> "$log" 2>&1; then
    echo "fuzz: $t: FINDING (input saved in $findings/); log: $log"; tail -n 60 "$log"; return 1
  fi
  local executed seed cov
  executed=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  seed=$(grep -o 'Seed: [0-9]*' "$log" | tail -n 1 | grep -o '[0-9]*$' || echo "?")
  cov=$(grep -o 'DONE *cov: [0-9]* ft: [0-9]*' "$log" | tail -n 1 | sed 's/DONE *//' || echo "cov: ?")
  echo "fuzz: $t: clean, $executed inputs in $(($(date +%s) - t0)) s, seed $seed, $cov, $(ls "$work" | wc -l) new corpus inputs + $(ls "$seeds" | wc -l) seeds ($MODE)"
}

status=0
pids=()
trap 'rm -rf "$STAGE"' EXIT  # only links: the corpora and findings are in the build folder
for t in "${TARGETS[@]}"; do
  run_target "$t" & pids+=($!)
  if [ ${#pids[@]} -ge "$JOBS" ]; then wait "${pids[0]}" || status=1; pids=("${pids[@]:1}"); fi
done
for p in "${pids[@]}"; do wait "$p" || status=1; done
echo "fuzz: build $((built - start)) s, fuzzing $(($(date +%s) - built)) s (${#TARGETS[@]} targets, $MODE mode, $JOBS at once)"
exit $status
