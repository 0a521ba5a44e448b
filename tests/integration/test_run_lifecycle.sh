# tests/integration/test_run_lifecycle.sh — `headcount run` on host-sim: status at the camera rate, clean exit 0 on SIGTERM and SIGINT.
. "$(dirname "$0")/lib.sh"
cd "$HC_SOURCE_DIR"
for sig in TERM INT; do
  "$HEADCOUNT" run --board board/host-sim 2>"$TMP/err" >"$TMP/out" </dev/null &
  pid=$!
  sleep 3
  kill -0 $pid 2>/dev/null || { cat "$TMP/err"; fail "headcount run exited early"; }
  kill -$sig $pid
  wait $pid; rc=$?
  [ $rc -eq 0 ] || { tail -5 "$TMP/err"; fail "exit status $rc after SIG$sig, expected 0"; }
  lines=$(grep -c '^frame=' "$TMP/err")
  last=$(grep '^frame=' "$TMP/err" | tail -1)
  frame=$(printf '%s' "$last" | sed -E 's/^frame=([0-9]+).*/\1/')
  # 3 s at 30 fps: status lines at the camera rate, frames advancing.
  [ "$frame" -ge 45 ] || fail "only $frame frames in 3 s: $last"
  [ "$lines" -ge 30 ] || fail "only $lines status lines in 3 s"
  printf '%s' "$last" | grep -q 'fps=2[0-9]\.\|fps=3[0-9]\.' || fail "frame rate not near 30: $last"
  printf '%s' "$last" | grep -q 'peak_rss_kb=[1-9]' || fail "no peak RSS in status: $last"
  printf '%s' "$last" | grep -q 'tracked=' || fail "no tracked count in status: $last"
  grep -q 'stopped' "$TMP/err" || fail "no clean-stop message"
done
echo "ok: status lines=$lines last: $last"
