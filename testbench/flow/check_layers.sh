#!/usr/bin/env bash
# The layer check (cmake/check_layers.cmake) passes the project's own host/ and refuses a file
# that includes a header of a layer above its own, naming the file, the include and the layers
# it may use.
set -euo pipefail
source_dir="$1"
layers="support,scene,physics,accel,flow,render,cli"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
check() {  # SOURCE LAYER
  cmake -DLAYER="$2" -DLAYERS="$layers" -DSOURCE_DIR="$1" -DSTAMP="$work/stamp" -P "$source_dir/cmake/check_layers.cmake"
}
for layer in ${layers//,/ }; do check "$source_dir" "$layer" >/dev/null; done
mkdir -p "$work/tree/host/scene" "$work/tree/host/accel"
printf '#include "host/scene/mesh.h"\n' > "$work/tree/host/accel/ok.h"
printf '#pragma once\n#include "host/scene/mesh.h"\n#include "host/accel/profile.h"\n' > "$work/tree/host/scene/wrong.h"
check "$work/tree" accel >/dev/null
if check "$work/tree" scene >"$work/log" 2>&1; then echo "an include from a layer above was accepted"; exit 1; fi
grep -q 'host/scene/wrong.h: #include "host/accel/profile.h"' "$work/log" || { cat "$work/log"; exit 1; }
grep -q "may include only: support scene" "$work/log" || { cat "$work/log"; exit 1; }
echo "check_layers: all checks passed"
