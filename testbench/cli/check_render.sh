#!/usr/bin/env bash
# End-to-end check of `sss render`: the files and report fields README.md promises, the
# --compare cache, and refusals of bad input that leave no files behind.
set -euo pipefail
sss="$1"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

"$sss" render --width 48 --height 48 --out "$out/a" --compare >/dev/null 2>&1
for f in beauty.png beauty.exr sss.png sss.exr surface.png diff_beauty.png diff_sss.png colour_bar_beauty.svg colour_bar_sss.svg \
         report.json report.md compare_reference/report.json; do
  [ -s "$out/a/$f" ] || { echo "missing $f"; exit 1; }
done
/usr/bin/python3 - "$out/a/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
for k in ["mode", "width", "height", "vertices", "faces", "stl_count", "asl_count", "visible_pixels", "time_ms"]:
    assert k in r, k
for k in ["load", "bvh", "pass1", "pass2", "shade", "total"]:
    assert k in r["time_ms"], k
c = r["compare"]
assert c["mode"] == "reference" and c["cached"] is False
for part in ["beauty", "sss"]:
    for k in ["rmse", "rel_rmse", "psnr_db", "max_abs"]:
        assert k in c[part], (part, k)
    for k in ["p50", "p99", "max", "values"]:
        assert k in c[part]["rel_error"], (part, k)
    assert c[part]["rel_error"]["p50"] <= c[part]["rel_error"]["p99"] <= c[part]["rel_error"]["max"]
assert r["width"] == 48 and r["mode"] == "float"
s = r["sampling"]["spacing"]
assert s["mean_mm"] > 0 and s["needed_mm"] > 0 and s["reached"] == (s["mean_mm"] <= s["needed_mm"])
assert r["rd_table"]["footprint"]["shape"] == "gaussian" and r["rd_table"]["footprint"]["sigma_mm"] >= 0
p = r["provenance"]
assert p["program"] == "sss" and p["version"] and p["commit"] and "--compare" in p["command_line"], p
PY
# report.md shows every image it names, and the numbers of report.json.
/usr/bin/python3 - "$out/a" <<'PY'
import json, os, re, sys
d = sys.argv[1]
page, r = open(os.path.join(d, "report.md")).read(), json.load(open(os.path.join(d, "report.json")))
images = re.findall(r"!\[[^]]*\]\(([^)]+)\)", page)
assert {"beauty.png", "compare_reference/beauty.png", "diff_beauty.png", "diff_sss.png", "colour_bar_sss.svg"} <= set(images), images
for image in images:
    assert os.path.getsize(os.path.join(d, image)) > 0, image
assert "%.4f" % r["compare"]["sss"]["rel_rmse"] in page and r["provenance"]["commit"] in page
PY
# The images carry the provenance as metadata.
grep -q "sss:commit" <<< "$(oiiotool --info -v "$out/a/beauty.exr")" || { echo "beauty.exr has no sss:commit attribute"; exit 1; }
# The reference reports its resolution and estimated error, and writes the error image.
[ -s "$out/a/compare_reference/sss_error.exr" ] || { echo "missing compare_reference/sss_error.exr"; exit 1; }
/usr/bin/python3 - "$out/a/compare_reference/report.json" <<'PY'
import json, sys
ref = json.load(open(sys.argv[1]))["reference"]
assert ref["tolerance"] == 0.01 and ref["patches"] > 0 and ref["pixels_at_refinement_cap"] == 0, ref
assert 0 <= ref["estimated_rel_error"]["p50"] <= ref["estimated_rel_error"]["max"], ref
PY
# sss compare: an image against itself has no error; against the reference, what render said.
"$sss" compare --test "$out/a/sss.exr" --reference "$out/a/sss.exr" --json "$out/self.json" >/dev/null
"$sss" compare --test "$out/a/sss.exr" --reference "$out/a/compare_reference/sss.exr" --json "$out/vs.json" \
  --diff "$out/vs.png" >/dev/null
[ -s "$out/vs.png" ] || { echo "sss compare wrote no --diff image"; exit 1; }
/usr/bin/python3 - "$out/self.json" "$out/vs.json" "$out/a/report.json" <<'PY'
import json, sys
same, vs, report = (json.load(open(p)) for p in sys.argv[1:])
assert same["rmse"] == 0 and same["rel_error"]["max"] == 0, same
assert abs(vs["rel_rmse"] - report["compare"]["sss"]["rel_rmse"]) <= 1e-9 * max(vs["rel_rmse"], 1e-30), (vs, report["compare"])
PY
# Fixed mode reports its profile and the saturation counts of every kernel.
"$sss" render --mode fixed --width 32 --height 32 --out "$out/f" >/dev/null 2>&1
/usr/bin/python3 - "$out/f/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["mode"] == "fixed" and r["profile"]["name"] == "default", r.get("profile")
for kernel in ["sampler", "compactor", "rd_rom", "accumulator"]:
    assert "total" in r["saturation"][kernel], kernel
PY
# Golden vectors: every stream named in the manifest, with the frame's record counts, one record
# a line, each field within its width.
"$sss" render --mode fixed --width 24 --height 24 --out "$out/g" --dump-vectors "$out/g/vectors" >/dev/null 2>&1
/usr/bin/python3 - "$out/g" <<'PY'
import json, os, sys
d = sys.argv[1]
r = json.load(open(os.path.join(d, "report.json")))
m = json.load(open(os.path.join(d, "vectors", "manifest.json")))
s = m["streams"]
assert s["sampler_in"]["records"] == r["stl_count"] == s["sampler_out"]["records"]
assert s["compactor_out"]["records"] == r["asl_count"]
assert s["accumulator_in"]["records"] == r["visible_pixels"] == s["accumulator_out"]["records"]
for name, stream in s.items():
    lines = open(os.path.join(d, "vectors", stream["file"])).read().split("\n")[:-1]
    assert len(lines) == stream["records"], name
    widths = [f["width"] for f in stream["fields"]]
    for line in lines:
        words = line.split()
        assert len(words) == len(widths), (name, line)
        assert all(int(w, 16) < (1 << width) for w, width in zip(words, widths)), (name, line)
PY
# The second run reuses the cached reference.
"$sss" render --width 48 --height 48 --out "$out/a" --compare >/dev/null 2>&1
/usr/bin/python3 -c "import json,sys; assert json.load(open(sys.argv[1]))['compare']['cached'] is True" "$out/a/report.json"

# The version; -h; --name=value.
# Each output captured whole before grep -q reads it: grep exits at its first match, and a program
# still writing into the closed pipe dies of SIGPIPE, which pipefail reports as a failure.
grep -q "^sss [0-9][0-9.]* (commit " <<< "$("$sss" --version)" || { echo "sss --version printed no version and commit"; exit 1; }
grep -q "^usage: sss render" <<< "$("$sss" render -h)" || { echo "sss render -h printed no usage"; exit 1; }
grep -q "^usage: sss cosim" <<< "$("$sss" cosim --help)" || { echo "sss cosim --help does not name cosim"; exit 1; }
status=0; "$sss" hls --out /etc/passwd/hls >"$out/log" 2>&1 || status=$?
[ "$status" -eq 2 ] && grep -q "cannot create or write the output folder" "$out/log" && ! grep -q "recording" "$out/log" \
  || { echo "sss hls with an unwritable --out (status $status):"; cat "$out/log"; exit 1; }
"$sss" render --width=16 --height=16 --out="$out/eq" >/dev/null 2>&1
/usr/bin/python3 -c "import json,sys; r=json.load(open(sys.argv[1])); assert (r['width'], r['height']) == (16, 16)" "$out/eq/report.json"
# An output folder that cannot be written is refused before the render starts.
status=0; "$sss" render --out /etc/passwd/out >"$out/log" 2>&1 || status=$?
[ "$status" -eq 2 ] || { echo "an output folder inside a file: exit status $status, not 2"; exit 1; }
grep -q "/etc/passwd/out: cannot create or write the output folder" "$out/log" || { echo "unwritable --out:"; cat "$out/log"; exit 1; }
if grep -q "rendering" "$out/log"; then echo "the unwritable --out was found only after rendering"; exit 1; fi

# Bad input: exit status 2, a message naming the input, no output folder.
expect_failure() {
  local pattern="$1"; shift
  local status=0
  "$sss" "$@" --out "$out/bad" >"$out/log" 2>&1 || status=$?
  [ "$status" -eq 2 ] || { echo "'$*' exited with $status, not 2 (bad input)"; cat "$out/log"; exit 1; }
  grep -q -- "$pattern" "$out/log" || { echo "message for '$*' lacks '$pattern':"; cat "$out/log"; exit 1; }
  [ ! -e "$out/bad" ] || { echo "'$*' left files behind"; exit 1; }
}
expect_failure "unknown option '--bogus'" render --bogus
expect_failure "nonexistent.json" render --scene /nonexistent.json
expect_failure "no_such.ply" render --mesh "$out/no_such.ply" --width 8 --height 8
expect_failure "unknown mode 'bogus'" render --mode bogus
expect_failure "no such precision profile" render --mode fixed --profile nonexistent_profile
expect_failure "needs an ASL of 4096" render --mode fixed --asl-size 4096
expect_failure "table_size" render --table-size 0
expect_failure "needs a value" render --width
expect_failure "takes no value" render --help=yes
expect_failure "unknown command" frobnicate
expect_failure "needs --mode fixed" render --dump-vectors "$out/x"
expect_failure "unknown sample footprint 'blob'" render --footprint blob
expect_failure "reference_tolerance" render --mode reference --reference-tolerance 0
expect_failure "relaxation_steps" render --relax 100
status=0; "$sss" compare --test "$out/missing.exr" --reference "$out/a/sss.exr" >"$out/log" 2>&1 || status=$?
[ "$status" -eq 2 ] || { echo "compare of a missing image: exit status $status, not 2"; exit 1; }
grep -q "missing.exr" "$out/log" || { echo "compare's message lacks the missing file:"; cat "$out/log"; exit 1; }
echo "check_render: all checks passed"
