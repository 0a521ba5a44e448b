# tests/integration/test_console_pty.py — the console on a pty: every command, PIN, garbage, binary noise, overlong lines; stdin EOF stops the stdio console quietly.
import os
import pty
import random
import subprocess
import sys
import time
import tty

sys.path.insert(0, os.path.dirname(__file__))
import hc_io_lib as L  # noqa: E402

tmp = L.temp_dir("hc-console-")  # removed at exit, pass or fail
master, slave = pty.openpty()
tty.setraw(slave)
slave_path = os.ttyname(slave)
os.set_blocking(master, False)
buf = b""


def drain():
    global buf
    try:
        while True:
            d = os.read(master, 65536)
            if not d:
                break
            buf += d
    except (BlockingIOError, OSError):
        pass


def send(data, wait_for=b"> ", timeout_s=5):
    """Writes bytes, returns everything received until the output ends with wait_for."""
    global buf
    drain()
    buf = b""
    i = 0
    deadline = time.time() + timeout_s
    while i < len(data):
        try:
            i += os.write(master, data[i:i + 512])
        except BlockingIOError:
            if time.time() > deadline:
                L.fail("console stopped reading input (pty full)")
            time.sleep(0.005)
        drain()
    end = time.time() + timeout_s
    while time.time() < end:
        drain()
        if buf.endswith(wait_for):
            return buf.decode(errors="replace")
        time.sleep(0.02)
    L.fail("console did not answer %r; got %r" % (data[:60], buf[-300:]))


store = os.path.join(tmp, "store")
port = L.free_port()
proc = L.start(L.LINES + ["modbus.tcp.port=%d" % port, "storage.dir=" + store, "console.device=" + slave_path,
                          "console.baud=115200", "console.pin=7531"])
try:
    L.wait_port(port, proc)
    time.sleep(0.3)
    o = send(b"\r")
    checks = [
        (b"help\r", "config set KEY VALUE"),
        (b"status\r", "status bits 0x"),
        (b"counts\r", "line 0 door in="),
        (b"tracks\r", "track(s) reported"),
        (b"config show\r", "console.pin = 7531"),
        (b"log\r", "started: camera"),
        (b"version\r", "Modbus map 1"),
        (b"selftest\r", "selftest: "),
        (b"bg relearn\r", "ok: background relearn requested"),
    ]
    for cmd, want in checks:
        o = send(cmd)
        if want not in o:
            L.fail("%r: expected %r in %r" % (cmd, want, o[-400:]))
    o = send(b"selftest\r")
    for item in ("camera", "storage", "gpio", "modbus"):
        if "PASS " + item not in o:
            L.fail("selftest %s did not pass: %s" % (item, o))
    # Echo and line editing on a tty.
    o = send(b"verz\x7fsion\r")
    if "Modbus map 1" not in o or "\b \b" not in o:
        L.fail("backspace editing/echo: %r" % o)
    # PIN-protected change.
    o = send(b"config set gpio.pulse_ms 150\r", wait_for=b"PIN: ")
    if "service PIN required" not in o:
        L.fail("config set without PIN: %r" % o)
    o = send(b"0000\r", timeout_s=8)
    if "wrong PIN" not in o:
        L.fail("wrong PIN accepted: %r" % o)
    send(b"config set gpio.pulse_ms 150\r", wait_for=b"PIN: ")
    o = send(b"7531\r")
    if "PIN accepted" not in o or "ok: gpio.pulse_ms = 150" not in o or "*" * 4 not in o:
        L.fail("PIN flow: %r" % o)
    o = send(b"config set gpio.pulse_ms banana\r")
    if "error:" not in o or "nothing changed" not in o:
        L.fail("invalid value accepted: %r" % o)
    o = send(b"config save\r")
    if "saved 1 change(s)" not in o:
        L.fail("config save: %r" % o)
    with open(os.path.join(store, "site.conf")) as f:
        if "gpio.pulse_ms = 150" not in f.read():
            L.fail("site.conf does not hold the change")
    # Garbage, binary noise and overlong lines: an error, no crash, no hang.
    o = send(b"frobnicate\r")
    if "unknown command 'frobnicate'" not in o:
        L.fail("unknown command: %r" % o)
    o = send(b"x" * 20000 + b"\r")
    if "line too long" not in o:
        L.fail("overlong line: %r" % o[-200:])
    rnd = random.Random(5)
    noise = bytes(rnd.getrandbits(8) for _ in range(100000))
    send(noise + b"\x03\r", timeout_s=20)
    o = send(b"version\r")
    if "Modbus map 1" not in o:
        L.fail("console wedged after binary noise: %r" % o[-300:])
    if proc.poll() is not None:
        L.fail("headcount died on console input")
    # Modbus still answers (the console did not block anything).
    rc, v, text = L.mbpoll(["-m", "tcp", "-p", str(port), "-t", "3", "-r", "1", "-c", "1", "127.0.0.1"])
    if rc != 0 or v.get(1) != 1:
        L.fail("Modbus not answering after console abuse\n" + text)
    # restart: the loop restarts and the console comes back.
    o = send(b"restart\r", wait_for=b"type 'help'\n> ", timeout_s=15)
    if "restarting" not in o:
        L.fail("restart: %r" % o)
    o = send(b"version\r")
    if "Modbus map 1" not in o:
        L.fail("console after restart: %r" % o)
finally:
    rc = L.stop(proc)
    os.close(master)
    os.close(slave)
if rc != 0:
    L.fail("exit status %d" % rc)

# stdio console with stdin at EOF (/dev/null): the console thread ends quietly, nothing spins.
port = L.free_port()
proc = L.start(["modbus.tcp.port=%d" % port, "storage.dir=" + store, "console.device=stdio", "camera.fps=5"],
               stdin=subprocess.DEVNULL, stdout=subprocess.PIPE)
try:
    L.wait_port(port, proc)
    time.sleep(1.0)
    names = []
    for t in os.listdir("/proc/%d/task" % proc.pid):
        with open("/proc/%d/task/%s/comm" % (proc.pid, t)) as f:
            names.append(f.read().strip())
    if "hc-console" in names:
        L.fail("console thread still running with stdin at EOF: %s" % names)
    if "hc-modbus-tcp" not in names:
        L.fail("thread names not as expected: %s" % names)
    with open("/proc/%d/stat" % proc.pid) as f:
        f1 = f.read().split(")")[1].split()
    time.sleep(2.0)
    with open("/proc/%d/stat" % proc.pid) as f:
        f2 = f.read().split(")")[1].split()
    cpu_s = (int(f2[11]) + int(f2[12]) - int(f1[11]) - int(f1[12])) / os.sysconf("SC_CLK_TCK")
    print("cpu over 2 s at 5 fps with stdin at EOF: %.2f s" % cpu_s)
    if cpu_s > 1.0:
        L.fail("something spins with stdin at EOF: %.2f s CPU in 2 s" % cpu_s)
finally:
    rc = L.stop(proc)
if rc != 0:
    L.fail("exit status %d (stdio EOF run)" % rc)
print("ok")
