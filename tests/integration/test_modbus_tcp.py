# tests/integration/test_modbus_tcp.py — mbpoll and pymodbus read a running appliance over loopback TCP; values agree with the console; exceptions, unlock+reset, client limit, idle timeout.
import os
import socket
import struct
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
import hc_io_lib as L  # noqa: E402

try:
    from pymodbus.client import ModbusTcpClient
except ImportError:
    L.skip("pymodbus (Debian python3-pymodbus) is not installed for /usr/bin/python3")
import shutil  # noqa: E402

if not shutil.which("mbpoll"):
    L.skip("mbpoll is not installed")

tmp = L.temp_dir("hc-mbtcp-")  # removed at exit, pass or fail
store = os.path.join(tmp, "store")
L.seed(store, [(1234, 567), (70000, 9)])  # restored at start: known, non-zero counts to read back
port = L.free_port()
sets = L.LINES + ["modbus.tcp.port=%d" % port, "storage.dir=" + store, "storage.interval_s=0.2",
                  "modbus.tcp.max_clients=3", "modbus.tcp.idle_timeout_s=2", "modbus.unlock_code=4321",
                  "console.device=stdio", "console.pin=1234"]
proc = L.start(sets, stdin=subprocess.PIPE, stdout=subprocess.PIPE)
try:
    L.wait_port(port, proc)
    con = L.ConsolePipe(proc)
    time.sleep(0.3)

    # mbpoll: header registers (mbpoll references are 1-based: reference 1 = address 0).
    rc, v, text = L.mbpoll(["-m", "tcp", "-p", str(port), "-a", "1", "-t", "3", "-r", "1", "-c", "11", "127.0.0.1"])
    if rc != 0 or len(v) != 11:
        L.fail("mbpoll header read: rc %d\n%s" % (rc, text))
    if v[1] != 1:
        L.fail("map version %d, expected 1" % v[1])
    if not (v[3] & 1):
        L.fail("status register 0x%x: running bit not set" % v[3])
    if v[10] != 2:
        L.fail("register 9 (count lines) = %d, expected 2" % v[10])
    # mbpoll: line totals, 32-bit, high word first.
    rc, v, text = L.mbpoll(["-m", "tcp", "-p", str(port), "-t", "3", "-r", "101", "-c", "8", "127.0.0.1"])
    if rc != 0:
        L.fail("mbpoll line read failed\n" + text)
    mb_lines = [((v[101 + 4 * i] << 16) | v[102 + 4 * i], (v[103 + 4 * i] << 16) | v[104 + 4 * i]) for i in range(2)]

    # pymodbus: the same registers, and the console's `counts` at the same moment.
    c = ModbusTcpClient("127.0.0.1", port=port)
    if not c.connect():
        L.fail("pymodbus could not connect")
    rr = c.read_input_registers(100, 8, slave=1)
    if rr.isError():
        L.fail("pymodbus read 100..107: %s" % rr)
    r = rr.registers
    py_lines = [(L.u32(r, 4 * i), L.u32(r, 4 * i + 2)) for i in range(2)]
    counts = L.parse_counts(con.cmd("counts"))
    con_lines = [counts.get("door"), counts.get("hall")]
    print("mbpoll", mb_lines, "pymodbus", py_lines, "console", con_lines)
    if py_lines[0][0] < 1234 or py_lines[0][1] < 567 or py_lines[1][0] < 70000:
        L.fail("restored totals not served: %s" % py_lines)
    # Counts never decrease, so mbpoll (earlier) <= pymodbus <= console (later); with a still scene they are equal.
    for i in range(2):
        if not (mb_lines[i][0] <= py_lines[i][0] <= con_lines[i][0] and mb_lines[i][1] <= py_lines[i][1] <= con_lines[i][1]):
            L.fail("line %d disagrees: mbpoll %s pymodbus %s console %s" % (i, mb_lines[i], py_lines[i], con_lines[i]))

    # Exceptions as the specification says.
    def exc(rr):
        return getattr(rr, "exception_code", None)
    last = 300 + 4 * 48 - 1  # host-sim: 48 tracks
    if c.read_input_registers(last, 1, slave=1).isError():
        L.fail("last input register %d not readable" % last)
    if exc(c.read_input_registers(last + 1, 1, slave=1)) != 2:
        L.fail("read past the map: expected exception 2")
    if exc(c.read_input_registers(last - 5, 10, slave=1)) != 2:
        L.fail("range running past the map: expected exception 2")
    if exc(c.read_holding_registers(0, 10, slave=1)) != 2:
        L.fail("holding range past the map: expected exception 2")
    with socket.create_connection(("127.0.0.1", port)) as s:
        s.settimeout(3)
        if L.raw_request(s, struct.pack(">BHH", 4, 0, 126)) != b"\x84\x03":
            L.fail("126 registers: expected exception 3")
        if L.raw_request(s, bytes([0x2B, 0x0E, 0x01, 0x00])) != b"\xab\x01":
            L.fail("function 0x2B: expected exception 1")
        if L.raw_request(s, bytes([0x11])) != b"\x91\x01":
            L.fail("function 0x11: expected exception 1")
        regs, e = L.read_inputs(s, 0, 1, unit=77)  # TCP answers any unit id and echoes it
        if e or regs[0] != 1:
            L.fail("unit id 77 over TCP not answered")

    # Reset: refused while locked, accepted after the unlock code.
    if exc(c.write_register(1, 1, slave=1)) != 3:
        L.fail("reset while locked: expected exception 3")
    if exc(c.write_register(0, 1111, slave=1)) != 3:
        L.fail("wrong unlock code: expected exception 3")
    if c.read_input_registers(100, 1, slave=1).registers[0] == 0 and py_lines[0][0] >= 65536:
        L.fail("counts reset while locked")
    if c.write_register(0, 4321, slave=1).isError():
        L.fail("unlock code refused")
    if c.read_holding_registers(0, 1, slave=1).registers[0] != 1:
        L.fail("holding 0 does not show unlocked")
    if c.write_register(1, 1, slave=1).isError():
        L.fail("reset refused after unlock")
    time.sleep(0.5)
    r = c.read_input_registers(100, 8, slave=1).registers
    after = [(L.u32(r, 4 * i), L.u32(r, 4 * i + 2)) for i in range(2)]
    counts = L.parse_counts(con.cmd("counts"))
    if after[0][0] >= 1234 or after[1][0] >= 70000:
        L.fail("counters not reset: %s" % after)
    if counts["door"][0] < after[0][0] or counts["door"][0] >= 1234:
        L.fail("console disagrees after reset: %s vs %s" % (counts, after))
    time.sleep(0.5)
    recs = L.read_records(store)
    newest = max((r for r in recs.values() if r), key=lambda r: r[0])
    if newest[1][0][0] >= 1234:
        L.fail("reset not persisted: %s" % (recs,))

    # Client limit: 3 allowed; a 4th is refused (closed at once) and the others keep working.
    others = [ModbusTcpClient("127.0.0.1", port=port) for _ in range(2)]
    for o in others:
        if not o.connect() or o.read_input_registers(0, 1, slave=1).isError():
            L.fail("client within the limit not served")
    extra = socket.create_connection(("127.0.0.1", port))
    extra.settimeout(3)
    try:
        extra.sendall(struct.pack(">HHHB", 1, 0, 6, 1) + struct.pack(">BHH", 4, 0, 1))
        got = extra.recv(100)
    except ConnectionResetError:
        got = b""
    if got != b"":
        L.fail("4th client was served (%r); expected refusal" % got)
    extra.close()
    for o in [c] + others:
        if o.read_input_registers(0, 1, slave=1).isError():
            L.fail("a connected client was disturbed by the refused one")
    refused = L.u32(c.read_input_registers(20, 2, slave=1).registers, 0)
    if refused < 1:
        time.sleep(0.2)
        refused = L.u32(c.read_input_registers(20, 2, slave=1).registers, 0)
        if refused < 1:
            L.fail("refused-client counter (input 20-21) is %d" % refused)
    others[0].close()
    time.sleep(0.3)
    fresh = ModbusTcpClient("127.0.0.1", port=port)
    if not fresh.connect() or fresh.read_input_registers(0, 1, slave=1).isError():
        L.fail("new client not served after one disconnected")
    fresh.close()
    others[1].close()
    c.close()

    # Idle timeout (2 s): a silent client is disconnected.
    time.sleep(0.5)  # let the server notice the closed clients first (else this one is refused)
    idle = socket.create_connection(("127.0.0.1", port))
    idle.settimeout(6)
    t0 = time.time()
    try:
        got = idle.recv(10)
    except ConnectionResetError:
        got = b""
    waited = time.time() - t0
    if got != b"" or waited < 1.5 or waited > 5:
        L.fail("idle client: recv %r after %.1f s (expected close after ~2 s)" % (got, waited))
    idle.close()
    print("ok: idle client closed after %.1f s" % waited)
finally:
    rc = L.stop(proc)
if rc != 0:
    L.fail("headcount exit status %d after SIGTERM" % rc)
recs = L.read_records(store)
if not recs or any(r is None for r in recs.values()):
    L.fail("a counter record is invalid after a clean stop: %s" % recs)
print("ok")
