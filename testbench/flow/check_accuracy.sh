#!/usr/bin/env bash
# `sss accuracy` at a small size: the reference within 0.5 % of the lit slab's closed form on every
# mesh, and on the slab sampled 4x coarser than marble's mean free path the closed form sees the
# dots of point samples (more than 50 % off) and their absence with the footprint (under 5 %).
set -euo pipefail
sss="$1"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
"$sss" accuracy --width 32 --out "$out/accuracy" >/dev/null 2>&1  # a folder that does not exist yet
/usr/bin/python3 - "$out/accuracy" <<'PY'
import json, os, sys
d = sys.argv[1]
assert os.path.getsize(os.path.join(d, "accuracy.md")) > 1000
r = json.load(open(os.path.join(d, "accuracy.json")))
assert len(r["slab_reference"]) == 6, r["slab_reference"]
for s in r["slab_reference"]:
    assert s["pixels"] > 100 and s["max_rel_deviation"] < 0.005, s
rows = {(f["scene"], f["variant"]): f for f in r["float"]}
grid = "marble slab, grid mesh at 4x the mean free path"
assert rows[(grid, "point, as picked")]["closed_form_max_rel_deviation"] > 0.5, rows[(grid, "point, as picked")]
assert rows[(grid, "footprint, relaxed (default)")]["closed_form_max_rel_deviation"] < 0.05
assert rows[(grid, "footprint, relaxed (default)")]["footprint_sigma_mm"] > 0
print("check_accuracy: all checks passed")
PY
