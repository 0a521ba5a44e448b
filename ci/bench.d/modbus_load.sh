#!/usr/bin/env bash
# ci/bench.d/modbus_load.sh BUILD_DIR — the long Modbus load run: max TCP clients at 20 Hz for 60 s; prints the frame-rate drop.
set -u
build=${1:-build}
src=$(cd "$(dirname "$0")/../.." && pwd)
HEADCOUNT="$build/headcount" HC_SOURCE_DIR="$src" HC_LOAD_SECONDS=${HC_LOAD_SECONDS:-60} \
  /usr/bin/python3 "$src/tests/integration/test_modbus_load.py"
rc=$?
[ $rc -eq 77 ] && { echo "modbus_load: skipped (pymodbus missing)"; exit 0; }
exit $rc
