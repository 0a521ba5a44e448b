# tests/integration/lib.sh — helpers for integration scripts: locate the binary, fail loudly, skip with 77.
set -u
HEADCOUNT=${HEADCOUNT:-$(cd "$(dirname "$0")/../.." && pwd)/build/headcount}
HC_SOURCE_DIR=${HC_SOURCE_DIR:-$(cd "$(dirname "$0")/../.." && pwd)}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
skip() { echo "SKIP: $*" >&2; exit 77; }
