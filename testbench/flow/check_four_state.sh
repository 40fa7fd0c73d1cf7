#!/usr/bin/env bash
# The 4-state reset check (scripts/flow/four_state.py) on two small hand-written streaming
# registers: one whose valid register is reset passes; the same with the reset left out of its
# valid register is caught (X on its output valid after reset).
set -euo pipefail
source_dir="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
module() {  # module NAME RESET_STATEMENT
  cat <<VERILOG
module $1(
  input wire clk,
  input wire rst,
  input wire [7:0] r_in,
  input wire r_in_vld,
  input wire r_out_rdy,
  output wire r_in_rdy,
  output wire [7:0] r_out,
  output wire r_out_vld
);
  reg [7:0] data;
  reg valid;
  assign r_in_rdy = !valid || r_out_rdy;
  assign r_out = data;
  assign r_out_vld = valid;
  always @(posedge clk) begin
    if (rst) begin
      $2
    end else if (r_in_rdy) begin
      valid <= r_in_vld;
      data <= r_in;
    end
  end
endmodule
VERILOG
}
module reset_register "valid <= 1'b0;" > "$work/reset_register.v"
module unreset_register "data <= 8'd0;" > "$work/unreset_register.v"
cd "$source_dir/scripts"
"$source_dir/.venv/bin/python" - "$work" <<'PY'
import os, sys
from flow import four_state
work = sys.argv[1]
good = four_state.check("reset_register", [os.path.join(work, "reset_register.v")], os.path.join(work, "good"))
assert good["clean"] and good["watched"] == ["r_in_rdy", "r_out_vld"], good
bad = four_state.check("unreset_register", [os.path.join(work, "unreset_register.v")], os.path.join(work, "bad"))
assert not bad["clean"] and any("r_out_vld" in m for m in bad["messages"]), bad
print("check_four_state: the reset register passes, the unreset one is caught:", bad["messages"][0])
PY
