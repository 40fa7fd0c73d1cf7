#!/usr/bin/env bash
# Waveforms and the mismatch report of the co-simulation benches:
# * `sss hls --trace nosuchunit` is refused before any work (exit status 2), naming the valid names;
# * `--trace top` leaves the whole top's runs as FST files, named in hls_report.json and .md;
# * the report's port maps agree with the vector sets' fields, its percentages with the parts'
#   published sizes, and with --no-ecp5 the frame model is there, at the XLS clock target,
#   labelled an estimate;
# * a unit's bench and the whole top's bench, run on a copy of a vector set whose expected
#   output was changed in one field of one record, report that record and field with its format
#   and both values (the changed one expected, the C-simulation's received) and leave an FST
#   window around the first mismatch.
set -euo pipefail
sss="$1"
source_dir="$(cd "$(dirname "$0")/../.." && pwd)"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

status=0
"$sss" hls --out "$out/refused" --trace nosuchunit 2> "$out/refused.txt" || status=$?
[ "$status" -eq 2 ] || { echo "check_cosim_mismatch: --trace nosuchunit: exit status $status, not 2 (bad input)"; exit 1; }
grep -q "nosuchunit" "$out/refused.txt" && grep -q "rd_rom_address" "$out/refused.txt" && grep -q "top" "$out/refused.txt" \
  || { echo "check_cosim_mismatch: the refusal does not name the input and the valid names:"; cat "$out/refused.txt"; exit 1; }
[ ! -e "$out/refused" ] || { echo "check_cosim_mismatch: the refused run wrote $out/refused"; exit 1; }

"$sss" hls --out "$out/flow" --vectors 20 --no-ecp5 --cosim-width 8 --trace top 2>&1 | grep -v "^WARNING"
"$source_dir/.venv/bin/python" - "$out/flow" "$source_dir/scripts" <<'PY'
import json, os, shutil, sys
d = sys.argv[1]
sys.path.insert(0, sys.argv[2])
from flow import benches, top, vectors

report = json.load(open(os.path.join(d, "hls_report.json")))
markdown = open(os.path.join(d, "hls_report.md")).read()

# --trace top: both runs of the top's bench as FST files (an FST file starts with its header
# block, type 0), named in both reports.
fst = ["cosim/top/sss_top_full_rate.fst", "cosim/top/sss_top_random_gaps_backpressure_reset.fst"]
assert sorted(report["waveforms"]) == sorted(fst), report["waveforms"]
for path in fst:
    data = open(os.path.join(d, path), "rb").read()
    assert len(data) > 1000 and data[0] == 0, (path, len(data))
    assert path in markdown, path

# Port maps: each unit's buses carry the fields of its vector set (written by the C++ side), in
# order, with contiguous bit ranges from the top bit down.
for name, unit_ports in report["ports"]["units"].items():
    manifest = vectors.read(os.path.join(d, "vectors", name)).manifest["streams"]
    for side, bus in (("in", unit_ports[2]), ("out", unit_ports[3])):
        expected = manifest[side]["fields"]
        assert bus["port"] == "%s_%s" % (name, side), bus["port"]
        assert [(f["name"], f["width"], f["frac"], f["signed"]) for f in bus["fields"]] == \
            [(f["name"], f["width"], f["frac"], f["signed"]) for f in expected], (name, side)
        assert bus["width"] == sum(f["width"] for f in expected)
        hi = bus["width"] - 1
        for f in bus["fields"]:
            assert (f["msb"], f["lsb"]) == (hi, hi - f["width"] + 1), (name, f)
            hi -= f["width"]
        assert hi == -1
frame_set = vectors.read(os.path.join(d, "vectors", "frame")).manifest["streams"]
top_ports = {p["port"]: p for p in report["ports"]["sss_top"]}
for port, stream in (("stl_in", "sampler_in"), ("pixel_in", "accumulator_in"), ("l_sss_out", "accumulator_out")):
    assert [f["name"] for f in top_ports[port]["fields"]] == [f["name"] for f in frame_set[stream]["fields"]], port
assert "### `sss_top`" in markdown and "### `sss_top_axis`" in markdown and "| `stl_in`" in markdown

# Percentages of the parts' published resources (XC7K325T: 203,800 LUT, 407,600 FF, 840 DSP48E1,
# 890 RAMB18).
xc7 = {"lut": 203800, "ff": 407600, "dsp": 840, "bram": 890}
t = report["top"]
for key, size in xc7.items():
    assert abs(t["resources_xc7_percent_of_XC7K325T"][key] - 100.0 * t["resources_xc7"][key] / size) < 0.01, key
assert "XC7K325T" in markdown

# --no-ecp5: the frame model at the XLS clock target (4000 ps: 250 MHz), labelled an estimate.
m = report["frame_model"]
assert m and m["clock_mhz"] == 250.0 and m["estimated"] == ["clock"] and "estimate" in m["clock_source"], m
assert "An estimate" in markdown

def corrupt(source, target, stream, record, field):
    """A copy of a vector set with one word of `stream` changed; returns (original, changed)."""
    shutil.copytree(source, target)
    path = os.path.join(target, stream + ".hex")
    lines = open(path).read().splitlines()
    words = lines[record].split()
    width = vectors.read(source).fields(stream)[field]["width"]
    original = int(words[field], 16)
    changed = original ^ (1 << (width - 1))  # the top bit: a difference no rounding hides
    words[field] = "%x" % changed
    lines[record] = " ".join(words)
    open(path, "w").write("\n".join(lines) + "\n")
    return original, changed

def check_report(result, stream_fields, record, field, original, changed, label):
    f = stream_fields[field]
    first = result["first_mismatch"]
    assert first and first["vector"] == record, (label, first)
    differing = [x for x in first["fields"] if x["differs"]]
    assert [x["name"] for x in differing] == [f["name"]], (label, differing)
    digits = (f["width"] + 3) // 4
    fmt = "%s%d.%d" % ("s" if f["signed"] else "u", f["width"] - f["frac"], f["frac"])
    x = differing[0]
    assert (x["format"], x["expected"], x["received"]) == (fmt, "0x%0*x" % (digits, changed), "0x%0*x" % (digits, original)), (label, x)
    value = lambda raw: (raw - (1 << f["width"]) if f["signed"] and raw >> (f["width"] - 1) else raw) / 2.0 ** f["frac"]
    assert abs(x["expected_value"] - value(changed)) < 1e-9 and abs(x["received_value"] - value(original)) < 1e-9, (label, x)
    # Every run (full rate, gaps/backpressure/reset, random initial values) replays the corrupted record once.
    assert len(result["runs"]) >= 4 and result["mismatches"] == len(result["runs"]), (label, result["mismatches"], result["runs"].keys())
    line = "%s %s: expected 0x%0*x" % (f["name"], fmt, digits, changed)
    for run_label, run in result["runs"].items():
        assert any(line in message for message in run["messages"]), (label, run_label, run["messages"])
        window = run["mismatch_waveform"]
        assert window["first_cycle"] <= run["first_mismatch"]["cycle"] <= window["last_cycle"], (label, window)
        data = open(os.path.join(d, window["fst"]), "rb").read()
        assert len(data) > 1000 and data[0] == 0, (label, window)
    print("check_cosim_mismatch: %s: %s" % (label, line))

# One unit: rd_rom_address's output record 10, its first field.
unit = "rd_rom_address"
bad = os.path.join(d, "bad_vectors", unit)
original, changed = corrupt(os.path.join(d, "vectors", unit), bad, "out", 10, 0)
result = benches.cosimulate(os.path.join(d, "verilog", unit + ".v"), unit, bad, os.path.join(d, "cosim", unit))
check_report(result, vectors.read(bad).fields("out"), 10, 0, original, changed, unit)

# The whole top: the frame's L_sss of pixel 3, its second field.
bad_frame = os.path.join(d, "bad_vectors", "frame")
original, changed = corrupt(os.path.join(d, "vectors", "frame"), bad_frame, "accumulator_out", 3, 1)
paths = [os.path.join(d, "verilog", "sss_top.v")] + top.SUPPORT_MODULES + [os.path.join(d, u["verilog"]) for u in report["units"].values()]
result = benches.top_cosimulation(os.path.join(d, "cosim", "top"), bad_frame, {"width": 8}, paths, {"LANES": report["lanes"]})
check_report(result, vectors.read(bad_frame).fields("accumulator_out"), 3, 1, original, changed, "sss_top")
print("check_cosim_mismatch: all checks passed")
PY
