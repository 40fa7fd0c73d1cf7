#!/usr/bin/env bash
# Fuzzes the parsers of untrusted bytes with libFuzzer under AddressSanitizer and
# UndefinedBehaviorSanitizer (clang, CMake preset "sanitize"; testbench/fuzz/):
#   mesh (PLY ascii / binary, OBJ), scene (scene JSON), profile (precision profile JSON),
#   vector_manifest (vector set manifest and stream files).
# Each target first replays its kept regression inputs (testbench/fuzz/regressions/TARGET, every
# crash found so far), then fuzzes for SECONDS from its seeds (testbench/fuzz/seeds/TARGET) and
# the corpus it grew in earlier runs (build-sanitize/fuzz/corpus/TARGET). A crash, a sanitizer
# report, a leak, a timeout (10 s an input) or more than 2 GiB of memory fails the run; the
# input is left in build-sanitize/fuzz/artifacts/.
#
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET (default 60)] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(mesh scene profile vector_manifest)
case "$seconds" in ''|*[!0-9]*) echo "fuzz.sh: SECONDS '$seconds' is not a whole number" >&2; exit 2;; esac
for t in "${targets[@]}"; do
  [ -d "testbench/fuzz/seeds/$t" ] || { echo "fuzz.sh: unknown target '$t' (known: mesh scene profile vector_manifest)" >&2; exit 2; }
done

[ -f build-sanitize/build.ninja ] || cmake --preset sanitize >/dev/null
mkdir -p build-sanitize/fuzz/artifacts
cmake --build build-sanitize -j "$(nproc)" --target $(printf 'fuzz_%s ' "${targets[@]}") >build-sanitize/fuzz/build.log 2>&1 \
  || { echo "fuzz.sh: the fuzz targets do not build:" >&2; tail -30 build-sanitize/fuzz/build.log >&2; exit 1; }
summary=()
for t in "${targets[@]}"; do
  binary="build-sanitize/bin/fuzz_$t"
  corpus="build-sanitize/fuzz/corpus/$t"
  log="build-sanitize/fuzz/$t.log"
  mkdir -p "$corpus"
  if [ -d "testbench/fuzz/regressions/$t" ] && [ -n "$(ls -A "testbench/fuzz/regressions/$t")" ]; then
    "$binary" -timeout=10 -rss_limit_mb=2048 testbench/fuzz/regressions/"$t"/* >"$log.regressions" 2>&1 \
      || { echo "fuzz.sh: $t: a kept regression input fails again (see $log.regressions)" >&2; tail -30 "$log.regressions" >&2; exit 1; }
  fi
  echo "fuzz.sh: $t for $seconds s"
  if ! "$binary" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
       -artifact_prefix=build-sanitize/fuzz/artifacts/"$t"- "$corpus" "testbench/fuzz/seeds/$t" >"$log" 2>&1; then
    echo "fuzz.sh: $t: libFuzzer found a failing input (see $log):" >&2
    grep -E "ERROR|SUMMARY|Test unit written" "$log" >&2 || tail -30 "$log" >&2
    exit 1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  summary+=("$t: $runs inputs in $seconds s, corpus $(ls "$corpus" | wc -l) files, no failure")
done
printf 'fuzz.sh: %s\n' "${summary[@]}"
