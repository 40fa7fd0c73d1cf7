#!/usr/bin/env bash
# The worker pool (host/support/parallel.cpp: parallel_for and its background loops) under
# ThreadSanitizer: its tests (testbench/csim/test_parallel.cpp) built with clang and
# -fsanitize=thread, which cannot share a build with AddressSanitizer, and run. Exits non-zero on
# a data race or a failed test.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p build-sanitize
clang++ -std=c++20 -O1 -g -fsanitize=thread -I. testbench/csim/catch_main.cpp testbench/csim/test_parallel.cpp \
  host/support/parallel.cpp -o build-sanitize/parallel_tsan_tests -lpthread
TSAN_OPTIONS="halt_on_error=1" build-sanitize/parallel_tsan_tests
