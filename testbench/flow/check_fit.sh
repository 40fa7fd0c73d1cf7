#!/usr/bin/env bash
# `sss fit` on one scene: the fitted profile meets the bound - recomputed here from the images of
# a separate `sss render` of the fitted scene and profile, with oiiotool rather than the project's
# metric code - and each of its xc7 resources is at most the generic profile's, one strictly
# fewer. For the default scene, bad input is refused with a message naming it, exit status 2
# and no output folder.
# usage: check_fit.sh SSS SCENE BOUND CACHE_DIR   (exit 77, a CTest skip, when the scene's mesh is absent)
set -euo pipefail
sss="$1" scene="$2" bound="$3" cache="$4"
size=96
if [[ "$scene" == *.json ]]; then
  mesh=$(/usr/bin/python3 -c 'import json, os, sys; s = json.load(open(sys.argv[1])); print(os.path.normpath(os.path.join(os.path.dirname(sys.argv[1]), s["mesh"])) if "mesh" in s else "")' "$scene")
  if [[ -n "$mesh" && ! -f "$mesh" ]]; then
    echo "check_fit: skipped: the mesh of $scene ($mesh) is not on this machine"
    exit 77
  fi
fi
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

if [[ "$scene" == default ]]; then
  refuse() {  # refuse EXPECTED_WORD ARGS...: exit status 2 (bad input), a message with the word, no folder
    local word="$1"; shift
    local status=0
    "$sss" fit --width 48 --height 48 --out "$out/bad" --no-resources "$@" 2>"$out/err" || status=$?
    [[ "$status" -eq 2 ]] || { echo "check_fit: '$*' exited with $status, not 2 (bad input)"; cat "$out/err"; exit 1; }
    grep -q -- "$word" "$out/err" || { echo "check_fit: message for '$*' does not name '$word':"; cat "$out/err"; exit 1; }
    [[ ! -e "$out/bad" ]] && ! ls "$out" | grep -q '^bad\.partial' || { echo "check_fit: '$*' left output behind"; exit 1; }
  }
  refuse "no_such_scene" --scene no_such_scene --max-error 0.01
  refuse "max-error" --max-error 0
  refuse "max-error" --max-error -1
  refuse "no_such_metric" --max-error 0.01 --metric no_such_metric
  refuse "float mode itself reaches" --max-error 0.00001
fi

"$sss" fit --scene "$scene" --max-error "$bound" --width $size --height $size --out "$out/fit" --design-cache "$cache"
# The fitted profile names itself, not the generic profile it started from.
/usr/bin/python3 -c 'import json, sys; name = json.load(open(sys.argv[1]))["name"]; assert name.endswith("_fitted"), name' "$out/fit/profile.json"
"$sss" render --scene "$out/fit/scene.json" --mode fixed --profile "$out/fit/profile.json" --width $size --height $size \
  --compare reference --out "$out/render" >/dev/null 2>&1
# Relative RMSE of the SSS term: RMS(fitted - reference) / RMS(reference), both from oiiotool.
# (oiiotool --diff exits non-zero whenever the images differ at all, so its status is ignored.)
rms() { { oiiotool "$@" --diff 2>&1 || true; } | sed -n 's/^ *RMS error = //p'; }
difference=$(rms "$out/render/sss.exr" "$out/render/compare_reference/sss.exr")
magnitude=$(rms "$out/render/compare_reference/sss.exr" --dup --mulc 0)
/usr/bin/python3 - "$out/fit/fit_report.json" "$bound" "$difference" "$magnitude" <<'PY'
import json, sys
report, bound, difference, magnitude = json.load(open(sys.argv[1])), float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
error = difference / magnitude
assert report["max_error"] == bound, report["max_error"]
assert report["measured_error"] <= bound, report["measured_error"]
assert error <= bound, "the render of the fitted profile misses the bound: %g > %g" % (error, bound)
assert abs(error - report["measured_error"]) <= 0.02 * error + 1e-9, (error, report["measured_error"])
fitted, generic = report["resources"]["fitted"], report["resources"]["generic"]
keys = ["lut", "ff", "dsp", "bram"]
assert all(fitted[k] <= generic[k] for k in keys), (fitted, generic)
assert any(fitted[k] < generic[k] for k in keys), (fitted, generic)
for k in keys:
    saving = 100.0 * (generic[k] - fitted[k]) / generic[k] if generic[k] else 0.0
    assert abs(report["saving_percent"][k] - saving) < 1e-6, k
print("check_fit: %s meets %g (measured %.4g, recomputed %.4g); LUT %d vs %d (%.1f %% saved)"
      % (report["scene"], bound, report["measured_error"], error, fitted["lut"], generic["lut"], report["saving_percent"]["lut"]))
PY
