# tests/integration/test_config_doc.sh — docs/config.md lists exactly the keys the firmware accepts.
. "$(dirname "$0")/lib.sh"
bash "$HC_SOURCE_DIR/ci/gen_config_doc.sh" "$HEADCOUNT" --check || fail "docs/config.md is stale"
"$HEADCOUNT" keys | grep -q '^camera.driver' || fail "headcount keys lists no camera.driver"
