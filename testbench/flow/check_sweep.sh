#!/usr/bin/env bash
# `sss sweep --quick`: every configuration has a result, the plots exist, the error falls as the
# Rd table and the STL grow (the paper's findings), and a second run resumes without rendering.
set -euo pipefail
sss="$1"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
"$sss" sweep --quick --out "$out" >/dev/null
second=$("$sss" sweep --quick --out "$out")
/usr/bin/python3 - "$out" "$second" <<'PY'
import json, os, sys
d, second = sys.argv[1], sys.argv[2]
rows = json.load(open(os.path.join(d, "results.json")))["results"]
assert len(rows) >= 25, len(rows)
for plot in ["error_vs_table_size.png", "error_vs_stl_size.png", "error_vs_sampling.png", "error_vs_time.png",
             "table_size_strip.png"]:
    assert os.path.getsize(os.path.join(d, plot)) > 1000, plot
table = {r["table_size"]: r["sss_rel_rmse"] for r in rows
         if r.get("table_mapping") == "r" and not r.get("interpolate") and r["mode"] == "float"}
assert table[16] > table[128] > table[1024] > table[4096], table
stl = {r["stl_size"]: r["sss_rel_rmse"] for r in rows if "stl_size" in r}
assert stl[64] > stl[256] > stl[2048], stl
assert {r["sampling"] for r in rows if "sampling" in r} == {"linear", "grid"}, rows
# The structured-error metrics: percentiles ordered, FLIP within [0, 1] and worse for the far worse
# sampling (linear: every k-th vertex in file order).
for r in rows:
    assert 0 <= r["sss_rel_p50"] <= r["sss_rel_p99"] <= r["sss_rel_max"], r
    assert 0 <= r["beauty_flip"] <= 1, r
sampling = {r["sampling"]: r for r in rows if "sampling" in r}
assert sampling["linear"]["beauty_flip"] > sampling["grid"]["beauty_flip"], sampling
assert second.count("(cached)") == len(rows), "the second run rendered again"
print("check_sweep: all checks passed")
PY
