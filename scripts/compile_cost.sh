#!/usr/bin/env bash
# What one source file costs to compile at other optimisation levels: takes
# the file's compile command from a Ninja build folder (`ninja -t
# commands`), replaces its -O level by each LEVEL in turn, compiles into a
# temporary file and prints the CPU seconds (user + sys). The test files'
# figures in tests/CMakeLists.txt and docs/formats.md ("Time") come from this:
#   bash scripts/compile_cost.sh build tests/session_json_test.cpp -O3 -O1
#   bash scripts/compile_cost.sh build-asan tests/session_json_test.cpp -O1 -O0
# (in a folder configured before TRUSMESH_TEST_OPT, or with it empty, the
# command holds the build type's level; any -O in it is replaced).
set -euo pipefail
[ $# -ge 3 ] || { echo "usage: $0 BUILD_DIR SOURCE LEVEL..." >&2; exit 2; }
dir=$1 src=$2; shift 2
[ -f "$dir/build.ninja" ] || { echo "error: $dir: not a Ninja build folder" >&2; exit 2; }
cmd=$(cd "$dir" && ninja -t commands | grep -E -- "-c [^ ]*/$src\$" | head -1) || true
[ -n "$cmd" ] || { echo "error: $dir: no compile command for $src" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Output into the temporary folder, no dependency file.
cmd=$(sed -E "s# -o [^ ]+\.o# -o $tmp/out.o#; s# -MD -MT [^ ]+ -MF [^ ]+##" <<<"$cmd")
for level in "$@"; do
  c=$(sed -E "s/ -O[0-3sg]( |$)/ /g" <<<"$cmd")
  (cd "$dir" && eval "/usr/bin/time -f '%U %S' -o '$tmp/t' $c $level") || { echo "error: the compile failed at $level" >&2; exit 1; }
  awk -v l="$level" -v s="$src" '{printf "%s %s: %.2f s of CPU\n", s, l, $1 + $2}' "$tmp/t"
done
