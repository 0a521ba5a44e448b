# tests/integration/hc_io_lib.py — shared helpers for the building-interface integration tests (Modbus, console, persistence).
import os
import random
import shutil
import socket
import struct
import subprocess
import sys
import tempfile
import time
import zlib

HEADCOUNT = os.environ.get("HEADCOUNT") or os.path.join(os.path.dirname(__file__), "../../build/headcount")
SRC = os.environ.get("HC_SOURCE_DIR") or os.path.abspath(os.path.join(os.path.dirname(__file__), "../.."))
MAX_LINES = 8
RECORD_BYTES = 12 + 8 * MAX_LINES + 4

# Two count lines across the host-sim scene (their geometry only matters once the vision pipeline counts).
LINES = [
    "line.door.p0_mm=-1500,1000,3000", "line.door.p1_mm=1500,1000,3000", "line.door.in_side_mm=0,1000,2500",
    "line.hall.p0_mm=-1500,1000,2000", "line.hall.p1_mm=1500,1000,2000", "line.hall.in_side_mm=0,1000,1500",
]


def fail(msg):
    print("FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def skip(msg):
    print("SKIP: " + msg, file=sys.stderr)
    sys.exit(77)


def _ephemeral_low():
    try:
        with open("/proc/sys/net/ipv4/ip_local_port_range") as f:
            return int(f.read().split()[0])
    except (OSError, ValueError, IndexError):
        return 32768


def free_port():
    # Below the kernel's ephemeral range: a probe to a port in that range that nobody listens on
    # can connect to itself (TCP simultaneous open), which looks like a server that is up.
    hi = min(40000, _ephemeral_low() - 1)
    for _ in range(50):
        p = random.randint(min(20000, hi - 1000), hi)
        with socket.socket() as s:
            try:
                s.bind(("127.0.0.1", p))
                return p
            except OSError:
                continue
    fail("no free TCP port")


def encode_record(seq, lines):
    body = b"HCC1" + struct.pack("<HHI", 1, len(lines), seq)
    for i in range(MAX_LINES):
        a, b = lines[i] if i < len(lines) else (0, 0)
        body += struct.pack("<II", a, b)
    return body + struct.pack("<I", zlib.crc32(body) & 0xFFFFFFFF)


def decode_record(data):
    """(seq, [(in, out)...]) or None when the record is invalid."""
    if len(data) != RECORD_BYTES or data[:4] != b"HCC1":
        return None
    if zlib.crc32(data[:-4]) & 0xFFFFFFFF != struct.unpack("<I", data[-4:])[0]:
        return None
    ver, n, seq = struct.unpack("<HHI", data[4:12])
    lines = [struct.unpack("<II", data[12 + 8 * i:20 + 8 * i]) for i in range(n)]
    return seq, lines


def seed(dirpath, lines, seq=1, slot="a"):
    os.makedirs(dirpath, exist_ok=True)
    with open(os.path.join(dirpath, "counters." + slot), "wb") as f:
        f.write(encode_record(seq, lines))


def read_records(dirpath):
    out = {}
    for slot in ("a", "b"):
        p = os.path.join(dirpath, "counters." + slot)
        if os.path.exists(p):
            with open(p, "rb") as f:
                out[slot] = decode_record(f.read())
    return out


_procs = []
_temp_dirs = []


def _kill_all():
    for p in reversed(_procs):  # last started first: headcount before the socat pty pair it has open
        if p.poll() is None:
            p.kill()
            p.wait()


def _remove_temp_dirs():
    for d in _temp_dirs:
        shutil.rmtree(d, ignore_errors=True)


def temp_dir(prefix):
    """A new directory from tempfile.mkdtemp, removed with all it holds when the test exits, passed or
    failed (fail(), skip() and uncaught exceptions included); after _kill_all, so nothing writes into it then."""
    d = tempfile.mkdtemp(prefix=prefix)
    _temp_dirs.append(d)
    return d


import atexit  # noqa: E402
atexit.register(_remove_temp_dirs)  # atexit runs last registered first: this one after _kill_all
atexit.register(_kill_all)  # fail() exits: never leave a headcount running behind a failed test


import signal  # noqa: E402


def _exit_on_sigterm(signum, _frame):
    sys.exit(128 + signum)  # SystemExit: the atexit handlers above run (SIGTERM's default would skip them)


signal.signal(signal.SIGTERM, _exit_on_sigterm)


def spawn(args, **kwargs):
    """subprocess.Popen(args, **kwargs), killed when the test exits if still running, passed or failed
    (fail(), skip() and uncaught exceptions included): for a test's helper processes (socat, ...)."""
    p = subprocess.Popen(args, **kwargs)
    _procs.append(p)
    return p


def start(sets, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=None, board="board/host-sim"):
    # board.site_conf= : these tests declare their own count lines instead of the board's default site.
    args = [HEADCOUNT, "run", "--board", os.path.join(SRC, board), "--set", "status.enabled=false",
            "--set", "board.site_conf="]
    for s in sets:
        args += ["--set", s]
    return spawn(args, stdin=stdin, stdout=stdout, stderr=stderr if stderr is not None else subprocess.DEVNULL)


def wait_port(port, proc, timeout_s=10):
    end = time.time() + timeout_s
    while time.time() < end:
        if proc.poll() is not None:
            fail("headcount exited early with %s" % proc.returncode)
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.5) as s:
                if s.getsockname() != s.getpeername():  # a self-connection is not the server
                    return
        except OSError:
            time.sleep(0.05)
    fail("Modbus TCP port %d never opened" % port)


def raw_request(sock, pdu, unit=1, tid=None):
    """Sends one Modbus TCP request, returns the response PDU (bytes)."""
    tid = random.randint(0, 65535) if tid is None else tid
    sock.sendall(struct.pack(">HHHB", tid, 0, len(pdu) + 1, unit) + pdu)
    hdr = recv_exact(sock, 7)
    rtid, proto, length, runit = struct.unpack(">HHHB", hdr)
    if rtid != tid or proto != 0 or runit != unit:
        fail("bad MBAP in response: tid %d/%d proto %d unit %d/%d" % (rtid, tid, proto, runit, unit))
    return recv_exact(sock, length - 1)


def recv_exact(sock, n):
    buf = b""
    while len(buf) < n:
        chunk = sock.recv(n - len(buf))
        if not chunk:
            fail("connection closed while reading a response")
        buf += chunk
    return buf


def read_inputs(sock, addr, count, unit=1, busy_retry_s=3):
    """(registers, 0) or (None, exception code). Exception 6 (busy: still starting) is retried."""
    end = time.time() + busy_retry_s
    while True:
        rsp = raw_request(sock, struct.pack(">BHH", 4, addr, count), unit)
        if rsp[0] == 0x84 and rsp[1] == 6 and time.time() < end:
            time.sleep(0.02)
            continue
        break
    if rsp[0] != 4:
        return None, rsp[1]
    return list(struct.unpack(">%dH" % count, rsp[2:2 + 2 * count])), 0


def u32(regs, i, high_first=True):
    return (regs[i] << 16 | regs[i + 1]) if high_first else (regs[i + 1] << 16 | regs[i])


def mbpoll(args, timeout=10):
    """Runs mbpoll once; returns (rc, {ref: value}, stdout+stderr)."""
    p = subprocess.run(["mbpoll", "-1"] + args, capture_output=True, text=True, timeout=timeout)
    vals = {}
    for line in p.stdout.splitlines():
        line = line.strip()
        if line.startswith("[") and "]:" in line:
            ref, v = line[1:].split("]:", 1)
            try:
                vals[int(ref)] = int(v.split()[0])
            except (ValueError, IndexError):
                pass
    return p.returncode, vals, p.stdout + p.stderr


class ConsolePipe:
    """The console on stdio: write commands to stdin, read answers from stdout (non-blocking)."""

    def __init__(self, proc):
        self.proc = proc
        os.set_blocking(proc.stdout.fileno(), False)
        self.buf = b""

    def cmd(self, line, wait_for=b"> ", timeout_s=5):
        self.drain()
        self.buf = b""
        self.proc.stdin.write(line.encode() + b"\n")
        self.proc.stdin.flush()
        end = time.time() + timeout_s
        while time.time() < end:
            self.drain()
            if self.buf.endswith(wait_for):
                return self.buf.decode(errors="replace")
            time.sleep(0.02)
        fail("console did not answer %r; got %r" % (line, self.buf[-300:]))

    def drain(self):
        try:
            while True:
                d = os.read(self.proc.stdout.fileno(), 65536)
                if not d:
                    break
                self.buf += d
        except BlockingIOError:
            pass


def parse_counts(text):
    """{'door': (in, out), ...} from the console's `counts`."""
    out = {}
    for line in text.splitlines():
        parts = line.split()
        if len(parts) >= 5 and parts[0] == "line":
            out[parts[2]] = (int(parts[3].split("=")[1]), int(parts[4].split("=")[1]))
    return out


def stop(proc, timeout_s=10):
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout_s)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
            fail("headcount did not stop within %d s of SIGTERM" % timeout_s)
    return proc.returncode
