#!/usr/bin/env bash
# `cmake --install` into a prefix, the prefix moved elsewhere: the moved `sss` finds its data and
# scripts in its own tree (not in the source tree), renders, and reports its version.
set -euo pipefail
build="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/first" >/dev/null
mv "$work/first" "$work/moved"
sss="$work/moved/bin/sss"
"$sss" --version >"$work/version"
grep -q "^files: $work/moved/share/sss$" "$work/version" || { echo "the moved install does not find its own files:"; cat "$work/version"; exit 1; }
for f in data/materials.json scripts/xls_flow.py scripts/flow/top.py hls/rtl/sss_fifo.v testbench/cosim/top_tb.cpp \
         host/support/vector_set.h host/support/files.h host/support/errors.h; do
  [ -s "$work/moved/share/sss/$f" ] || { echo "the install lacks share/sss/$f"; exit 1; }
done
# Run from elsewhere, with the default scene (which reads data/materials.json) and a named profile.
(cd "$work" && "$sss" render --mode fixed --profile default --width 16 --height 16 --out "$work/out" >/dev/null 2>&1)
[ -s "$work/out/beauty.exr" ] || { echo "the moved install rendered nothing"; exit 1; }
echo "check_install: the moved install works"
