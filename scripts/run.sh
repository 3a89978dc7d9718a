#!/usr/bin/env bash
# The main job: install what is missing, build, check the fit on the embedded
# demo session (a synthetic prostate, 15 partial contours), then open the
# studio on the embedded default (data/synthetic/phantom: the TRUS phantom
# and its contour session).
#   NO_STUDIO=1   stop after the build and the fit check (no window)
#   STUDIO_ARGS   arguments for trusmesh-studio (e.g. an image or a session)
set -euo pipefail
cd "$(dirname "$0")/.."
# Only the two programs it runs (scripts/test.sh builds everything).
BUILD_TARGETS="trusmesh trusmesh-studio" bash scripts/build.sh
BUILD_DIR=${BUILD_DIR:-build}
OUT=${OUT:-$BUILD_DIR/demo}
mkdir -p "$OUT"
if [ -f data/synthetic/demo-session.json ]; then
  "$BUILD_DIR/app/trusmesh" fit data/synthetic/demo-session.json -o "$OUT/demo-surface.stl" --report "$OUT/demo-report.json"
  "$BUILD_DIR/app/trusmesh" check "$OUT/demo-surface.stl"
  echo "surface: $OUT/demo-surface.stl   report: $OUT/demo-report.json"
fi

STUDIO="$BUILD_DIR/app/studio/trusmesh-studio"
if [ "${NO_STUDIO:-0}" = 1 ]; then
  exit 0
fi
if [ ! -x "$STUDIO" ]; then
  echo "note: $STUDIO was not built (Qt5 / VTK's Qt module missing?); nothing to open."
  exit 0
fi
if [ -z "${DISPLAY:-}" ] && [ -z "${WAYLAND_DISPLAY:-}" ]; then
  cat <<EOF
note: no display (DISPLAY is not set), so the studio cannot open a window here.
  On a desktop:            $STUDIO
  Without a screen:        xvfb-run -a -s "-screen 0 1920x1200x24" $STUDIO
  A picture of the window: xvfb-run -a -s "-screen 0 1920x1200x24" $STUDIO --screenshot studio.png
With no argument it opens the embedded default (data/synthetic/phantom/session.json).
EOF
  exit 0
fi
echo "opening the studio on the embedded default: $STUDIO ${STUDIO_ARGS:-}"
# shellcheck disable=SC2086  # STUDIO_ARGS is a list of words
exec "$STUDIO" ${STUDIO_ARGS:-}
