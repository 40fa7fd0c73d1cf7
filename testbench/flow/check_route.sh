#!/usr/bin/env bash
# `sss hls --route-top`, small: the whole top at one lane synthesised, placed and routed on the
# LFE5U-85F; its fmax is what clocks the frame model, its utilisation is a share of the part, the
# cycle model still matches the co-simulated frame, and the real-time benchmark's rows are that
# clock over the frames' cycles. (The full-size runs are in docs/realtime.md.)
# At the default clock target, so the units' own routes are hls_flow's, from the cache of tool
# runs: what this adds is the top's route (about 4 minutes on a quiet 2-core machine).
set -euo pipefail
sss="$1"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
# Through the real-time benchmark (scripts/realtime.py), as docs/realtime.md runs it, at one lane
# and a small frame: it routes the top (`sss hls --route-top`), renders the frame against the
# converged reference and clocks its cycles with the routed fmax.
source_dir="$(cd "$(dirname "$0")/../.." && pwd)"
"$source_dir/.venv/bin/python" "$source_dir/scripts/realtime.py" "$sss" default "$out" --lanes 1 --lights 1 --clock-ps 4000 \
  --resolutions 64x64 --strides 1,2 --table-mapping r 2>&1 | grep -v "^WARNING"
/usr/bin/python3 - "$out" <<'PY'
import json, os, sys
report = json.load(open(os.path.join(sys.argv[1], "hls_1_l1", "hls_report.json")))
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
# The benchmark's rows: the routed clock of the one lane count, and cycles over clock as frames a second.
realtime = json.load(open(os.path.join(sys.argv[1], "realtime.json")))
assert [(d["lanes"], d["routed"], d["clock_mhz"]) for d in realtime["designs"]] == [(1, True, routed["fmax_mhz"])], realtime["designs"]
assert [(r["width"], r["stride"]) for r in realtime["rows"]] == [(64, 1), (64, 2)], realtime["rows"]
for row in realtime["rows"]:
    assert row["lanes"] == 1 and row["clock_mhz"] == routed["fmax_mhz"], row
    assert abs(row["fps"] - row["clock_mhz"] * 1e6 / row["cycles"]) < 0.06, row
    assert 0 < row["sss_rel_rmse"] < 0.2 and row["evaluated_points"] <= row["visible_pixels"], row
assert realtime["rows"][1]["cycles"] < realtime["rows"][0]["cycles"], realtime["rows"]  # stride 2 evaluates fewer points
print("check_route: all checks passed (%.1f MHz, %.0f s)" % (routed["fmax_mhz"], routed["seconds"]))
PY
