#!/usr/bin/env bash
# The fit as a user runs it (issue 20): `trusmesh fit` in a fresh process,
# on 30 partial contours (scheme 3) cut from several shapes, at 384 quads
# (--levels 0) and at the default 1,536. Prints, per shape and level, the
# median of the report's fit_ms and of the whole process's wall time over
# RUNS fresh processes. docs/performance.md, "Issue 20: the fit a user runs".
#   BUILD_DIR=build  RUNS=7  bash scripts/fit_speed.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
RUNS=${RUNS:-7}
T=$BUILD_DIR/app/trusmesh
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
truths=(data/synthetic/phantom/truth.stl data/synthetic/demo-truth.stl)
L=../shared/data/msd-prostate-labels
for g in prostate_00 prostate_13 prostate_32; do
  [ -f "$L/$g.nii.gz" ] && truths+=("$L/$g.nii.gz")
done
[ -d "$L" ] || echo "note: ../shared/data is absent: the real glands are left out" >&2
printf '%-26s %6s %8s %8s %10s %s\n' shape levels fit_ms wall_ms iterations converged
for t in "${truths[@]}"; do
  name=$(basename "$t"); name=${name%%.*}
  "$T" sample "$t" --scheme 3 --count 30 --seed 1 -o "$work/$name.json" > /dev/null
  for lv in 0 1; do
    for r in $(seq "$RUNS"); do
      s=$(date +%s%N)
      "$T" fit "$work/$name.json" --levels "$lv" -o "$work/out.stl" --report "$work/r$r.json" > /dev/null 2>&1
      e=$(date +%s%N)
      echo $(( (e - s) / 1000 )) > "$work/w$r"
    done
    python3 - "$work" "$RUNS" "$name" "$lv" <<'PY'
import json, sys, statistics
w, n, name, lv = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
reps = [json.load(open(f"{w}/r{r}.json")) for r in range(1, n + 1)]
walls = [int(open(f"{w}/w{r}").read()) / 1000 for r in range(1, n + 1)]
print(f"{name:26s} {lv:>6s} {statistics.median(r['fit_ms'] for r in reps):8.1f} {statistics.median(walls):8.0f} "
      f"{reps[0]['iterations']:10d} {all(r['converged'] for r in reps)}")
PY
  done
done
