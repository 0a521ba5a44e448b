# tests/integration/test_modbus_rtu.py — mbpoll reads the map over Modbus RTU through a socat pty pair; values agree with TCP; other unit ids are ignored.
import os
import shutil
import socket
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
import hc_io_lib as L  # noqa: E402

for tool in ("socat", "mbpoll"):
    if not shutil.which(tool):
        L.skip(tool + " is not installed")

tmp = L.temp_dir("hc-mbrtu-")  # removed at exit, pass or fail
a, b = os.path.join(tmp, "ttyA"), os.path.join(tmp, "ttyB")
# L.spawn and L.start: socat and headcount are killed at exit if still running, whichever way the
# test ends (L.fail, an exception, L.stop failing in the finally below).
socat = L.spawn(["socat", "pty,raw,echo=0,link=" + a, "pty,raw,echo=0,link=" + b],
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
end = time.time() + 5
while not (os.path.exists(a) and os.path.exists(b)) and time.time() < end:
    time.sleep(0.05)
if not os.path.exists(b):
    L.fail("socat did not create the pty pair")

store = os.path.join(tmp, "store")
L.seed(store, [(4242, 17), (3, 70001)])
port = L.free_port()
proc = L.start(L.LINES + ["modbus.tcp.port=%d" % port, "storage.dir=" + store, "modbus.rtu.device=" + a,
                          "modbus.rtu.baud=19200", "modbus.rtu.parity=even", "modbus.unit_id=7"])
try:
    L.wait_port(port, proc)
    time.sleep(0.3)
    base = ["-m", "rtu", "-b", "19200", "-P", "even", "-s", "1", "-t", "3", "-o", "1"]
    rc, v, text = L.mbpoll(base + ["-a", "7", "-r", "1", "-c", "11", b])
    if rc != 0 or len(v) != 11:
        L.fail("mbpoll RTU header read: rc %d\n%s" % (rc, text))
    if v[1] != 1 or not (v[3] & 1) or v[10] != 2:
        L.fail("RTU header registers wrong: %s" % v)
    rc, v, text = L.mbpoll(base + ["-a", "7", "-r", "101", "-c", "8", b])
    if rc != 0:
        L.fail("mbpoll RTU line read failed\n" + text)
    rtu_lines = [((v[101 + 4 * i] << 16) | v[102 + 4 * i], (v[103 + 4 * i] << 16) | v[104 + 4 * i]) for i in range(2)]
    with socket.create_connection(("127.0.0.1", port)) as s:
        s.settimeout(3)
        regs, e = L.read_inputs(s, 100, 8)
    tcp_lines = [(L.u32(regs, 4 * i), L.u32(regs, 4 * i + 2)) for i in range(2)]
    print("rtu", rtu_lines, "tcp", tcp_lines)
    if rtu_lines[0] != (4242, 17) or rtu_lines[1] != (3, 70001):
        L.fail("RTU does not serve the restored totals: %s" % rtu_lines)
    for i in range(2):
        if not (rtu_lines[i][0] <= tcp_lines[i][0] and rtu_lines[i][1] <= tcp_lines[i][1]):
            L.fail("RTU and TCP disagree: %s vs %s" % (rtu_lines, tcp_lines))
    # Exception over RTU: a range past the map.
    rc, v, text = L.mbpoll(base + ["-a", "7", "-r", "490", "-c", "10", b])
    if rc == 0 or "llegal data address" not in text:
        L.fail("RTU read past the map: expected an illegal data address exception\n" + text)
    # Another unit id is not answered (the request times out).
    rc, v, text = L.mbpoll(base + ["-a", "8", "-r", "1", "-c", "1", b])
    if rc == 0:
        L.fail("unit 8 was answered; only unit 7 is configured\n" + text)
    # And unit 7 still works after that.
    rc, v, text = L.mbpoll(base + ["-a", "7", "-r", "1", "-c", "1", b])
    if rc != 0 or v.get(1) != 1:
        L.fail("unit 7 not answered after a foreign request\n" + text)
    # A function code the server does not implement, carrying data (0x2B, read device id):
    # answered with exception 01 "illegal function", framed by the line silence.
    def crc16(data):
        crc = 0xFFFF
        for byte in data:
            crc ^= byte
            for _ in range(8):
                crc = (crc >> 1) ^ 0xA001 if crc & 1 else crc >> 1
        return bytes([crc & 0xFF, crc >> 8])
    req = bytes([7, 0x2B, 0x0E, 0x01, 0x00])
    fd = os.open(b, os.O_RDWR | os.O_NOCTTY)
    try:
        os.write(fd, req + crc16(req))
        got = b""
        end = time.time() + 2
        import select
        while len(got) < 5 and time.time() < end:
            r, _, _ = select.select([fd], [], [], 0.2)
            if r:
                got += os.read(fd, 64)
    finally:
        os.close(fd)
    want = bytes([7, 0x2B | 0x80, 0x01])
    if got[:3] != want or got[3:5] != crc16(want):
        L.fail("unknown function with data over RTU: expected exception 01, got %r" % got)
finally:
    try:
        rc = L.stop(proc)
    finally:
        socat.kill()
        socat.wait()
if rc != 0:
    L.fail("headcount exit status %d" % rc)
print("ok")
