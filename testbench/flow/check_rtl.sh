#!/usr/bin/env bash
# render --mode rtl: a 64x64 frame of the default scene through the whole pipeline's Verilog
# gives exactly the image of render --mode fixed (idiff with zero tolerance on the subsurface
# term and the beauty image), and the bench found no word differing from the C-simulation.
set -euo pipefail
sss="$1"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
"$sss" render --mode fixed --width 64 --height 64 --out "$out/fixed" >/dev/null
"$sss" render --mode rtl --width 64 --height 64 --out "$out/rtl" 2>&1 | grep -v "^WARNING"
idiff -fail 0 -failpercent 0 -warn 0 "$out/fixed/sss.exr" "$out/rtl/sss.exr"
idiff -fail 0 -failpercent 0 -warn 0 "$out/fixed/beauty.exr" "$out/rtl/beauty.exr"
/usr/bin/python3 - "$out/rtl/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["mode"] == "rtl" and r["rtl"]["mismatches_vs_fixed"] == 0 and r["rtl"]["cycles"] > 0, r.get("rtl")
print("check_rtl: the RTL frame equals fixed mode's")
PY
