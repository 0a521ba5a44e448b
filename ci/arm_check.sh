#!/usr/bin/env bash
# ci/arm_check.sh — builds tests/cross/pipeline_hash natively and for aarch64 (static, run under qemu) and diffs their per-frame output.
# The rpi4-bb2 profile sizes both builds; the firmware gets the CMake build's flags (-O2 -DNDEBUG
# -fno-exceptions -std=c++20). Outputs and logs go to ARM_CHECK_DIR (default /tmp/armchk).
# Exit status: 0 identical, 1 a difference, 2 a build or run failure.
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
OUT=${ARM_CHECK_DIR:-/tmp/armchk}
FRAMES=${ARM_CHECK_FRAMES:-150}
BOARD=rpi4-bb2
# scenario width height (0 = the scenario's seed)
CASES=("uturns.ini 320 240" "dense.ini 640 480")
JOBS=$(nproc 2>/dev/null || echo 2)
CCACHE=$(command -v ccache || true)  # as the CMake build does

need=()
command -v aarch64-linux-gnu-g++ >/dev/null || need+=(g++-aarch64-linux-gnu)
command -v qemu-aarch64 >/dev/null || need+=(qemu-user)
command -v g++ >/dev/null || need+=(g++)
[ -f /usr/include/eigen3/Eigen/Core ] || need+=(libeigen3-dev)
if [ ${#need[@]} -gt 0 ]; then
  echo "arm_check: installing ${need[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq || true
  $SUDO apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null || { echo "arm_check: FAIL (apt-get install)"; exit 2; }
fi

COMMON=(-std=c++20 -O2 -DNDEBUG -Wall -Wextra -Wno-missing-field-initializers
        -I"$ROOT/firmware/include" -I"$ROOT/board/$BOARD/include" -isystem /usr/include/eigen3)
FW_FLAGS=(-fno-exceptions)
# The simulator is the test's input generator, not the code under test: no FMA contraction there
# (GCC contracts by default in C++ and aarch64 has fmadd, x86-64 baseline has not), so both builds
# render the same pixels. Each line's in= hash proves it; the firmware keeps the CMake flags.
SIM_FLAGS=(-ffp-contract=off -I"$ROOT/drivers" -I"$ROOT/hal/include")
SOURCES=(firmware/src/*.cpp drivers/sim/*.cpp tests/cross/pipeline_hash.cpp)

# build NAME CXX LINKFLAGS...: compiles every source to $OUT/NAME/obj (JOBS at a time) and links $OUT/NAME/pipeline_hash.
build() {
  local name=$1 cxx=$2; shift 2
  local dir=$OUT/$name pids=() objs=() src obj flags rc=0
  mkdir -p "$dir/obj"
  for src in "${SOURCES[@]}"; do
    obj=$dir/obj/$(echo "$src" | tr / _).o
    objs+=("$obj")
    case "$src" in firmware/*) flags=("${FW_FLAGS[@]}") ;; *) flags=("${SIM_FLAGS[@]}") ;; esac
    $CCACHE "$cxx" "${COMMON[@]}" "${flags[@]}" -c "$src" -o "$obj" 2>>"$dir/build.log" &
    pids+=($!)
    if [ ${#pids[@]} -ge "$JOBS" ]; then wait "${pids[0]}" || rc=1; pids=("${pids[@]:1}"); fi
  done
  for p in "${pids[@]}"; do wait "$p" || rc=1; done
  [ $rc -eq 0 ] && "$cxx" "${objs[@]}" "$@" -o "$dir/pipeline_hash" 2>>"$dir/build.log" || rc=1
  if [ $rc -ne 0 ]; then echo "arm_check: FAIL: $name build ($cxx); see $dir/build.log"; tail -20 "$dir/build.log"; fi
  return $rc
}

rm -rf "$OUT/native" "$OUT/aarch64" "$OUT"/*.native.* "$OUT"/*.aarch64.*
mkdir -p "$OUT"
t0=$(date +%s)
echo "arm_check: building native (g++) and aarch64 (aarch64-linux-gnu-g++ -static), board profile $BOARD"
build native g++ || exit 2
build aarch64 aarch64-linux-gnu-g++ -static || exit 2
[ "$(od -An -tx1 -j18 -N2 "$OUT/aarch64/pipeline_hash" | tr -d ' ')" = b700 ] ||  # ELF e_machine 183 = EM_AARCH64
  { echo "arm_check: FAIL: $OUT/aarch64/pipeline_hash is not an aarch64 ELF"; exit 2; }
echo "arm_check: built in $(( $(date +%s) - t0 )) s"

# Every run at once: the aarch64 ones under qemu dominate (dense 640x480: ~1.5 s a frame).
pids=()
for c in "${CASES[@]}"; do
  read -r ini w h <<<"$c"
  tag=${ini%.ini}_${w}x${h}
  args=("board/host-sim/scenarios/$ini" "$w" "$h" "$FRAMES" 0)
  "$OUT/native/pipeline_hash" "${args[@]}" >"$OUT/$tag.native.txt" 2>"$OUT/$tag.native.err" &
  pids+=($!)
  ( s=$(date +%s); qemu-aarch64 "$OUT/aarch64/pipeline_hash" "${args[@]}" >"$OUT/$tag.aarch64.txt" 2>"$OUT/$tag.aarch64.err"
    rc=$?; echo "$(( $(date +%s) - s ))" >"$OUT/$tag.aarch64.secs"; exit $rc ) &
  pids+=($!)
done
rcs=()
for p in "${pids[@]}"; do wait "$p"; rcs+=($?); done

fail=0
i=0
for c in "${CASES[@]}"; do
  read -r ini w h <<<"$c"
  tag=${ini%.ini}_${w}x${h}
  n=$OUT/$tag.native.txt a=$OUT/$tag.aarch64.txt
  rn=${rcs[$i]} ra=${rcs[$((i + 1))]}
  i=$((i + 2))
  if [ "$rn" -ne 0 ] || [ "$ra" -ne 0 ]; then
    echo "arm_check: FAIL: $tag run (native rc=$rn, aarch64 rc=$ra)"; cat "$OUT/$tag.native.err" "$OUT/$tag.aarch64.err"
    fail=2; continue
  fi
  nframes=$(grep -c '^[0-9]' "$n")
  if [ "$nframes" -ne "$FRAMES" ]; then echo "arm_check: FAIL: $tag: $nframes of $FRAMES frames"; fail=2; continue; fi
  secs=$(cat "$OUT/$tag.aarch64.secs")
  if cmp -s "$n" "$a"; then
    echo "arm_check: $tag: $FRAMES frames identical (qemu ${secs} s); $(grep '^total' "$n" | tr '\n' ' ')"
    continue
  fi
  [ $fail -eq 0 ] && fail=1
  ndiff=$(paste -d'\t' "$n" "$a" | awk -F'\t' '$1 != $2' | wc -l)
  # The first differing line, field by field: in= is the simulator's input (not the firmware), then
  # disp= (stereo/subpixel), lab= (background/shadow), reg/meas (labeling/split), tracks (tracker).
  paste -d'\t' "$n" "$a" | awk -F'\t' -v tag="$tag" -v nd="$ndiff" '$1 != $2 {
      nn = split($1, x, " "); na = split($2, y, " "); f = ""
      for (k = 1; k <= (nn > na ? nn : na); ++k) if (x[k] != y[k]) { f = x[k] " vs " y[k]; break }
      printf "arm_check: %s: DIFFERENT in %d lines; first at frame %s, first differing field: %s\n", tag, nd, x[1], f
      if (x[2] != y[2]) print "arm_check:   the rendered input differs: a simulator (floating point) difference, not the firmware"
      exit }'
  diff "$n" "$a" | head -4 | cut -c1-400
done
echo "arm_check: total $(( $(date +%s) - t0 )) s; outputs in $OUT"
case $fail in
  0) echo "arm_check: PASS (${#CASES[@]} scenarios x $FRAMES frames bit-identical on x86-64 and aarch64)" ;;
  1) echo "arm_check: FAIL (x86-64 and aarch64 outputs differ)" ;;
  *) echo "arm_check: FAIL (build or run error)" ;;
esac
exit $fail
