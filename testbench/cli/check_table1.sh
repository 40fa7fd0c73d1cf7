#!/usr/bin/env bash
# `sss bench --table1`: the paper's Table 1 rows beside its published figures, with counts that
# must agree for reasons of their own: every row samples the same mesh the same way (one STL
# size), the ASL of the lights 1..N is the union of the samples each lights (threshold 0), so it
# grows with N, and the row without the table has the ASL of the row with it. A further mesh,
# given by path, gets a row. Bad input is refused with exit status 2 and no table written.
# usage: check_table1.sh SSS BUNNY_PLY   (exit 77, a CTest skip, when the bunny is absent)
set -euo pipefail
sss="$1" bunny="$2"
if [ ! -f "$bunny" ]; then echo "check_table1: skipped: the Stanford bunny ($bunny) is not on this machine"; exit 77; fi
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
# An octahedron, the further mesh.
cat > "$out/octahedron.obj" <<'OBJ'
v 1 0 0
v -1 0 0
v 0 1 0
v 0 -1 0
v 0 0 1
v 0 0 -1
f 1 3 5
f 3 2 5
f 2 4 5
f 4 1 5
f 3 1 6
f 2 3 6
f 4 2 6
f 1 4 6
OBJ
"$sss" bench --table1 --mesh "$bunny" --more-meshes "$out/octahedron.obj" --width 64 --height 64 --out "$out/t" > "$out/stdout"
grep -q "47.525 s" "$out/stdout" || { echo "the paper's figures are not printed"; cat "$out/stdout"; exit 1; }
/usr/bin/python3 - "$out/t/table1.json" <<'PY'
import json, sys
rows = json.load(open(sys.argv[1]))["table1"]["rows"]
labels = [r["row"] for r in rows]
assert labels[:5] == ["without SSS", "with SSS", "with SSS, without the Rd table", "2 lights", "3 lights"], labels
assert len(rows) == 6 and rows[5]["mesh"].endswith("octahedron.obj") and rows[5]["vertices"] == 6, rows[5]
paper = [r["paper"]["seconds"] for r in rows[:5]]
assert paper == [3.497, 6.775, 47.525, 10.427, 12.330], paper
bunny = rows[:5]
assert all(r["vertices"] == 35947 for r in bunny), [r["vertices"] for r in bunny]
assert bunny[0]["stl"] == 0 and bunny[0]["asl"] == 0 and "hardware" not in bunny[0]
stl = {r["stl"] for r in bunny[1:]}
assert len(stl) == 1 and 0 < stl.pop() <= 2048, [r["stl"] for r in bunny]
assert bunny[2]["asl"] == bunny[1]["asl"] and "hardware" not in bunny[2], bunny[2]
assert 0 < bunny[1]["asl"] <= bunny[3]["asl"] <= bunny[4]["asl"], [r["asl"] for r in bunny]
for r in rows:
    assert r["peak_resident_mib"] > 0 and r["float_frame_ms"] > 0, r
    if "hardware" in r:
        h = r["hardware"]
        assert abs(h["frame_ms"] - h["cycles"] / (1e3 * h["clock_mhz"])) <= 1e-9 * h["frame_ms"], h
        # Pass 2 alone issues every ASL entry to every pixel over the lanes.
        assert h["cycles"] >= r["asl"] * r["visible_pixels"] / h["lanes"], h
PY
# Bad input: exit status 2, the input named, nothing written.
for bad in "--more-meshes $out/missing.obj" "--clock-mhz 0" "--mesh $out/missing.ply"; do
  rm -rf "$out/bad"
  set +e
  # shellcheck disable=SC2086
  "$sss" bench --table1 --mesh "$bunny" $bad --width 16 --height 16 --out "$out/bad" 2> "$out/err"
  status=$?
  set -e
  [ "$status" -eq 2 ] || { echo "$bad: exit status $status, expected 2"; cat "$out/err"; exit 1; }
  grep -q -e "missing" -e "clock-mhz" "$out/err" || { echo "$bad: the message does not name the input"; cat "$out/err"; exit 1; }
  [ ! -e "$out/bad/table1.json" ] || { echo "$bad: table1.json written"; exit 1; }
done
# An option of --table1 without it is refused, not ignored.
set +e
"$sss" bench --clock-mhz 100 --out "$out/bad" 2> "$out/err"
status=$?
set -e
[ "$status" -eq 2 ] && grep -q -- "--clock-mhz belongs to --table1" "$out/err" && [ ! -e "$out/bad" ] ||
  { echo "--clock-mhz without --table1: exit $status, or a folder written"; cat "$out/err"; exit 1; }
echo "check_table1: all checks passed"
