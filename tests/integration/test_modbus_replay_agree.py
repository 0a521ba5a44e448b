# tests/integration/test_modbus_replay_agree.py — Modbus (and the console) report the same per-line totals as `headcount replay --counts` of the same scenario.
import json
import os
import socket
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
import hc_io_lib as L  # noqa: E402

FRAMES = int(os.environ.get("HC_AGREE_FRAMES", "60"))
SCENARIO = os.path.join(L.SRC, "board/host-sim/scenarios/sparse.ini")
if not os.path.exists(SCENARIO):
    L.skip("scenario %s not present" % SCENARIO)
tmp = L.temp_dir("hc-agree-")  # removed at exit, pass or fail
rep = os.path.join(tmp, "replay")
p = subprocess.run([L.HEADCOUNT, "sim", "--scenario", SCENARIO, "--out", rep, "--frames", str(FRAMES), "--no-truth"],
                   capture_output=True, text=True)
if p.returncode != 0:
    if "not part of this build" in p.stderr:
        L.skip("headcount sim is still a stub")
    L.fail("headcount sim failed: %s" % p.stderr)
p = subprocess.run([L.HEADCOUNT, "replay", rep, "--tracks", os.path.join(tmp, "t.csv"), "--counts",
                    os.path.join(tmp, "c.json")], capture_output=True, text=True)
if p.returncode != 0:
    if "not part of this build" in p.stderr:
        L.skip("headcount replay is still a stub")
    L.fail("headcount replay failed: %s" % p.stderr)
with open(os.path.join(tmp, "c.json")) as f:
    ref = json.load(f)
n = ref["frames"]
ref_lines = [(l["in"], l["out"]) for l in ref["lines"]]

# The appliance plays the same directory through its replay camera, paced at the scenario's rate;
# a client polls fast and keeps the totals published with frame counter == n (the end of pass 1).
port = L.free_port()
# The replay's site.conf carries the camera geometry, lines and zones: it is the site file here.
proc = L.spawn([L.HEADCOUNT, "run", "--board", os.path.join(L.SRC, "board/host-sim"), "--config",
                os.path.join(rep, "site.conf"), "--set", "status.enabled=false", "--set",
                "modbus.tcp.port=%d" % port, "--set", "storage.dir=" + os.path.join(tmp, "s"), "--set",
                "camera.driver=replay", "--set", "replay.dir=" + rep, "--set", "replay.realtime=true",
                "--set", "replay.loop=true", "--set", "console.device=stdio"],
               stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
try:
    try:
        L.wait_port(port, proc)
    except SystemExit:
        err = proc.stderr.read().decode(errors="replace") if proc.poll() is not None else ""
        print(err, file=sys.stderr)
        raise
    con = L.ConsolePipe(proc)
    found = None
    deadline = time.time() + n / 5.0 + 20
    with socket.create_connection(("127.0.0.1", port), timeout=3) as s:
        s.settimeout(3)
        while time.time() < deadline and found is None:
            regs, e = L.read_inputs(s, 0, 11)
            if e:
                L.fail("exception %d" % e)
            frames = L.u32(regs, 5)
            nlines = regs[9]
            if frames == n:
                lr, _ = L.read_inputs(s, 100, 4 * nlines)
                again, _ = L.read_inputs(s, 5, 2)
                if L.u32(again, 0) == n:  # still the same frame: a consistent pair
                    found = [(L.u32(lr, 4 * i), L.u32(lr, 4 * i + 2)) for i in range(nlines)]
            elif frames > n:
                L.fail("missed frame %d (now %d): polling too slow on this machine" % (n, frames))
            time.sleep(0.005)
    if found is None:
        L.fail("frame counter never reached %d" % n)
    counts = L.parse_counts(con.cmd("counts"))
finally:
    L.stop(proc)
print("replay --counts %s; Modbus at frame %d %s; console later %s" % (ref_lines, n, found, counts))
if found != ref_lines:
    L.fail("Modbus totals %s differ from headcount replay --counts %s" % (found, ref_lines))
names = [l["name"] for l in ref["lines"]]
for i, name in enumerate(names):
    if name not in counts or counts[name][0] < found[i][0] or counts[name][1] < found[i][1]:
        L.fail("console counts %s disagree with Modbus %s" % (counts, found))
if all(a == 0 and b == 0 for a, b in ref_lines):
    print("note: the scenario produced no crossings with this build's pipeline; the agreement is on zeros")
print("ok")
