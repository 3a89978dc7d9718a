#!/usr/bin/env bash
# What including a header costs each file that includes it: compiles a file
# that only includes HEADER (default <CLI/CLI.hpp>) with the normal build's
# flags (Release, -O3) and the sanitizer build's (-O1 -g1
# -fsanitize=address,undefined), RUNS times each, and prints the CPU seconds
# (user + sys) of each compile. The figures for CLI11 in docs/formats.md
# ("Time") come from this.
#   bash scripts/header_cost.sh [HEADER] [RUNS]
set -euo pipefail
header=${1:-CLI/CLI.hpp}
runs=${2:-3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '#include <%s>\nint main() { return 0; }\n' "$header" > "$tmp/only_header.cpp"
measure() {
  local label=$1; shift
  for i in $(seq "$runs"); do
    /usr/bin/time -f "%U %S" -o "$tmp/t" g++ -std=c++17 "$@" -c "$tmp/only_header.cpp" -o "$tmp/o.o"
    awk -v l="$label" -v i="$i" '{printf "%s run %d: %.2f s of CPU\n", l, i, $1 + $2}' "$tmp/t"
  done
}
echo "header <$header>, $(g++ --version | head -1)"
measure "Release -O3" -O3 -DNDEBUG
measure "ASan+UBSan -O1 -g1" -O1 -g1 -fsanitize=address,undefined
