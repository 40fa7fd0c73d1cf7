#!/usr/bin/env bash
# The open HLS flow end to end on the default scene and profile: every kernel's IR matches the
# C-simulation (XLS JIT), lints clean, co-simulates bit for bit under random valid gaps,
# backpressure and a mid-stream reset, and has resources from Yosys.
set -euo pipefail
sss="$1"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
"$sss" hls --vectors 500 --out "$out" 2>&1 | grep -v "^WARNING"
/usr/bin/python3 - "$out" <<'PY'
import json, os, sys
d = sys.argv[1]
report = json.load(open(os.path.join(d, "hls_report.json")))
cosim = json.load(open(os.path.join(d, "cosim_report.json")))
assert set(report["kernels"]) >= {"sampler", "compactor", "rd_rom", "accumulator"}, report["kernels"].keys()
for name, k in report["kernels"].items():
    assert k["ir_check"]["mismatches"] == 0 and k["ir_check"]["vectors"] >= 500, (name, k["ir_check"])
    assert k["lint"]["clean"], (name, k["lint"])
    c = cosim["kernels"][name]
    assert c["mismatches"] == 0 and c["vectors"] >= 500, (name, c)
    assert c["items_per_cycle"] > 0.95, (name, c)   # II = 1 at full rate
    assert c["latency_cycles"] >= 1, (name, c)
    r = k["resources_xc7"]
    assert r["lut"] > 0 and r["ff"] > 0, (name, r)
print("check_hls: all checks passed")
PY
