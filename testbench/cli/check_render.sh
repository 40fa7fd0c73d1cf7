#!/usr/bin/env bash
# End-to-end check of `sss render`: the files and report fields README.md promises, the
# --compare cache, and refusals of bad input that leave no files behind.
set -euo pipefail
sss="$1"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

"$sss" render --width 48 --height 48 --out "$out/a" --compare >/dev/null 2>&1
for f in beauty.png beauty.exr sss.exr surface.png diff_beauty.png diff_sss.png report.json compare_reference/report.json; do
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
assert r["width"] == 48 and r["mode"] == "float"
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

# Bad input: non-zero exit, a message naming the input, no output folder.
expect_failure() {
  local pattern="$1"; shift
  if "$sss" "$@" --out "$out/bad" >"$out/log" 2>&1; then echo "accepted: $*"; exit 1; fi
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
expect_failure "unknown command" frobnicate
expect_failure "needs --mode fixed" render --dump-vectors "$out/x"
echo "check_render: all checks passed"
