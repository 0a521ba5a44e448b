#!/usr/bin/env bash
# ci/bench.sh BUILD_DIR — runs every benchmark; figures are ratios against peers measured in the same run.
set -u
build=${1:-build}
status=0
if [ -x "$build/tests/bench/hc_bench" ]; then
  "$build/tests/bench/hc_bench" || status=1
else
  echo "bench: $build/tests/bench/hc_bench not built (needs OpenCV calib3d/video)"; status=1
fi
for b in ci/bench.d/*.sh; do
  [ -e "$b" ] || continue
  echo "== $b"; bash "$b" "$build" || status=1
done
exit $status
