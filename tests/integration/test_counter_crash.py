# tests/integration/test_counter_crash.py — SIGKILL at random moments (>= 50 trials): totals never decrease, records never corrupt, at most one persistence interval lost.
import os
import random
import signal
import socket
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
import hc_io_lib as L  # noqa: E402

TRIALS = int(os.environ.get("HC_CRASH_TRIALS", "50"))
INTERVAL_S = 0.1
BUDGET_S = float(os.environ.get("HC_CRASH_BUDGET_S", "75"))  # bounded in time whatever happens
CAMERA = os.environ.get("HC_CRASH_CAMERA", "")  # e.g. "sim" once the simulated scene counts people

tmp = L.temp_dir("hc-crash-")  # removed at exit, pass or fail
store = os.path.join(tmp, "store")
SEED = [(1000, 2000), (5, 6)]
L.seed(store, SEED, seq=1, slot="a")
rng = random.Random(int(os.environ.get("HC_CRASH_SEED", "20261213")))


def read_counts(port, timeout_s=3):
    with socket.create_connection(("127.0.0.1", port), timeout=timeout_s) as s:
        s.settimeout(timeout_s)
        regs, e = L.read_inputs(s, 100, 8)
    if e:
        L.fail("read 100..107 raised exception %d" % e)
    return [(L.u32(regs, 4 * i), L.u32(regs, 4 * i + 2)) for i in range(2)]


def ge(a, b):
    return all(x[0] >= y[0] and x[1] >= y[1] for x, y in zip(a, b))


safe_floor = SEED          # totals known to be persisted for longer than one interval
last_restored = SEED
t_start = time.time()
kinds = {"startup": 0, "running": 0, "persisted": 0}
grew = False
current = None


def cleanup():
    if current is not None and current.poll() is None:
        current.kill()
        current.wait()


import atexit  # noqa: E402
atexit.register(cleanup)  # L.fail() exits: never leave a headcount running
for trial in range(TRIALS):
    if time.time() - t_start > BUDGET_S:
        L.fail("crash test exceeded its %.0f s budget after %d trials" % (BUDGET_S, trial))
    port = L.free_port()
    sets = L.LINES + ["modbus.tcp.port=%d" % port, "storage.dir=" + store, "storage.interval_s=%g" % INTERVAL_S,
                      "camera.fps=30"]
    if CAMERA:
        sets.append("camera.driver=" + CAMERA)
    proc = current = L.start(sets)
    kind = rng.choice(["startup", "running", "persisted"])
    kinds[kind] += 1
    if kind == "startup":
        time.sleep(rng.uniform(0.0, 0.1))  # anywhere in init: config, restore, thread start
    else:
        L.wait_port(port, proc)
        now = read_counts(port)
        if not ge(now, last_restored) or not ge(now, safe_floor):
            L.fail("trial %d: totals went backwards: %s after restart, floor %s" % (trial, now, safe_floor))
        last_restored = now
        if kind == "persisted":
            # Read, then let more than one interval pass: what we read must survive the kill.
            seen = read_counts(port)
            time.sleep(INTERVAL_S + 0.1 + rng.uniform(0, 0.1))
            safe_floor = seen
        else:
            time.sleep(rng.uniform(0, 0.15))
        grew = grew or not ge(SEED, now)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    recs = L.read_records(store)
    if not recs or all(r is None for r in recs.values()):
        L.fail("trial %d: no valid counter record left after SIGKILL: %s" % (trial, os.listdir(store)))
    for slot, r in recs.items():
        if r is None:
            L.fail("trial %d: counter record %s corrupt after SIGKILL" % (trial, slot))
    newest = max(recs.values(), key=lambda r: r[0])
    if not ge(newest[1], safe_floor):
        L.fail("trial %d: persisted %s is below the floor %s (lost more than one interval)" % (trial, newest[1], safe_floor))
    leftovers = [f for f in os.listdir(store) if f.endswith(".tmp")]
    # A .tmp may be left by a kill mid-write; it must never be read as a record (checked by the next start).

# Final start: the restored totals are at least the last floor, and the status shows no storage fault.
port = L.free_port()
proc = L.start(L.LINES + ["modbus.tcp.port=%d" % port, "storage.dir=" + store])
try:
    L.wait_port(port, proc)
    final = read_counts(port)
    with socket.create_connection(("127.0.0.1", port), timeout=3) as s:
        s.settimeout(3)
        regs, e = L.read_inputs(s, 2, 1)
    if regs[0] & (1 << 4):
        L.fail("storage fault bit set after the crash series")
finally:
    L.stop(proc)
if not ge(final, safe_floor):
    L.fail("final restore %s below floor %s" % (final, safe_floor))
print("ok: %d SIGKILL trials in %.1f s (%s); final totals %s; counts grew during the run: %s" %
      (TRIALS, time.time() - t_start, kinds, final, grew))
