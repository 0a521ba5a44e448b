# tests/integration/test_modbus_load.py — max TCP clients polling at 20 Hz while the pipeline runs: frame rate under load, refusal of one more, service after.
# Short in make test (HC_LOAD_SECONDS, default 5); ci/bench.d/modbus_load.sh runs it for 60 s and reports the figure.
import os
import socket
import struct
import sys
import threading
import time

sys.path.insert(0, os.path.dirname(__file__))
import hc_io_lib as L  # noqa: E402

try:
    from pymodbus.client import ModbusTcpClient
except ImportError:
    L.skip("pymodbus (Debian python3-pymodbus) is not importable by /usr/bin/python3")

SECONDS = float(os.environ.get("HC_LOAD_SECONDS", "4"))
CLIENTS = int(os.environ.get("HC_LOAD_CLIENTS", "8"))
RATE_HZ = 20.0
tmp = L.temp_dir("hc-load-")  # removed at exit, pass or fail
port = L.free_port()
# camera.fps=240 (above what the pipeline sustains here): the loop runs flat out, so any time Modbus takes from it shows as a lower frame rate.
proc = L.start(["modbus.tcp.port=%d" % port, "storage.dir=" + os.path.join(tmp, "s"), "camera.fps=240", "modbus.tcp.max_clients=%d" % CLIENTS,
                          "modbus.tcp.idle_timeout_s=30"])


def thread_cpu_s(name):
    """CPU seconds used so far by the headcount thread called `name` (its /proc comm)."""
    for t in os.listdir("/proc/%d/task" % proc.pid):
        try:
            with open("/proc/%d/task/%s/comm" % (proc.pid, t)) as f:
                if f.read().strip() != name:
                    continue
            with open("/proc/%d/task/%s/stat" % (proc.pid, t)) as f:
                st = f.read().split(")")[1].split()
            return (int(st[11]) + int(st[12])) / os.sysconf("SC_CLK_TCK")
        except OSError:
            continue
    return 0.0


def frames(sock):
    regs, e = L.read_inputs(sock, 5, 2)
    if e:
        L.fail("frames register: exception %d" % e)
    return L.u32(regs, 0)


def frame_rate(seconds):
    with socket.create_connection(("127.0.0.1", port), timeout=3) as s:
        s.settimeout(3)
        f0, t0 = frames(s), time.time()
        time.sleep(seconds)
        f1, t1 = frames(s), time.time()
    return (f1 - f0) / (t1 - t0)


try:
    L.wait_port(port, proc)
    time.sleep(min(3.0, SECONDS / 2))  # background learning and warm-up
    idle_before = frame_rate(min(SECONDS / 2, 10))

    stop = threading.Event()
    loaded = threading.Event()  # set once every client is connected and polling
    marks = []
    stats = []
    lock = threading.Lock()

    def poller(idx):
        c = ModbusTcpClient("127.0.0.1", port=port, timeout=2)
        ok = err = 0
        worst = 0.0
        if not c.connect():
            with lock:
                stats.append((idx, 0, 1, 0.0))
            return
        period = 1.0 / RATE_HZ
        nxt = time.time()
        first = last = None
        while not stop.is_set():
            t = time.time()
            a = c.read_input_registers(0, 11, slave=1)
            b = c.read_input_registers(100, 32, slave=1)
            dt = time.time() - t
            worst = max(worst, dt)
            if a.isError() or b.isError() or a.registers[0] != 1:
                err += 1
            else:
                ok += 1
                last = (t, L.u32(a.registers, 5))
                if first is None and loaded.is_set():
                    first = last
            if idx == 0:
                marks.append((first, last))
            nxt += period
            time.sleep(max(0.0, nxt - time.time()))
        c.close()
        with lock:
            stats.append((idx, ok, err, worst))

    threads = [threading.Thread(target=poller, args=(i,)) for i in range(CLIENTS)]
    for t in threads:
        t.start()
    time.sleep(0.5)
    # One more than the limit: refused (closed at once), the others unaffected.
    extra = socket.create_connection(("127.0.0.1", port))
    extra.settimeout(3)
    try:
        extra.sendall(struct.pack(">HHHB", 1, 0, 6, 1) + struct.pack(">BHH", 4, 0, 1))
        got = extra.recv(100)
    except ConnectionResetError:
        got = b""
    extra.close()
    if got != b"":
        L.fail("client %d of %d was served; expected refusal" % (CLIENTS + 1, CLIENTS))
    loaded.set()
    cpu0, tcpu0 = thread_cpu_s("hc-modbus-tcp"), time.time()
    time.sleep(SECONDS)
    server_cpu = (thread_cpu_s("hc-modbus-tcp") - cpu0) / (time.time() - tcpu0)
    stop.set()
    for t in threads:
        t.join()
    time.sleep(0.5)  # the server notices the disconnects
    with socket.create_connection(("127.0.0.1", port), timeout=3) as s:  # served again after they left
        s.settimeout(3)
        regs, e = L.read_inputs(s, 0, 1)
        if e or regs[0] != 1:
            L.fail("new client not served after the load")
    total_ok = sum(s[1] for s in stats)
    total_err = sum(s[2] for s in stats)
    worst = max(s[3] for s in stats) if stats else 0
    expect = CLIENTS * RATE_HZ * SECONDS
    if total_err:
        L.fail("%d failed polls under load (%d ok)" % (total_err, total_ok))
    if total_ok < 0.7 * expect:
        L.fail("only %d polls in %.0f s, expected about %.0f (clients starved)" % (total_ok, SECONDS, expect))
    (t0, f0), (t1, f1) = marks[-1]  # client 0's frame counter at the start and end of the loaded period
    loaded_fps = (f1 - f0) / (t1 - t0)
    idle_after = frame_rate(min(SECONDS / 2, 10))
    idle_fps = (idle_before + idle_after) / 2  # before and after, so a drift on the shared machine averages out
    drop = 100.0 * (idle_fps - loaded_fps) / idle_fps if idle_fps > 0 else 0.0
    print("modbus load: %d clients x %.0f Hz (2 reads each) for %.0f s: %d polls ok, 0 failed, worst poll %.1f ms; "
          "frame rate idle %.1f fps (before %.1f, after %.1f), under load %.1f fps, drop %.1f %%; "
          "Modbus server thread CPU %.1f %% of one core" %
          (CLIENTS, RATE_HZ, SECONDS, total_ok, worst * 1000, idle_fps, idle_before, idle_after, loaded_fps, drop,
           100 * server_cpu))
    if loaded_fps < 0.5 * idle_fps:
        L.fail("frame rate halved under Modbus load (%.1f -> %.1f fps): the vision loop is being held up" %
               (idle_fps, loaded_fps))
finally:
    rc = L.stop(proc)
if rc != 0:
    L.fail("exit status %d" % rc)
print("ok")
