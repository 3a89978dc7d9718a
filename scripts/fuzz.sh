#!/usr/bin/env bash
# Fuzzes the file readers with libFuzzer (tests/fuzz/): installs what is
# missing (deps.sh checks: Clang, libFuzzer, ASan/UBSan runtimes), builds
# the fuzzers into build-fuzz/ (Clang, -fsanitize=fuzzer,address,undefined),
# replays every seed in tests/fuzz/corpus/<target>/ (which also holds the
# inputs of past findings), then fuzzes each target for FUZZ_SECONDS.
# Fails on any finding: a crash, a sanitizer report, a broken round-trip
# property, a leak, an input slower than 10 s or using more than 2 GB; the
# input is saved as build-fuzz/findings/<target>/crash-... (or leak-,
# timeout-, oom-) — replay it with build-fuzz/fuzz_<target> FILE.
#   FUZZ_SECONDS=N   seconds per target (default 30)
#   FUZZ_TARGETS="session markups mesh_stl mesh_obj mesh_ply mesh_vtp"  (default: all)
#   FUZZ_BUILD_DIR=...   JOBS=N  targets fuzzed at once (default: cores)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh checks
ROOT=$PWD
BUILD_DIR=${FUZZ_BUILD_DIR:-build-fuzz}
SECONDS_PER_TARGET=${FUZZ_SECONDS:-30}
TARGETS=(${FUZZ_TARGETS:-session markups mesh_stl mesh_obj mesh_ply mesh_vtp})
JOBS=${JOBS:-$(nproc)}
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi

start=$(date +%s)
CC=clang CXX=clang++ cmake -S . -B "$BUILD_DIR" -DTRUSMESH_FUZZ=ON \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only" "${launcher[@]}" \
  > "$BUILD_DIR.configure.log" 2>&1 \
  || { cat "$BUILD_DIR.configure.log"; echo "error: cmake configure failed (log above)" >&2; exit 1; }
cmake --build "$BUILD_DIR" -j "$JOBS"
built=$(date +%s)

# allocator_may_return_null + a high -malloc_limit_mb: VTK's XML reader
# reserves what a file's cell offsets claim before reading the data (see
# docs/formats.md); an impossible reservation fails like it does outside the
# fuzzer (malloc returns null, VTK reports an error). Memory really used is
# still capped by -rss_limit_mb.
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:allocator_may_return_null=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$ROOT/tests/sanitizers/lsan.supp:print_suppressions=0"
if command -v llvm-symbolizer >/dev/null; then export ASAN_SYMBOLIZER_PATH=$(command -v llvm-symbolizer); fi

# One target: replay the seeds, then fuzz into a scratch corpus in the
# build folder (the seeds in the source tree are never written to).
run_target() {
  local t=$1 bin="$BUILD_DIR/tests/fuzz/fuzz_$t" seeds="$ROOT/tests/fuzz/corpus/$t"
  local work="$BUILD_DIR/corpus/$t" findings="$BUILD_DIR/findings/$t" log="$BUILD_DIR/fuzz-$t.log"
  [ -x "$bin" ] || { echo "error: fuzz.sh: no fuzzer $bin (targets: session markups mesh_stl mesh_obj mesh_ply mesh_vtp)" >&2; return 2; }
  [ -d "$seeds" ] || { echo "error: fuzz.sh: no seed corpus $seeds" >&2; return 2; }
  mkdir -p "$work" "$findings"
  if ! "$bin" -runs=0 -rss_limit_mb=2048 -malloc_limit_mb=1048576 -artifact_prefix="$findings/" "$seeds" > "$log" 2>&1; then
    echo "fuzz: $t: FAILED on a seed (tests/fuzz/corpus/$t); log: $log"; tail -n 40 "$log"; return 1
  fi
  if ! "$bin" -max_total_time="$SECONDS_PER_TARGET" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1048576 -max_len=65536 \
        -print_final_stats=1 -artifact_prefix="$findings/" "$work" "$seeds" >> "$log" 2>&1; then
    echo "fuzz: $t: FINDING (input saved in $findings/); log: $log"; tail -n 60 "$log"; return 1
  fi
  local runs; runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  echo "fuzz: $t: clean, $runs inputs in ${SECONDS_PER_TARGET} s (corpus $(ls "$work" | wc -l) + $(ls "$seeds" | wc -l) seeds)"
}

status=0
pids=()
for t in "${TARGETS[@]}"; do
  run_target "$t" & pids+=($!)
  if [ ${#pids[@]} -ge "$JOBS" ]; then wait "${pids[0]}" || status=1; pids=("${pids[@]:1}"); fi
done
for p in "${pids[@]}"; do wait "$p" || status=1; done
echo "fuzz: build $((built - start)) s, fuzzing $(($(date +%s) - built)) s (${#TARGETS[@]} targets x ${SECONDS_PER_TARGET} s, $JOBS at once)"
exit $status
