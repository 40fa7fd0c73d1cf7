#!/usr/bin/env bash
# The AXI4-Stream wrapper and the FuseSoC core: `sss hls --axi-stream` co-simulates a frame through
# sss_top_axis (the same bench as sss_top: every L_sss bit for bit, tlast on the frame's last one
# only, no framing error, at full rate and under gaps, backpressure and a reset) and it takes as
# many cycles as sss_top (the wrapper adds none); its tdata are whole bytes holding the records;
# a tlast too early or too late raises framing_error, a reset clears it;
# DIR/sss_top.core passes `fusesoc core-info` and the Verilator lint target, which fails on a
# copy with a width warning injected, and sets up the Vivado (XC7K325T) and the trellis (ECP5)
# synthesis targets.
set -euo pipefail
sss="$1"
source_dir="$(cd "$(dirname "$0")/../.." && pwd)"
fusesoc="$source_dir/.venv/bin/fusesoc"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
"$sss" hls --out "$out/flow" --vectors 20 --no-ecp5 --cosim-width 8 --axi-stream 2>&1 | grep -v "^WARNING"
"$source_dir/.venv/bin/python" - "$out/flow" "$source_dir/scripts" <<'PY'
import json, os, re, sys
d = sys.argv[1]
sys.path.insert(0, sys.argv[2])
from flow import vectors
report = json.load(open(os.path.join(d, "hls_report.json")))
cosim = json.load(open(os.path.join(d, "cosim_report.json")))
wrapper = report["top"]["axi_stream"]
assert wrapper["lint"]["clean"], wrapper["lint"]
axi, plain = cosim["axi_stream"], cosim["top"]
frame = vectors.read(os.path.join(d, "vectors", "frame"))
assert axi["pixels"] == frame.manifest["streams"]["accumulator_out"]["records"] > 0, axi["pixels"]
for label, run in axi["runs"].items():
    assert run["mismatches"] == 0 and run["finished"] and run["tlast_errors"] == 0 and not run["framing_error"], (label, run)
assert axi["cycles"] == plain["cycles"], (axi["cycles"], plain["cycles"])
# tdata: whole bytes, at least the record.
verilog = open(os.path.join(d, wrapper["verilog"])).read()
for port, stream in (("s_axis_stl_tdata", "sampler_in"), ("s_axis_pixel_tdata", "accumulator_in"), ("m_axis_l_sss_tdata", "accumulator_out")):
    width = int(re.search(r"\[(\d+):0\] %s\b" % port, verilog).group(1)) + 1
    record = sum(f["width"] for f in frame.fields(stream))
    assert width % 8 == 0 and record <= width < record + 8, (port, width, record)
print("check_axi_stream: %d pixels through sss_top_axis in %d cycles, bit for bit, tlast on the last" % (axi["pixels"], axi["cycles"]))
PY

# The wrapper's framing check, with a wrong tlast (testbench/cosim/axi_framing_tb.sv).
widths="$("$source_dir/.venv/bin/python" - "$out/flow" <<'PY'
import json, os, sys
ports = {p["port"]: p["width"] for p in json.load(open(os.path.join(sys.argv[1], "hls_report.json")))["ports"]["sss_top_axis"]}
print("-GSTL_BITS=%d -GPIXEL_BITS=%d -GL_SSS_BITS=%d" % (ports["s_axis_stl_tdata"], ports["s_axis_pixel_tdata"], ports["m_axis_l_sss_tdata"]))
PY
)"
# shellcheck disable=SC2086
verilator --binary --timing -Wall -Wno-UNUSEDSIGNAL -j 2 --top-module axi_framing_tb $widths --Mdir "$out/framing" \
  "$source_dir/testbench/cosim/axi_framing_tb.sv" $(ls "$out"/flow/verilog/*.v | grep -v _harness.v) > "$out/framing.txt" 2>&1 \
  || { echo "check_axi_stream: the framing bench did not build"; tail "$out/framing.txt"; exit 1; }
"$out/framing/Vaxi_framing_tb" | tee "$out/framing_run.txt"
grep -q "axi_framing_tb: passed" "$out/framing_run.txt"

cd "$out"
"$fusesoc" --cores-root "$out/flow" core-info sss:hls:sss_top > core_info.txt
for target in default lint synth_xc7 synth_ecp5; do
  grep -q "^$target " core_info.txt || { echo "check_axi_stream: no target $target"; cat core_info.txt; exit 1; }
done
"$fusesoc" --cores-root "$out/flow" run --target lint sss:hls:sss_top > lint.txt 2>&1 \
  || { echo "check_axi_stream: the core's lint target failed"; cat lint.txt; exit 1; }
grep -q -- "--lint-only" build/sss_hls_sss_top_1.0.0/lint-verilator/Makefile
mkdir "$out/broken"
cp -r "$out/flow/verilog" "$out/flow/sss_top.core" "$out/broken/"
sed -i 's/^  wire rst = !aresetn;/  wire [1:0] rst = !aresetn;/' "$out/broken/verilog/sss_top_axis.v"
grep -q "wire \[1:0\] rst" "$out/broken/verilog/sss_top_axis.v"
if "$fusesoc" --cores-root "$out/broken" run --build-root "$out/broken_build" --target lint sss:hls:sss_top > broken.txt 2>&1; then
  echo "check_axi_stream: the lint target passed a width warning"; exit 1
fi
grep -q "WIDTH" broken.txt || { echo "check_axi_stream: the lint failed, but not on the width:"; tail broken.txt; exit 1; }
"$fusesoc" --cores-root "$out/flow" run --setup --target synth_xc7 sss:hls:sss_top > xc7.txt 2>&1
grep -q "set_property part xc7k325tffg900-2" build/sss_hls_sss_top_1.0.0/synth_xc7-vivado/sss_hls_sss_top_1.0.0.tcl
"$fusesoc" --cores-root "$out/flow" run --setup --target synth_ecp5 sss:hls:sss_top > ecp5.txt 2>&1
grep -q "nextpnr-ecp5 .*--85k --package CABGA381" build/sss_hls_sss_top_1.0.0/synth_ecp5-trellis/Makefile
echo "check_axi_stream: all checks passed"
