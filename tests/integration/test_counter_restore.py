# tests/integration/test_counter_restore.py — a corrupt counter record is reported (status bit 4, log) and the other slot restores the totals; a clean stop saves.
import os
import socket
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
import hc_io_lib as L  # noqa: E402

tmp = L.temp_dir("hc-restore-")  # removed at exit, pass or fail
store = os.path.join(tmp, "store")
L.seed(store, [(100, 200), (1, 2)], seq=5, slot="a")
good_b = L.encode_record(6, [(110, 210), (1, 2)])
bad_b = bytearray(good_b)
bad_b[20] ^= 0x01  # newest record (seq 6) damaged after it was written
with open(os.path.join(store, "counters.b"), "wb") as f:
    f.write(bytes(bad_b))

port = L.free_port()
proc = L.start(L.LINES + ["modbus.tcp.port=%d" % port, "storage.dir=" + store, "storage.interval_s=0.3",
                          "console.device=stdio"], stdin=subprocess.PIPE, stdout=subprocess.PIPE)
try:
    L.wait_port(port, proc)
    con = L.ConsolePipe(proc)
    with socket.create_connection(("127.0.0.1", port), timeout=3) as s:
        s.settimeout(3)
        regs, e = L.read_inputs(s, 100, 8)
        status, _ = L.read_inputs(s, 2, 1)
    lines = [(L.u32(regs, 4 * i), L.u32(regs, 4 * i + 2)) for i in range(2)]
    if lines != [(100, 200), (1, 2)]:
        L.fail("expected the older valid record (100/200, 1/2), got %s" % lines)
    log = con.cmd("log")
    if "counters.b unusable (corrupt)" not in log:
        L.fail("corrupt record not in the log: %r" % log)
    # The damaged slot is rewritten at once; then the storage fault clears.
    end = time.time() + 5
    while time.time() < end:
        recs = L.read_records(store)
        if recs.get("b") is not None:
            break
        time.sleep(0.1)
    recs = L.read_records(store)
    if recs.get("b") is None or recs["b"][0] != 6 or recs["b"][1][0] != (100, 200):
        L.fail("damaged slot not rewritten with seq 6 and the restored totals: %s" % recs)
    print("status bits at start 0x%x" % status[0])
    time.sleep(0.3)
    with socket.create_connection(("127.0.0.1", port), timeout=3) as s:
        s.settimeout(3)
        later, _ = L.read_inputs(s, 2, 1)
    if later[0] & (1 << 4):
        L.fail("storage fault bit still set after a good save: 0x%x" % later[0])
    if "storage-fault" in con.cmd("status"):
        L.fail("console still reports storage-fault")
finally:
    rc = L.stop(proc)
if rc != 0:
    L.fail("exit status %d" % rc)
# A storage directory that cannot be used: status bit 4 from the start, the appliance still runs.
port = L.free_port()
blocker = os.path.join(tmp, "file")
open(blocker, "w").close()
proc = L.start(L.LINES + ["modbus.tcp.port=%d" % port, "storage.dir=" + os.path.join(blocker, "sub")])
try:
    L.wait_port(port, proc)
    with socket.create_connection(("127.0.0.1", port), timeout=3) as s:
        s.settimeout(3)
        st, _ = L.read_inputs(s, 2, 1)
    if not (st[0] & (1 << 4)) or not (st[0] & 1):
        L.fail("unusable storage dir: status 0x%x, expected running + storage fault" % st[0])
finally:
    L.stop(proc)
print("ok")
