#!/usr/bin/env bash
# The open HLS flow end to end on the default scene and profile: every kernel's IR matches the
# C-simulation (XLS JIT), lints clean, co-simulates bit for bit on 100,000 random vectors plus the
# frame's own under random valid gaps and a mid-stream reset, has resources from Yosys and every
# multiplier's output in its own register; the whole pipeline (sss_top) lints clean and
# co-simulates a 64x64 frame bit for bit (also under backpressure on its output).
set -euo pipefail
sss="$1"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
"$sss" hls --vectors 100000 --out "$out" 2>&1 | grep -v "^WARNING"
/usr/bin/python3 - "$out" <<'PY'
import json, math, os, sys
d = sys.argv[1]
report = json.load(open(os.path.join(d, "hls_report.json")))
cosim = json.load(open(os.path.join(d, "cosim_report.json")))
assert set(report["kernels"]) >= {"sampler", "compactor", "rd_rom", "accumulator"}, report["kernels"].keys()
for name, k in report["kernels"].items():
    assert k["ir_check"]["mismatches"] == 0 and k["ir_check"]["vectors"] >= 5000, (name, k["ir_check"])
    assert k["lint"]["clean"], (name, k["lint"])
    c = cosim["kernels"][name]
    assert c["mismatches"] == 0 and c["vectors"] >= 100000, (name, c)
    assert c["items_per_cycle"] > 0.95, (name, c)   # II = 1 at full rate
    assert c["latency_cycles"] >= 1, (name, c)
    r = k["resources_xc7"]
    assert r["lut"] > 0 and r["ff"] > 0, (name, r)
for name, u in report["units"].items():
    # The scheduled critical path fits the clock it was scheduled at.
    assert u["critical_path_ps"] and 0 < u["critical_path_ps"] <= report["clock_ps"], (name, u["critical_path_ps"])
    # nextpnr's report: the routed critical path's delay is the period of the fmax it reports
    # (two parts of its JSON), split into logic and routing; utilisation of the LFE5U-85F's
    # 83,640 LUT4 and 156 MULT18X18D.
    e = u["ecp5"]
    path = e["critical_path"]
    assert e["fmax_mhz"] > 0 and abs(path["total_ns"] - 1000.0 / e["fmax_mhz"]) < 0.02 * path["total_ns"], (name, e["fmax_mhz"], path)
    assert path["logic_ns"] > 0 and path["routing_ns"] > 0 and abs(path["logic_ns"] + path["routing_ns"] - path["total_ns"]) < 0.01, path
    assert e["lut4"] > 0 and abs(e["utilisation_percent"]["lut4"] - 100.0 * e["lut4"] / 83640) < 0.01, (name, e)
    assert abs(e["utilisation_percent"]["mult18x18d"] - 100.0 * e["mult18x18d"] / 156) < 0.01, (name, e)
    # Every product has a stage of its own (hls/xls_ir.h multiply): each MULT18X18D's output
    # drives one register only, which the DSP takes in as its own.
    packed = e["dsp_registers"]
    assert packed["dsps"] == e["mult18x18d"] and packed["output_registers"] == packed["dsps"], (name, packed)
    assert os.path.exists(os.path.join(d, e["report"])) and os.path.exists(os.path.join(d, e["log"])), e
assert report["frame_model"]["estimated"] == [], report["frame_model"]["estimated"]  # routed clock, co-simulated latencies

top, lanes = report["top"], report["lanes"]
for key in ("stages", "latency_cycles", "ii", "clock_ps", "critical_path_ps", "lut", "ff", "dsp", "bram"):
    assert top.get(key) is not None, key
assert top["lint"]["clean"], top["lint"]
t = cosim["top"]
assert t["finished"] and t["pixels"] == top["frame_cycles_measured"]["frame"]["visible_pixels"] > 0, t
for label, run in t["runs"].items():
    assert run["mismatches"] == 0 and run["finished"], (label, run)
# One ASL entry against one pixel per lane per cycle is the design's ideal rate.
assert 0.8 * lanes <= t["pairs_per_cycle"] <= lanes, t["pairs_per_cycle"]
# The ASL (depth x (position + flux) bits) is in block RAM: at least that many 18-kbit RAMs.
ports = lambda unit, side: json.load(open(os.path.join(d, "vectors", unit, "manifest.json")))["streams"][side]["fields"]
word = sum(p["width"] for p in ports("sampler", "in")[:3]) + sum(p["width"] for p in ports("compactor", "out")[1:])
assert top["glue_xc7"]["bram"] >= math.ceil(top["parameters"]["asl_depth"] * word / 18432), (top["glue_xc7"], word)
check = report["frame_model"]["cycle_model_check"]
# The phase table counts each cycle of the top's sequence (the reset copies, the reads ahead, the
# lanes' copies, the output stage's reads): within 2 cycles of the co-simulated frame, not 1 %.
assert abs(check["modelled_cycles"] - check["cycles"]) <= 2, check
# Every unit and the top ran from random initial register values (several seeds) and passed the
# 4-state reset check.
for name, u in report["units"].items():
    runs = cosim["units"][name]["runs"]
    assert all(runs["x_initial_seed_%d" % s]["mismatches"] == 0 for s in (1, 2, 3)), (name, runs.keys())
    assert u["four_state_reset"]["clean"] and u["four_state_reset"]["watched"], (name, u["four_state_reset"])
assert all(t["runs"]["x_initial_seed_%d" % s]["mismatches"] == 0 for s in (1, 2)), t["runs"].keys()
assert top["four_state_reset"]["clean"] and "done" in top["four_state_reset"]["watched"], top["four_state_reset"]
PY
# The random initial values find what a 2-state run from zeros does not: the sampler with its
# reset taken out passes at full rate from zeros, and fails from random initial values (its valid
# bits, deeper than the bench's reset is long, come out as outputs nobody asked for).
mkdir -p "$out/unreset"
sed 's/if (rst) begin/if (1'"'"'b0) begin/' "$out/verilog/sampler.v" > "$out/unreset/sampler.v"
cmp -s "$out/verilog/sampler.v" "$out/unreset/sampler.v" && { echo "check_hls: the sampler has no 'if (rst)' to take out"; exit 1; }
source_dir="$(cd "$(dirname "$0")/../.." && pwd)"
(cd "$source_dir/scripts" && "$source_dir/.venv/bin/python" - "$out" <<'PY'
import os, sys
from flow import benches
d = sys.argv[1]
r = benches.cosimulate(os.path.join(d, "unreset", "sampler.v"), "sampler", os.path.join(d, "vectors", "sampler"),
                       os.path.join(d, "unreset", "cosim"))
runs = {label: run["mismatches"] for label, run in r["runs"].items()}
assert runs["full_rate"] == 0, runs
assert sum(runs["x_initial_seed_%d" % s] for s in benches.X_SEEDS) > 0, runs
print("check_hls: the unreset sampler passes from zeros and fails from random initial values:", runs)
PY
)
echo "check_hls: all checks passed"
