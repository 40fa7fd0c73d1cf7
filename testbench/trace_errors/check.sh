#!/usr/bin/env bash
# Compiles each file in this folder and expects it to be refused with the compiler naming the
# construct (the deleted conversion of a traced comparison to bool).
set -u
compiler="$1"; source_dir="$2"
status=0
for file in "$(dirname "$0")"/*.cpp; do
  log=$("$compiler" -std=c++20 -fsyntax-only -I"$source_dir" "$file" 2>&1)
  if [ $? -eq 0 ]; then
    echo "FAIL: $file compiled"; status=1
  elif ! grep -q "TracedBool::operator bool" <<<"$log"; then
    echo "FAIL: $file was refused for another reason:"; echo "$log" | head -5; status=1
  else
    echo "ok: $file refused: $(grep -m1 'error' <<<"$log")"
  fi
done
exit $status
