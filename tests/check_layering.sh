#!/usr/bin/env bash
# Layering (README "Architecture", docs/architecture.md): no Qt outside app/;
# vspring includes only Eigen, the standard library and itself; core/ is in
# rooms, each including only the rooms beneath it that it may use. Fails
# naming the offending files and lines.
set -u
root=${1:?usage: check_layering.sh SOURCE_DIR}
cd "$root" || exit 2
fail=0
qt=$(grep -rnE '#include *[<"]Q[A-Za-z]' core vspring io 2>/dev/null)
if [ -n "$qt" ]; then echo "Qt outside app/:"; echo "$qt"; fail=1; fi
# The studio's models are Qt-free too (built without Qt, tested headless):
# no Qt, no VTK, nothing of the studio outside app/studio/model/.
mq=$(grep -rnE '#include *([<"]Q[A-Za-z]|<Qt|<vtk|"app/studio/)' app/studio/model 2>/dev/null | grep -v '#include *"app/studio/model/')
if [ -n "$mq" ]; then echo "app/studio/model must not use Qt, VTK or the studio's Qt classes:"; echo "$mq"; fail=1; fi
vs=$(grep -rnE '#include *<' vspring | grep -vE '#include *<(Eigen/[A-Za-z]+|[a-z_]+)>')
if [ -n "$vs" ]; then echo "vspring must depend on Eigen only:"; echo "$vs"; fail=1; fi
vsq=$(grep -rnE '#include *"' vspring | grep -vE '#include *"vspring/')
if [ -n "$vsq" ]; then echo "vspring includes another folder:"; echo "$vsq"; fail=1; fi
# core/ in rooms: the rooms a room's files may include (besides its own, the
# header-only core/parallel.h, vspring, Eigen, CGAL and the standard
# library), as core/CMakeLists.txt links them. Order from the bottom:
# geometry, session, then tools, assist and synthetic side by side, study.
declare -A ALLOWED=(
  [geometry]=""
  [session]="geometry"
  [tools]="session geometry"
  [assist]="session geometry"
  [synthetic]="session geometry"
  [study]="synthetic assist session geometry"
)
# Every file of core/ is in a room, but core/CMakeLists.txt and core/parallel.h.
loose=$(find core -mindepth 1 -maxdepth 1 ! -name CMakeLists.txt ! -name parallel.h -print | while read -r p; do
  [ -d "$p" ] && [ -n "${ALLOWED[$(basename "$p")]+x}" ] || echo "$p"; done)
if [ -n "$loose" ]; then echo "core/: outside a room (geometry, session, tools, assist, synthetic, study):"; echo "$loose"; fail=1; fi
for room in "${!ALLOWED[@]}"; do
  [ -d "core/$room" ] || { echo "core/$room: the room is missing"; fail=1; continue; }
  ok="$room${ALLOWED[$room]:+ ${ALLOWED[$room]}}"
  up=$(grep -rnE '#include *"core/' "core/$room" | while IFS= read -r line; do
    inc=$(sed -E 's/.*#include *"core\/([^"]*)".*/\1/' <<<"$line")
    [ "$inc" = parallel.h ] && continue
    r=${inc%%/*}
    [ "$r" != "$inc" ] && [[ " $ok " == *" $r "* ]] || echo "$line"
  done)
  if [ -n "$up" ]; then echo "core/$room may include only core/{${ok// /,}}/ and core/parallel.h:"; echo "$up"; fail=1; fi
done
other=$(grep -rnE '#include *"(io|app|tests|bench)/' core)
if [ -n "$other" ]; then echo "core/ includes a folder above it:"; echo "$other"; fail=1; fi
[ $fail -eq 0 ] && echo "layering ok: no Qt in core/vspring/io/app/studio/model; vspring uses Eigen and std only; core/ rooms include only the rooms beneath them"
exit $fail
