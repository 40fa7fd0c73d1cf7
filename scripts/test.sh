#!/usr/bin/env bash
# Sets up and builds (scripts/setup.sh), then runs the whole test suite under CTest; then the
# C-simulation's tests again under AddressSanitizer and UndefinedBehaviorSanitizer (clang, preset
# "sanitize"), the worker pool's under ThreadSanitizer (scripts/tsan.sh) and a short fuzzing run
# of every parser (scripts/fuzz.sh; README "Reliability").
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
ctest --test-dir build --output-on-failure -j "$(nproc)"
[ -f build-sanitize/build.ninja ] || cmake --preset sanitize >/dev/null
cmake --build build-sanitize -j "$(nproc)" --target csim_tests
ctest --preset sanitize
bash scripts/tsan.sh
bash scripts/fuzz.sh 20
