# tests/integration/test_run_lifecycle.sh — `headcount run` on host-sim: status at the camera rate, clean exit 0 on SIGTERM and SIGINT.
# Not a timing test: it waits (up to 30 s) for 45 frames, however loaded the machine is, and checks
# the reported rate is about the simulated camera's 30 fps or below it (a loaded machine may fall
# behind), never the hundreds of a loop that does not wait for the camera.
. "$(dirname "$0")/lib.sh"
cd "$HC_SOURCE_DIR"
for sig in TERM INT; do
  # storage.dir: the counters go in $TMP (removed on exit), not the board's storage.dir, shared by every run.
  "$HEADCOUNT" run --board board/host-sim --set "storage.dir=$TMP/store" 2>"$TMP/err" >"$TMP/out" </dev/null &
  pid=$!
  frame=0
  for _ in $(seq 1 300); do
    kill -0 $pid 2>/dev/null || { cat "$TMP/err"; fail "headcount run exited early"; }
    last=$(grep '^frame=' "$TMP/err" | tail -1)
    frame=$(printf '%s' "$last" | sed -nE 's/^frame=([0-9]+).*/\1/p')
    [ "${frame:-0}" -ge 45 ] && break
    sleep 0.1
  done
  [ "${frame:-0}" -ge 45 ] || fail "only ${frame:-0} frames in 30 s: $last"
  kill -$sig $pid
  wait $pid; rc=$?
  [ $rc -eq 0 ] || { tail -5 "$TMP/err"; fail "exit status $rc after SIG$sig, expected 0"; }
  lines=$(grep -c '^frame=' "$TMP/err")
  last=$(grep '^frame=' "$TMP/err" | tail -1)
  [ "$lines" -ge 30 ] || fail "only $lines status lines for $frame frames"
  fps=$(printf '%s' "$last" | sed -nE 's/.*fps=([0-9]+)\..*/\1/p')
  [ -n "$fps" ] || fail "no frame rate in status: $last"
  # The rate is measured over a short window (it reads 32-33 early on); flat out it would be hundreds.
  [ "$fps" -ge 1 ] && [ "$fps" -le 39 ] || fail "frame rate $fps: the camera paces at 30 fps: $last"
  printf '%s' "$last" | grep -q 'peak_rss_kb=[1-9]' || fail "no peak RSS in status: $last"
  printf '%s' "$last" | grep -q 'tracked=' || fail "no tracked count in status: $last"
  grep -q 'stopped' "$TMP/err" || fail "no clean-stop message"
done
echo "ok: status lines=$lines last: $last"
