# tests/integration/test_config_errors.sh — a bad config refuses to start with one clear file:line error.
. "$(dirname "$0")/lib.sh"
cd "$HC_SOURCE_DIR"
printf 'camera.fps = 30\ncamera.fsp = 30\n' > "$TMP/site.conf"
"$HEADCOUNT" run --board board/host-sim --config "$TMP/site.conf" 2>"$TMP/err" </dev/null
rc=$?
[ $rc -eq 1 ] || fail "unknown key: exit $rc, expected 1"
grep -q "site.conf:2: unknown key 'camera.fsp'" "$TMP/err" || { cat "$TMP/err"; fail "no file:line for unknown key"; }
grep -q "refusing to start" "$TMP/err" || fail "no refusal message"

printf 'camera.fps = fast\n' > "$TMP/site.conf"
"$HEADCOUNT" run --board board/host-sim --config "$TMP/site.conf" 2>"$TMP/err" </dev/null
[ $? -eq 1 ] || fail "malformed value accepted"
grep -q "site.conf:1: key 'camera.fps': expected 0 or a number 0.001..240, got 'fast'" "$TMP/err" || { cat "$TMP/err"; fail "bad message"; }

"$HEADCOUNT" run --board board/host-sim --set camera.width=99999 2>"$TMP/err" </dev/null
[ $? -eq 1 ] || fail "out-of-range --set accepted"
grep -q -- "--set: key 'camera.width': expected an integer 16..4096" "$TMP/err" || { cat "$TMP/err"; fail "bad --set message"; }

"$HEADCOUNT" run --board "$TMP/nonexistent" 2>"$TMP/err" </dev/null
[ $? -eq 1 ] || fail "missing board accepted"
grep -q "cannot open configuration file" "$TMP/err" || fail "no message for a missing board.conf"

"$HEADCOUNT" run --bogus 2>"$TMP/err" </dev/null
[ $? -eq 2 ] || fail "unknown option: expected usage error 2"
"$HEADCOUNT" run --help | grep -q -- "--board DIR" || fail "run --help"
echo ok
