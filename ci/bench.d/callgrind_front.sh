#!/bin/bash
# ci/bench.d/callgrind_front.sh — instructions per frame (callgrind) of the vision front end vs OpenCV StereoBM.
# Each workload runs twice (1 and 4 frames); the difference / 3 removes start-up and scene synthesis.
# usage: ci/bench.d/callgrind_front.sh [BUILD_DIR]   (prints SKIP and exits 0 when valgrind or the binary is missing)
set -u
BUILD_DIR=${1:-${HC_BUILD_DIR:-build}}
BIN=$BUILD_DIR/tests/bench/hc_bench_stereo
command -v valgrind >/dev/null || { echo "SKIP: valgrind not installed"; exit 0; }
[ -x "$BIN" ] || { echo "SKIP: $BIN not built"; exit 0; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
irefs() {  # mode size reps
  valgrind --tool=callgrind --callgrind-out-file="$tmp/cg" "$BIN" --only "$1" --size "$2" --reps "$3" >/dev/null 2>"$tmp/log" || return 1
  sed -n 's/.*I *refs: *//p' "$tmp/log" | tr -d ,
}
echo "## callgrind instructions per frame (one thread)"
for size in 640x480 320x240; do
  for mode in bm full masked front; do
    a=$(irefs $mode $size 1) && b=$(irefs $mode $size 4) || { echo "$mode $size: callgrind failed"; continue; }
    printf "%-8s %-7s %14d instructions/frame\n" "$size" "$mode" $(( (b - a) / 3 ))
  done
done
