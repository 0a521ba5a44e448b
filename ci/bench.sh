#!/usr/bin/env bash
# ci/bench.sh BUILD_DIR — runs every benchmark binary (tests/bench/bench_*.cpp) and script (ci/bench.d/*.sh).
# Figures are ratios against peers measured in the same run, never absolute pass/fail timings.
set -u
build=${1:-build}
status=0
found=0
for b in "$build"/tests/bench/hc_bench_*; do
  [ -x "$b" ] || continue
  found=1
  echo "== $(basename "$b")"
  "$b" || status=1
done
for b in ci/bench.d/*.sh; do
  [ -e "$b" ] || continue
  found=1
  echo "== $b"
  bash "$b" "$build" || status=1
done
[ $found -eq 1 ] || { echo "bench: no benchmarks built in $build"; status=1; }
exit $status
