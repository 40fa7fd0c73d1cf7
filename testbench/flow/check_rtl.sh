#!/usr/bin/env bash
# render --mode rtl: frames of the default scene through the whole pipeline's Verilog give
# exactly the images of render --mode fixed (idiff with zero tolerance on the subsurface term and
# the beauty image), and the bench found no word differing from the C-simulation: a 64x64 frame,
# an ASL over capacity (survivors dropped and counted) and an empty ASL (every sample below the
# threshold), a frame lit by a point light, and a frame whose table holds the samples' footprint.
set -euo pipefail
sss="$1"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
check() {
  local name="$1"
  shift
  "$sss" render --mode fixed "$@" --out "$out/$name/fixed" >/dev/null
  "$sss" render --mode rtl "$@" --out "$out/$name/rtl" 2>&1 | grep -E "^(rtl|xls_flow: sss_top)"
  idiff -fail 0 -failpercent 0 -warn 0 "$out/$name/fixed/sss.exr" "$out/$name/rtl/sss.exr" >/dev/null
  idiff -fail 0 -failpercent 0 -warn 0 "$out/$name/fixed/beauty.exr" "$out/$name/rtl/beauty.exr" >/dev/null
  /usr/bin/python3 - "$out/$name/rtl/report.json" "$out/$name/fixed/report.json" <<'PY'
import json, sys
rtl, fixed = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert rtl["mode"] == "rtl" and rtl["rtl"]["mismatches_vs_fixed"] == 0 and rtl["rtl"]["cycles"] > 0, rtl.get("rtl")
assert (rtl["asl_count"], rtl["asl_overflow"]) == (fixed["asl_count"], fixed["asl_overflow"])
PY
  echo "check_rtl: $name: the RTL frame equals fixed mode's"
}
check frame64 --width 64 --height 64
check asl_overflow --width 24 --height 24 --asl-size 256
check empty_asl --width 16 --height 16 --threshold 1e9
# A point light: the sampler's 1/sqrt (seed ROM, Newton steps) and falloff through the RTL too.
check point_light --width 16 --height 16 --lights 'point:12,15,30:900,900,900'
# The marble sphere's samples are farther apart than marble needs: its table holds Rd through the
# samples' Gaussian footprint, and the RTL reads the same words.
check footprint --scene sphere --width 24 --height 24
/usr/bin/python3 -c "import json,sys; assert json.load(open(sys.argv[1]))['rd_table']['footprint']['sigma_mm'] > 0" \
  "$out/footprint/fixed/report.json"
