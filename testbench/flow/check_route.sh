#!/usr/bin/env bash
# `sss hls --route-top`, small: the whole top at one lane synthesised, placed and routed on the
# LFE5U-85F; its fmax is what clocks the frame model, its utilisation is a share of the part, and
# the cycle model still matches the co-simulated frame. (The full-size runs are in docs/realtime.md.)
# At the default clock target, so the units' own routes are hls_flow's, from the cache of tool
# runs: what this adds is the top's route (about 4 minutes on a quiet 2-core machine).
set -euo pipefail
sss="$1"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
"$sss" hls --route-top --lanes 1 --vectors 20 --cosim-width 16 --out "$out" 2>&1 | grep -v "^WARNING"
/usr/bin/python3 - "$out" <<'PY'
import json, os, sys
report = json.load(open(os.path.join(sys.argv[1], "hls_report.json")))
routed, model = report["top"]["ecp5_routed"], report["frame_model"]
assert routed["fmax_mhz"] and routed["fmax_mhz"] > 10, routed
# Every unit is in the routed top, so it is slower than none of them alone and uses at least their multipliers.
assert routed["fmax_mhz"] <= 1.05 * min(u["ecp5"]["fmax_mhz"] for u in report["units"].values()), routed["fmax_mhz"]
assert routed["mult18x18d"] >= sum(u["ecp5"]["mult18x18d"] for u in report["units"].values()), routed
for key, share in routed["utilisation_percent"].items():
    assert 0 <= share <= 100, (key, share)
assert abs(routed["utilisation_percent"]["lut4"] - 100.0 * routed["lut4"] / 83640) < 0.1, routed
path = routed["critical_path"]
assert path["from"] and path["to"] and path["logic_ns"] + path["routing_ns"] > 0, path
# The frame model runs at the routed clock, and its cycles match the co-simulated top.
assert model["clock_mhz"] == routed["fmax_mhz"] and "whole top" in model["clock_source"], model["clock_source"]
assert abs(model["cycle_model_check"]["modelled_cycles"] - model["cycle_model_check"]["cycles"]) <= 2, model["cycle_model_check"]
print("check_route: all checks passed (%.1f MHz, %.0f s)" % (routed["fmax_mhz"], routed["seconds"]))
PY
