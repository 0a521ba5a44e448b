# tests/integration/lib.sh — helpers for integration scripts: locate the binary, fail loudly, skip with 77.
set -u
HEADCOUNT=${HEADCOUNT:-$(cd "$(dirname "$0")/../.." && pwd)/build/headcount}
HC_SOURCE_DIR=${HC_SOURCE_DIR:-$(cd "$(dirname "$0")/../.." && pwd)}
TMP=$(mktemp -d)
# On exit, passed or failed (fail, skip, a plain exit, a `set -e` error, SIGTERM): kill the
# background jobs of this shell still running (a headcount started with &), reap them, then remove
# $TMP (after, so nothing writes into it then). The script's exit status is kept. Only running
# jobs: a pid the script already waited for may belong to another process by now. This is the
# one EXIT trap: a script needing more cleanup calls hc_cleanup from its own trap, not instead.
hc_cleanup() {
  local pid
  for pid in $(jobs -pr); do
    kill -KILL "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true  # "|| true": a killed job's status must not end a set -e trap
  done
  rm -rf "$TMP"
}
trap hc_cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
skip() { echo "SKIP: $*" >&2; exit 77; }
