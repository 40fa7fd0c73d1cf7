#!/usr/bin/env bash
# Placement seeds (scripts/flow/synthesis.py ecp5_place_and_route, `sss hls --route-seeds`): a
# small registered multiply-add synthesised once and placed and routed with three nextpnr seeds;
# the result is the fastest routed seed, its log and report are the folder's nextpnr.log and
# nextpnr_report.json, and every seed is listed. A route stopped by its time limit counts as not
# routed, and with no seed routed the call fails naming them; repeated seeds are refused.
set -euo pipefail
source_dir="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cat > "$work/mac.v" <<'VERILOG'
module mac(
  input wire clk,
  input wire rst,
  input wire [15:0] a,
  input wire [15:0] b,
  output wire [35:0] sum
);
  reg [15:0] a_q, b_q;
  reg [35:0] total;
  always @(posedge clk) begin
    a_q <= a;
    b_q <= b;
    total <= rst ? 36'd0 : total + a_q * b_q;
  end
  assign sum = total;
endmodule
VERILOG
SSS_TOOL_CACHE=off "$source_dir/.venv/bin/python" - "$work" "$source_dir" <<'PY'
import filecmp, json, os, sys
work, source_dir = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(source_dir, "scripts"))
from flow import synthesis

verilog = os.path.join(work, "mac.v")
result = synthesis.ecp5_place_and_route(verilog, "mac", os.path.join(work, "ecp5", "mac"), seeds=(1, 2, 3), router="router2")
routes = result["seeds"]
assert [r["seed"] for r in routes] == [1, 2, 3] and all(r["routed"] for r in routes), routes
assert result["fmax_mhz"] == max(r["fmax_mhz"] for r in routes), result
best = next(r for r in routes if r["seed"] == result["seed"])
assert best["fmax_mhz"] == result["fmax_mhz"], (best, result)
folder = os.path.join(work, "ecp5", "mac")
assert filecmp.cmp(os.path.join(folder, "nextpnr.log"), os.path.join(folder, "nextpnr_seed_%d.log" % result["seed"]), shallow=False)
report = json.load(open(os.path.join(folder, "nextpnr_report.json")))
assert synthesis.clock_fmax(report) == result["fmax_mhz"], report["fmax"]
assert result["mult18x18d"] >= 1 and result["critical_path"]["total_ns"] > 0, result

try:
    synthesis.ecp5_place_and_route(verilog, "mac", os.path.join(work, "ecp5", "mac_stopped"), seeds=(1, 2), route_timeout_s=0.01)
    sys.exit("check_route_seeds: routes stopped after 0.01 s were taken as routed")
except RuntimeError as error:
    assert "routed none of seeds [1, 2]" in str(error) and "stopped after 0.01 s" in str(error), error
try:
    synthesis.ecp5_place_and_route(verilog, "mac", os.path.join(work, "ecp5", "mac_twice"), seeds=(2, 2))
    sys.exit("check_route_seeds: a repeated seed was accepted")
except ValueError as error:
    assert "distinct positive integers" in str(error), error
print("check_route_seeds: seeds %s, kept seed %d at %.1f MHz; a stopped route and a repeated seed refused"
      % (", ".join("%d: %.1f MHz" % (r["seed"], r["fmax_mhz"]) for r in routes), result["seed"], result["fmax_mhz"]))
PY
