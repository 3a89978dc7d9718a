#!/usr/bin/env bash
# Layering (README "Architecture"): no Qt outside app/; vspring includes only
# Eigen, the standard library and itself. Fails naming the offending lines.
set -u
root=${1:?usage: check_layering.sh SOURCE_DIR}
cd "$root" || exit 2
fail=0
qt=$(grep -rnE '#include *[<"]Q[A-Za-z]' core vspring io 2>/dev/null)
if [ -n "$qt" ]; then echo "Qt outside app/:"; echo "$qt"; fail=1; fi
# The studio's models are Qt-free too (built without Qt, tested headless).
mq=$(grep -rnE '#include *([<"]Q[A-Za-z]|<Qt|<vtk|"app/studio/[a-z_]+\.h")' app/studio/model 2>/dev/null | grep -v '"app/studio/fit_settings.h"')
if [ -n "$mq" ]; then echo "app/studio/model must not use Qt, VTK or the studio's Qt classes:"; echo "$mq"; fail=1; fi
vs=$(grep -rnE '#include *<' vspring | grep -vE '#include *<(Eigen/[A-Za-z]+|[a-z_]+)>')
if [ -n "$vs" ]; then echo "vspring must depend on Eigen only:"; echo "$vs"; fail=1; fi
vsq=$(grep -rnE '#include *"' vspring | grep -vE '#include *"vspring/')
if [ -n "$vsq" ]; then echo "vspring includes another folder:"; echo "$vsq"; fail=1; fi
[ $fail -eq 0 ] && echo "layering ok: no Qt in core/vspring/io/app/studio/model; vspring uses Eigen and std only"
exit $fail
